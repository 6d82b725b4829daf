"""Names a user types -> the graph's node names: the one resolver every query, edit and generator uses.

    >>> resolve(data.nodes, "mug")                     # a unique synset lemma
    'mug.n.04'
    >>> resolve(data.nodes, "pick up", ("task",))      # a task label
    'pick_up'

Accepted, in this order: the exact node name; the name with spaces as underscores (``pick up``);
a lemma that heads exactly one synset of the allowed types (``mug`` -> ``mug.n.04``). A lemma with
several synsets raises :class:`~kg.errors.AmbiguousNameError` (the candidates); anything else raises
:class:`~kg.errors.UnknownNodeError` with up to :data:`MAX_SUGGESTIONS` suggestions (close names,
close lemmas, names containing the word; difflib ratio >= :data:`CUTOFF`).
"""
from __future__ import annotations

from typing import Mapping

from kg.errors import AmbiguousNameError, UnknownNodeError
from kg.records import Node
from kg.vocab import task_name

CUTOFF = 0.6
MAX_SUGGESTIONS = 6


def resolve(nodes: Mapping[str, Node], name: str, types: tuple[str, ...] | None = None,
            kind: str | None = None) -> str:
    """The node ``name`` means among ``nodes`` (of ``types``, any type when ``None``).

    ``kind`` names what was looked for in the error (default: the types joined by ``/``).
    """
    def ok(n: str) -> bool:
        node = nodes.get(n)
        return node is not None and (types is None or node.type in types)

    raw = (name or "").strip()
    lemma = task_name(raw)
    for cand in (raw, lemma):
        if ok(cand):
            return cand
    matches = sorted(n for n in nodes if ".n." in n and n.split(".")[0] == lemma and ok(n))
    if len(matches) == 1:
        return matches[0]
    if len(matches) > 1:
        raise AmbiguousNameError(name, matches)
    kind = kind or ("/".join(types) if types else "node")
    raise UnknownNodeError(name, suggestions([n for n in nodes if ok(n)], lemma), kind=kind)


def suggestions(pool: list[str], word: str) -> list[str]:
    """Names of ``pool`` close to ``word``: close names, names with a close lemma, names containing it."""
    import difflib

    close = difflib.get_close_matches(word, pool, n=5, cutoff=CUTOFF)
    lemmas = {n.split(".")[0]: n for n in pool}
    close += [lemmas[m] for m in difflib.get_close_matches(word, list(lemmas), n=5, cutoff=CUTOFF)]
    close += sorted(n for n in pool if word and word in n.split(".")[0])
    return list(dict.fromkeys(close))[:MAX_SUGGESTIONS]
