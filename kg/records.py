"""Backend-neutral records: the nodes and edges every backend stores and returns.

A backend only has to load all records (:class:`KGData`) and apply a :class:`ChangeSet`
atomically; every query is defined once on these records (see :mod:`kg.graph`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

from kg.vocab import RELATION_ENDPOINTS, is_generated


@dataclass(frozen=True)
class Node:
    name: str  # identifier: synset name, task name (underscores) or instance name
    type: str  # "class" | "concept" | "task" | "instance"
    label: str  # human-readable label, used for text embeddings
    source: str  # who introduced the node (see kg.vocab)
    instance_count: int | None = None  # object instances of a class in the dataset
    gloss: str | None = None  # WordNet definition, when known


EdgeKey = tuple  # (head, relation, tail, source)


@dataclass(frozen=True)
class Edge:
    head: str
    relation: str  # "is_a" | "used_for" | "instance_of"
    tail: str
    source: str
    score: float | None = None  # confidence in [0, 1]; None for curated edges
    evidence: str | None = None  # free text: why a generator proposed the edge

    @property
    def key(self) -> EdgeKey:
        return (self.head, self.relation, self.tail, self.source)

    @property
    def generated(self) -> bool:
        return is_generated(self.source)

    @property
    def weight(self) -> float:
        return 1.0 if self.score is None else float(self.score)


@dataclass
class KGData:
    """All nodes and edges of a knowledge graph, keyed for exact comparison."""

    nodes: dict[str, Node] = field(default_factory=dict)
    edges: dict[EdgeKey, Edge] = field(default_factory=dict)

    def add_node(self, node: Node) -> None:
        self.nodes[node.name] = node

    def add_edge(self, edge: Edge) -> None:
        self.edges[edge.key] = edge

    def copy(self) -> "KGData":
        return KGData(dict(self.nodes), dict(self.edges))

    def __len__(self) -> int:
        return len(self.nodes) + len(self.edges)

    def problems(self) -> list[str]:
        """Structural problems: dangling edges, edges between the wrong node types, bad scores."""
        out = []
        for e in self.edges.values():
            for end in (e.head, e.tail):
                if end not in self.nodes:
                    out.append(f"edge {e.head} -{e.relation}-> {e.tail} ({e.source}): unknown node {end}")
            if e.head in self.nodes and e.tail in self.nodes:
                heads, tails = RELATION_ENDPOINTS[e.relation]
                if self.nodes[e.head].type not in heads or self.nodes[e.tail].type not in tails:
                    out.append(
                        f"edge {e.head} -{e.relation}-> {e.tail}: joins a {self.nodes[e.head].type} "
                        f"to a {self.nodes[e.tail].type}"
                    )
            if e.score is not None and not (0.0 <= e.score <= 1.0):
                out.append(f"edge {e.head} -{e.relation}-> {e.tail}: score {e.score} outside [0, 1]")
        return out


@dataclass
class ChangeSet:
    """Records to remove and to add, applied by a backend in one transaction."""

    remove_nodes: list[Node] = field(default_factory=list)
    remove_edges: list[Edge] = field(default_factory=list)
    add_nodes: list[Node] = field(default_factory=list)
    add_edges: list[Edge] = field(default_factory=list)

    @classmethod
    def replace_all(cls, old: KGData, new: KGData) -> "ChangeSet":
        """The minimal change turning ``old`` into ``new``."""
        cs = cls()
        for name, node in old.nodes.items():
            if new.nodes.get(name) != node:
                cs.remove_nodes.append(node)
        for key, edge in old.edges.items():
            if new.edges.get(key) != edge:
                cs.remove_edges.append(edge)
        for name, node in new.nodes.items():
            if old.nodes.get(name) != node:
                cs.add_nodes.append(node)
        for key, edge in new.edges.items():
            if old.edges.get(key) != edge:
                cs.add_edges.append(edge)
        return cs

    def __bool__(self) -> bool:
        return bool(self.remove_nodes or self.remove_edges or self.add_nodes or self.add_edges)

    def apply_to(self, data: KGData) -> KGData:
        """A new :class:`KGData` with this change applied (``data`` is left untouched)."""
        out = data.copy()
        for e in self.remove_edges:
            out.edges.pop(e.key, None)
        for n in self.remove_nodes:
            out.nodes.pop(n.name, None)
        for n in self.add_nodes:
            out.nodes[n.name] = n
        for e in self.add_edges:
            out.edges[e.key] = e
        return out


# ---------------------------------------------------------------- records <-> JSON
JSON_FORMAT = "tog-kg/1"
NODE_FIELDS = tuple(f.name for f in fields(Node))
EDGE_FIELDS = tuple(f.name for f in fields(Edge))


def to_json(data: KGData) -> dict:
    """tog's JSON shape (``tog kg export --format json``, the parsed-ontology cache)::

        {"format": "tog-kg/1", "nodes": [{Node fields}...], "edges": [{Edge fields}...]}

    Nodes are sorted by (type, name), edges by key, so equal graphs give equal documents.
    """
    return {
        "format": JSON_FORMAT,
        "nodes": [{k: getattr(n, k) for k in NODE_FIELDS} for n in sorted(data.nodes.values(), key=lambda n: (n.type, n.name))],
        "edges": [{k: getattr(e, k) for k in EDGE_FIELDS} for e in sorted(data.edges.values(), key=lambda e: e.key)],
    }


def from_json(doc: dict) -> KGData:
    """The records of a :func:`to_json` document; ``ValueError`` / ``TypeError`` / ``KeyError`` if it is not one."""
    if not isinstance(doc, dict) or doc.get("format") != JSON_FORMAT:
        raise ValueError(f"not a {JSON_FORMAT} document")
    data = KGData()
    for n in doc["nodes"]:
        data.add_node(Node(**n))
    for e in doc["edges"]:
        data.add_edge(Edge(**e))
    return data


__all__ = ["Node", "Edge", "KGData", "ChangeSet", "to_json", "from_json", "JSON_FORMAT"]
