"""Records <-> networkx: the one ``MultiDiGraph`` shape of a tog graph (GraphML export, the
networkx backend's ``graph``, anyone who wants networkx's algorithms).

Shape: a node per :class:`~kg.records.Node`, keyed by its name, its other fields as attributes;
an edge ``head -> tail`` per :class:`~kg.records.Edge`, keyed ``"<relation>|<source>"`` (so the same
Used-For edge asserted by two sources stays two edges), its ``relation``, ``source`` and, when set,
``score`` and ``evidence`` as attributes. ``None`` fields are left out (GraphML has no null).
Nodes are added in (type, name) order and edges in key order, so equal graphs serialise equally.
Importing this module imports networkx; nothing else in kg needs it to answer a query.
"""
from __future__ import annotations

import networkx as nx

from kg.records import EDGE_FIELDS, NODE_FIELDS, Edge, KGData, Node


def edge_key(edge: Edge) -> str:
    return f"{edge.relation}|{edge.source}"


def to_networkx(data: KGData) -> nx.MultiDiGraph:
    """The records as a ``MultiDiGraph`` (see the module doc for the shape)."""
    g = nx.MultiDiGraph()
    for n in sorted(data.nodes.values(), key=lambda n: (n.type, n.name)):
        g.add_node(n.name, **{k: getattr(n, k) for k in NODE_FIELDS if k != "name" and getattr(n, k) is not None})
    for e in sorted(data.edges.values(), key=lambda e: e.key):
        g.add_edge(e.head, e.tail, key=edge_key(e),
                   **{k: getattr(e, k) for k in EDGE_FIELDS if k not in ("head", "tail") and getattr(e, k) is not None})
    return g


def from_networkx(g: nx.MultiDiGraph) -> KGData:
    """The records of a graph of :func:`to_networkx`'s shape (endpoints without attributes are skipped)."""
    data = KGData()
    for name, attrs in g.nodes(data=True):
        if "type" in attrs:
            data.add_node(Node(name=name, **{k: v for k, v in attrs.items() if k in NODE_FIELDS}))
    for h, t, attrs in g.edges(data=True):
        data.add_edge(Edge(head=h, tail=t, **{k: v for k, v in attrs.items() if k in EDGE_FIELDS}))
    return data
