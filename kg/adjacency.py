"""The export the grasp package consumes: a graph variant as plain numpy arrays.

    >>> from kg.adjacency import adjacency
    >>> adj = adjacency(records, "tasks+wordnet")      # records: a kg.records.KGData
    >>> adj.edge_index.shape
    (2, 799)

The grasp package never parses RDF; it reads only this. Node order is deterministic
(node type, then name), so two exports of the same graph are identical and their
``digest`` matches. :func:`adjacency` is pure: it reads records, it opens no backend.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from kg import vocab as V
from kg.records import KGData

NODE_TYPES = tuple(V.NODE_TYPES)  # ("class", "concept", "task", "instance"): index = type id in ``node_type``
RELATIONS = tuple(V.RELATIONS)  # ("is_a", "used_for", "instance_of"): index = relation id in ``edge_type``


@dataclass(frozen=True)
class Adjacency:
    """A graph variant as arrays.

    Attributes:
        names: ``(V,)`` node names (``mug.n.04``, ``pour``, ``025_rolling_pin``).
        labels: ``(V,)`` human-readable labels (``mug``, ``pick up``) for text embeddings.
        node_type: ``(V,) int64`` index into :data:`NODE_TYPES`.
        edge_index: ``(2, E) int64`` directed edges head -> tail (class -> hypernym for Is-A,
            class -> task for Used-For, instance -> class). Consumers symmetrise as they need.
        edge_type: ``(E,) int64`` index into :data:`RELATIONS`.
        edge_score: ``(E,) float64`` confidence (1.0 for curated edges, the generator's score
            for generated ones).
        variant: the variant string it was built from (``tasks+wordnet``).
        glosses: ``(V,)`` each node's definition (WordNet's, for classes and concepts), None where
            the records hold none; empty when not exported. Not part of :attr:`digest`.
    """

    names: tuple[str, ...]
    labels: tuple[str, ...]
    node_type: np.ndarray
    edge_index: np.ndarray
    edge_type: np.ndarray
    edge_score: np.ndarray
    variant: str
    glosses: tuple = ()
    _index: dict = field(default_factory=dict, repr=False, compare=False)
    _types: dict = field(default_factory=dict, init=False, repr=False, compare=False)  # node type -> names, on use

    def __post_init__(self) -> None:
        if self.glosses and len(self.glosses) != len(self.names):
            raise ValueError(f"{len(self.glosses)} glosses for {len(self.names)} nodes")
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(self.names)})
        object.__setattr__(self, "_types", {})

    @property
    def texts(self) -> tuple[str, ...]:
        """What a text model embeds for each node: ``"<label>: <gloss>"`` where there is a gloss,
        else the label (underscores as spaces)."""
        glosses = self.glosses or (None,) * len(self.labels)
        return tuple(node_text(lab, g) for lab, g in zip(self.labels, glosses))

    @property
    def num_nodes(self) -> int:
        return len(self.names)

    @property
    def num_edges(self) -> int:
        return int(self.edge_index.shape[1])

    def index(self, name: str) -> int:
        """Position of node ``name``; ``KeyError`` if the variant does not hold it."""
        return self._index[name]

    def nodes_of_type(self, node_type: str) -> list[str]:
        return list(self._of_type(node_type))

    def index_of_type(self, name: str, node_type: str) -> int | None:
        """Position of node ``name`` if the variant holds it with type ``node_type``, else None."""
        i = self._index.get(name)
        return i if i is not None and int(self.node_type[i]) == NODE_TYPES.index(node_type) else None

    def _of_type(self, node_type: str) -> tuple[str, ...]:
        """The names of one type, computed once per type (a trainer resolves every batch's nodes)."""
        if node_type not in self._types:
            t = NODE_TYPES.index(node_type)
            self._types[node_type] = tuple(n for n, k in zip(self.names, self.node_type) if k == t)
        return self._types[node_type]

    @property
    def digest(self) -> str:
        """sha256 over names, types and edges: the identity recorded with every result."""
        h = hashlib.sha256()
        h.update("\n".join(self.names).encode())
        h.update(np.ascontiguousarray(self.node_type, dtype=np.int64).tobytes())
        h.update(np.ascontiguousarray(self.edge_index, dtype=np.int64).tobytes())
        h.update(np.ascontiguousarray(self.edge_type, dtype=np.int64).tobytes())
        return h.hexdigest()

    def dense(self, symmetric: bool = True) -> np.ndarray:
        """``(V, V) float32`` binary adjacency (no self-loops), symmetrised by default."""
        a = np.zeros((self.num_nodes, self.num_nodes), dtype=np.float32)
        a[self.edge_index[0], self.edge_index[1]] = 1.0
        if symmetric:
            a = np.maximum(a, a.T)
        return a


def node_text(label: str, gloss: str | None = None) -> str:
    """``"<label>: <gloss>"``, or the label alone without a gloss (underscores as spaces)."""
    text = str(label).replace("_", " ").strip()
    return f"{text}: {gloss.strip()}" if gloss and gloss.strip() else text


def adjacency(data: KGData, variant=None, min_score: float = 0.0) -> Adjacency:
    """The ``variant`` of the records ``data`` as arrays (see :class:`Adjacency`).

    ``variant``: a :class:`~kg.variants.Variant` or its text (default ``tasks+wordnet``); generated
    edges are kept when their score is at least ``min_score``. An edge asserted by several sources
    becomes one array edge with the highest weight. Nodes are ordered by (type id, name), edges by
    (head index, tail index, relation).
    """
    from kg.variants import Variant

    v = Variant.parse(variant, min_score)
    view = v.select(data)
    nodes = sorted(view.nodes.values(), key=lambda n: (V.TYPE_ID[n.type], n.name))
    index = {n.name: i for i, n in enumerate(nodes)}
    best: dict[tuple, float] = {}
    for e in view.edges.values():
        k = (e.head, e.relation, e.tail)
        best[k] = max(best.get(k, 0.0), e.weight)
    keys = sorted(best, key=lambda k: (index[k[0]], index[k[2]], k[1]))
    edge_index = np.array([[index[h] for h, _, _ in keys], [index[t] for _, _, t in keys]], dtype=np.int64).reshape(2, -1)
    return Adjacency(
        names=tuple(n.name for n in nodes),
        labels=tuple(n.label for n in nodes),
        node_type=np.array([V.TYPE_ID[n.type] for n in nodes], dtype=np.int64),
        edge_index=edge_index,
        edge_type=np.array([V.RELATION_ID[r] for _, r, _ in keys], dtype=np.int64),
        edge_score=np.array([best[k] for k in keys], dtype=np.float64),
        variant=v.name,
        glosses=tuple(n.gloss for n in nodes),
    )
