"""The ``tog kg`` group and what its commands share: the query variant, ``--instances``.

Imports only the knowledge layer (no torch, no open3d) so that queries start fast; each command
is loaded from its module when it is invoked (see :class:`cli.lazy.LazyGroup`).
"""
from __future__ import annotations

import click

from cli.lazy import LazyGroup
from cli.options import variant_option

QUERIES = ("stats", "affords", "used-for", "show", "ancestors", "descendants", "neighbours", "export", "sparql")
EDITS = ("init", "add-class", "add-task", "link", "unlink", "remove-class", "remove-task", "validate", "diff",
         "suggest", "import-edges")
# command name -> "module:attribute" (the attribute is the name with '-' as '_')
KG_COMMANDS = {name: f"cli.kg.{module}:{name.replace('-', '_')}"
               for module, names in (("queries", QUERIES), ("edits", EDITS)) for name in names}

query_variant_option = variant_option(
    help="Graph variant: tokens tasks, wordnet, generated, instances joined by '+' "
         "(default for stats: tasks+wordnet; for queries: everything).")
instances_option = click.option("--instances", "instances_dir", type=click.Path(file_okay=False), default=None,
                                metavar="DATA_DIR", help="Attach the object instances of a TaskGrasp dataset.")


def query_variant(variant: str | None, instances_dir: str | None) -> str:
    """The variant a query runs on: everything by default; ``+instances`` when instances are attached."""
    from kg.variants import ALL

    if variant is None:
        return ALL
    return variant + "+instances" if instances_dir and "instances" not in variant else variant


@click.group(cls=LazyGroup, lazy_subcommands=KG_COMMANDS)
def kg() -> None:
    """Query and edit the knowledge graph (object classes, hypernyms, tasks)."""
