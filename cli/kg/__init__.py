"""``tog kg``: the group (:mod:`cli.kg.group`), the commands that read the graph
(:mod:`cli.kg.queries`) and those that change it (:mod:`cli.kg.edits`).

The command modules import only :mod:`cli.kg.group`, never each other, and the group loads them
lazily: ``tog kg affords`` imports the queries alone.
"""
from cli.kg.group import kg

__all__ = ["kg"]
