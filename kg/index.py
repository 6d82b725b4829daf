"""Plain-dict adjacency of a set of records, and the two walks the queries need (stdlib only).

Queries answer from these lists, so asking the shipped graph never imports networkx. The Is-A
neighbour lists are sorted by name and the walks are breadth first in list order (what networkx's
``single_source_shortest_path`` does on a graph built from key-sorted records), so a path -- and
the evidence a query shows -- is the same whatever order a backend returned the records in.
"""
from __future__ import annotations

from collections import deque
from typing import Iterable, Mapping

from kg.records import Edge, KGData


class Index:
    """Edges by endpoint, and the Is-A hierarchy as neighbour lists.

    Attributes:
        out: ``{head: [Edge, ...]}`` in record order.
        into: ``{tail: [Edge, ...]}`` in record order.
        parents: ``{child: [parent, ...]}`` Is-A, each parent once, sorted by name.
        children: ``{parent: [child, ...]}`` the reverse.
    """

    def __init__(self, data: KGData):
        self.out: dict[str, list[Edge]] = {}
        self.into: dict[str, list[Edge]] = {}
        parents: dict[str, set[str]] = {}
        children: dict[str, set[str]] = {}
        for e in data.edges.values():
            self.out.setdefault(e.head, []).append(e)
            self.into.setdefault(e.tail, []).append(e)
            if e.relation == "is_a":
                parents.setdefault(e.head, set()).add(e.tail)
                children.setdefault(e.tail, set()).add(e.head)
        self.parents = {k: sorted(v) for k, v in parents.items()}
        self.children = {k: sorted(v) for k, v in children.items()}

    def edges_from(self, name: str, relation: str) -> list[Edge]:
        """Edges ``name -relation-> *``, sorted by key."""
        return sorted((e for e in self.out.get(name, ()) if e.relation == relation), key=lambda e: e.key)

    def edges_to(self, name: str, relation: str) -> list[Edge]:
        """Edges ``* -relation-> name``, sorted by key."""
        return sorted((e for e in self.into.get(name, ()) if e.relation == relation), key=lambda e: e.key)


def shortest_paths(adj: Mapping[str, Iterable[str]], source: str) -> dict[str, list[str]]:
    """``{node: [source, ..., node]}`` for every node reachable from ``source`` (itself included),
    breadth first, in discovery order (what ``networkx.single_source_shortest_path`` returns)."""
    paths = {source: [source]}
    queue = deque([source])
    while queue:
        v = queue.popleft()
        for w in adj.get(v, ()):
            if w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    return paths


def reachable(adj: Mapping[str, Iterable[str]], source: str) -> set[str]:
    """Every node reachable from ``source`` through ``adj`` (``source`` itself excluded)."""
    seen: set[str] = set()
    stack = [source]
    while stack:
        for w in adj.get(stack.pop(), ()):
            if w not in seen:
                seen.add(w)
                stack.append(w)
    seen.discard(source)
    return seen
