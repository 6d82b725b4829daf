"""Hierarchy compression: the public TaskGrasp release's three rules on WordNet hypernym paths.

Applied to the union of the classes' hypernym paths: drop low-IC concepts, drop concepts with a
single child (except the root and, as the paper's own hierarchy shows, the root's children), drop
concepts whose name contains their parent's name (``edge_tool`` under ``tool`` once ``cutter`` is
gone). :func:`compress_paths` builds a whole hierarchy this way (``bench/bench_hierarchy.py``
measures how well it rebuilds the paper's, see :data:`DEFAULT_RULES`); :func:`attach` gives the
compressed Is-A path of a new class, ending in nodes already in a graph.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from kg.errors import TogError
from kg.records import Edge, KGData, Node
from kg.vocab import ROOT
from kg.wordnet.ic import ic_of
from kg.wordnet.reader import SYNSET_RE, gloss, hypernym_paths, label, resolve_synset, synset


@dataclass(frozen=True)
class Rules:
    """The compression rules; the defaults are the ones ``bench/bench_hierarchy.py`` picked."""

    min_ic: float = 2.5  # drop concepts with SemCor IC below this (0 disables); see DEFAULT_RULES note
    drop_single_child: bool = True
    drop_name_contains_parent: bool = True
    keep_top: bool = True  # the root's children are exempt from the single-child rule
    joint: bool = True  # apply single-child and parent-name rules together until nothing changes

    def describe(self) -> str:
        return (f"min_ic={self.min_ic:g} single_child={int(self.drop_single_child)} "
                f"name_contains_parent={int(self.drop_name_contains_parent)} keep_top={int(self.keep_top)} "
                f"joint={int(self.joint)}")


# IC < 3 on Brown counts in the release; SemCor counts put instrumentality.n.03 (2.97), matter.n.03
# (2.90) and relation.n.01 (2.83) just under 3, so 2.5 is the SemCor threshold that keeps the paper's
# concepts (bench/bench_hierarchy.py compares thresholds).
DEFAULT_RULES = Rules()


def _contains_parent(child: str, parent: str) -> bool:
    c, p = child.split(".")[0].lower(), parent.split(".")[0].lower()
    return c != p and p in c


def _low_ic(name: str, rules: Rules) -> bool:
    return rules.min_ic > 0 and name != ROOT and ic_of(name) < rules.min_ic


def compressed_paths(classes: list[str], rules: Rules = DEFAULT_RULES) -> dict[str, list[list[str]]]:
    """Each class's hypernym paths (root first) after compressing the union of all classes' paths.

    Classes and the root are never dropped. Low-IC concepts go first; then concepts with a single
    child (except the root's children when ``keep_top``) and concepts whose name contains their
    parent's name (in the path as compressed so far) are dropped, repeatedly until stable.
    """
    cls = set(classes)
    paths: list[tuple[str, list[str]]] = []
    for c in dict.fromkeys(classes):
        for p in hypernym_paths(c):
            paths.append((c, [n for n in p if n in cls or n == ROOT or not _low_ic(n, rules)]))
    protected = lambda n: n in cls or n == ROOT  # noqa: E731
    if not rules.joint and rules.drop_name_contains_parent:
        paths = [(c, _drop_named(p, protected)) for c, p in paths]
    while True:
        drop: set[str] = set()
        if rules.drop_single_child:
            children: dict[str, set] = defaultdict(set)
            top = set()
            for _, p in paths:
                for i in range(len(p) - 1):
                    children[p[i]].add(p[i + 1])
                if len(p) > 1 and p[0] == ROOT:
                    top.add(p[1])
            drop = {n for n, ch in children.items()
                    if len(ch) == 1 and not protected(n) and not (rules.keep_top and n in top)}
        if rules.joint and rules.drop_name_contains_parent and not drop:
            drop = {p[i + 1] for _, p in paths for i in range(len(p) - 1)
                    if not protected(p[i + 1]) and _contains_parent(p[i + 1], p[i])}
        if not drop:
            break
        paths = [(c, [n for n in p if n not in drop]) for c, p in paths]
    out: dict[str, list[list[str]]] = defaultdict(list)
    for c, p in paths:
        if p not in out[c]:
            out[c].append(p)
    return dict(out)


def _drop_named(path: list[str], protected) -> list[str]:
    out: list[str] = []
    for n in path:
        if out and not protected(n) and _contains_parent(n, out[-1]):
            continue
        out.append(n)
    return out


def compress_paths(classes: list[str], rules: Rules = DEFAULT_RULES) -> set[tuple[str, str]]:
    """The compressed Is-A edges (child, parent) of a whole hierarchy built from the classes' paths."""
    return {(p[i + 1], p[i]) for ps in compressed_paths(classes, rules).values() for p in ps for i in range(len(p) - 1)}


def graph_classes(data: KGData) -> list[str]:
    """The graph's classes that are WordNet noun synsets (others cannot take part in compression)."""
    out = []
    for n, nd in sorted(data.nodes.items()):
        if nd.type == "class" and SYNSET_RE.match(n):
            try:
                if synset(n).pos() == "n":
                    out.append(n)
            except TogError:
                continue
    return out


def attach(synset_name: str, existing: KGData, rules: Rules = DEFAULT_RULES) -> tuple[list[Node], list[Edge]]:
    """New concept nodes and Is-A edges that hang a synset under nodes already in ``existing``.

    The synset's paths are compressed together with the paths of the graph's classes (so a concept
    that the new class gives a second child survives, one it would be the only child of does not);
    each compressed path is then walked upward from the synset to the first node the graph already
    has (class or concept) -- the graph's own hierarchy takes over from there. Concepts passed on the
    way become new concept nodes (source ``wordnet``, label from the lemma, gloss set); a path that
    meets no existing node ends at ``entity.n.01``, added when missing. Returns
    ``(new_concept_nodes, isa_edges)``, sorted; the synset itself is not among the nodes (the
    caller adds the class node) and nothing is written.
    """
    name = resolve_synset(synset_name)
    nodes = existing.nodes
    hier = {n for n, nd in nodes.items() if nd.type in ("class", "concept") and n != name}
    classes = [c for c in graph_classes(existing) if c != name] + [name]
    new_nodes: dict[str, Node] = {}
    edges: dict[tuple[str, str], Edge] = {}
    for path in compressed_paths(classes, rules)[name]:
        up = list(reversed(path))  # synset, parent, ..., root
        for child, parent in zip(up, up[1:]):
            edges[(child, parent)] = Edge(child, "is_a", parent, "wordnet")
            if parent in hier:
                break
            if parent not in nodes and parent not in new_nodes:
                new_nodes[parent] = Node(parent, "concept", label(parent), "wordnet", gloss=gloss(parent))
    return sorted(new_nodes.values(), key=lambda n: n.name), sorted(edges.values(), key=lambda e: e.key)
