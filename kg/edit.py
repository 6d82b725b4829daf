"""Ontology edits as pure functions: each returns the :class:`ChangeSet` a backend applies atomically.

Nothing here writes; :meth:`kg.graph.KnowledgeGraph.apply` stores a change in one transaction
(an atomic file rename, an Oxigraph transaction, one SPARQL Update request).
"""
from __future__ import annotations

from collections import defaultdict

from kg import vocab as V
from kg.errors import TogError
from kg.names import resolve
from kg.records import ChangeSet, Edge, KGData, Node

ROOT = V.ROOT


class EditError(TogError):
    pass


def _require(data: KGData, name: str, types: tuple[str, ...], what: str) -> Node:
    """The node ``name`` means (see :func:`kg.names.resolve`), of one of ``types``."""
    return data.nodes[resolve(data.nodes, name, types, kind=what)]


def add_class(data: KGData, text: str, label: str | None = None) -> ChangeSet:
    """A new object class from WordNet, attached under the nodes already in the graph.

    ``text`` is a synset name (``cleaver.n.01``) or a lemma (``corkscrew``). A hypernym concept
    that is already in the graph becomes a class; a class already there is an error.
    """
    from kg import wordnet

    name = wordnet.resolve_synset(text)
    existing = data.nodes.get(name)
    if existing is not None and existing.type == "class":
        raise EditError(f"{name} is already an object class")
    gloss = wordnet.gloss(name)
    cs = ChangeSet()
    node = Node(name, "class", label or V.label_of(name), "user", gloss=gloss)
    if existing is not None:  # a concept promoted to a class keeps its place in the hierarchy
        cs.remove_nodes.append(existing)
        cs.add_nodes.append(Node(name, "class", label or existing.label, existing.source,
                                 existing.instance_count, existing.gloss or gloss))
        return cs
    concepts, edges = wordnet.attach(name, data)
    cs.add_nodes.append(node)
    cs.add_nodes.extend(c for c in concepts if c.name not in data.nodes)
    cs.add_edges.extend(edges)
    return cs


def add_task(data: KGData, text: str, like: str | None = None, label: str | None = None) -> ChangeSet:
    """A new task; ``like`` copies the Used-For edges of an existing task (source ``user``)."""
    name = V.task_name(text)
    if not name or not all(c.isalnum() or c == "_" for c in name):
        raise EditError(f"task name {text!r} must be words of letters and digits")
    if name in data.nodes:
        raise EditError(f"{name} already exists (a {data.nodes[name].type})")
    cs = ChangeSet(add_nodes=[Node(name, "task", label or text.strip().lower(), "user")])
    if like is not None:
        model = _require(data, like, ("task",), "task")
        heads = sorted({e.head for e in data.edges.values() if e.relation == "used_for" and e.tail == model.name})
        cs.add_edges.extend(Edge(h, "used_for", name, "user") for h in heads)
    return cs


def link(data: KGData, cls: str, task: str) -> ChangeSet:
    """A Used-For edge ``cls -> task`` from a user edit."""
    c = _require(data, cls, V.HIERARCHY_TYPES, "class")
    t = _require(data, task, ("task",), "task")
    edge = Edge(c.name, "used_for", t.name, "user")
    if edge.key in data.edges:
        raise EditError(f"{c.name} is already linked to {t.name} by a user edit")
    return ChangeSet(add_edges=[edge])


def unlink(data: KGData, cls: str, task: str) -> ChangeSet:
    """Remove every Used-For edge ``cls -> task``, whatever its source."""
    c = _require(data, cls, V.HIERARCHY_TYPES, "class")
    t = _require(data, task, ("task",), "task")
    edges = [e for e in data.edges.values() if e.relation == "used_for" and e.head == c.name and e.tail == t.name]
    if not edges:
        raise EditError(f"{c.name} is not linked to {t.name}")
    return ChangeSet(remove_edges=edges)


def remove_class(data: KGData, cls: str) -> ChangeSet:
    """Remove a class or concept and its edges.

    Its children are re-attached to its parents (source ``user``) so that they still reach
    the root; concepts left with no children and no task are removed too.
    """
    node = _require(data, cls, V.HIERARCHY_TYPES, "class")
    if node.name == ROOT:
        raise EditError(f"{ROOT} is the root of the hierarchy and cannot be removed")
    if any(e.relation == "instance_of" and e.tail == node.name for e in data.edges.values()):
        raise EditError(f"{node.name} has object instances; remove them from the dataset first")
    cs = ChangeSet()
    gone = {node.name}
    parents = sorted({e.tail for e in data.edges.values() if e.relation == "is_a" and e.head == node.name})
    children = sorted({e.head for e in data.edges.values() if e.relation == "is_a" and e.tail == node.name})
    # prune concepts that only existed to hold this class
    frontier = list(parents)
    while frontier:
        p = frontier.pop()
        pn = data.nodes.get(p)
        if pn is None or pn.type != "concept" or p == ROOT:
            continue
        kids = {e.head for e in data.edges.values() if e.relation == "is_a" and e.tail == p} - gone
        tasks = [e for e in data.edges.values() if e.relation == "used_for" and e.head == p]
        if not kids and not tasks:
            gone.add(p)
            frontier.extend(e.tail for e in data.edges.values() if e.relation == "is_a" and e.head == p)
    cs.remove_nodes.extend(data.nodes[n] for n in sorted(gone))
    cs.remove_edges.extend(e for e in data.edges.values() if e.head in gone or e.tail in gone)
    for child in children:
        for parent in parents:
            if parent not in gone:
                cs.add_edges.append(Edge(child, "is_a", parent, "user"))
    return cs


def remove_task(data: KGData, task: str) -> ChangeSet:
    t = _require(data, task, ("task",), "task")
    return ChangeSet(remove_nodes=[t], remove_edges=[e for e in data.edges.values() if e.tail == t.name or e.head == t.name])


def accept(proposals, method: str, existing: KGData | None = None) -> ChangeSet:
    """Store generator proposals as edges of source ``generated:<method>`` with their scores.

    With ``existing`` (the graph the change will be applied to), a proposal whose edge is already
    there (same head, relation, tail and source) is left out: accepting the same suggestions
    twice, or importing a file again, adds nothing and keeps the stored scores.
    """
    present = existing.edges if existing is not None else {}
    edges = (Edge(p.head, p.relation, p.tail, V.GENERATED_PREFIX + method,
                  None if p.score is None else float(p.score), p.evidence) for p in proposals)
    return ChangeSet(add_edges=[e for e in edges if e.key not in present])


def validate(data: KGData) -> list[str]:
    """Every problem found, one line each (an empty list means valid).

    Checks: edges join known nodes of the right types; scores in [0, 1]; labels present;
    Is-A is acyclic; every class and concept reaches ``entity.n.01``; no concept is isolated.
    """
    problems = list(data.problems())
    for n in sorted(data.nodes.values(), key=lambda n: n.name):
        if not n.label or not n.label.strip():
            problems.append(f"node {n.name}: no label")
        if n.type not in V.NODE_TYPES:
            problems.append(f"node {n.name}: unknown type {n.type}")
    parents = defaultdict(set)
    touched = set()
    for e in data.edges.values():
        touched.update((e.head, e.tail))
        if e.relation == "is_a" and e.head in data.nodes and e.tail in data.nodes:
            parents[e.head].add(e.tail)
    # cycles (iterative DFS, colours)
    colour: dict[str, int] = {}
    for start in sorted(parents):
        if colour.get(start):
            continue
        stack = [(start, iter(sorted(parents[start])))]
        colour[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                colour[node] = 2
                stack.pop()
            elif colour.get(nxt) == 1:
                cycle = [n for n, _ in stack][[n for n, _ in stack].index(nxt):] + [nxt]
                problems.append("Is-A cycle: " + " -> ".join(cycle))
            elif not colour.get(nxt):
                colour[nxt] = 1
                stack.append((nxt, iter(sorted(parents[nxt]))))
    reaches: dict[str, bool] = {ROOT: True}

    def reach(n: str, seen: frozenset = frozenset()) -> bool:
        if n in reaches:
            return reaches[n]
        ok = any(reach(p, seen | {n}) for p in parents.get(n, ()) if p not in seen)
        reaches[n] = ok
        return ok

    for n in sorted(data.nodes.values(), key=lambda n: n.name):
        if n.type in ("class", "concept") and not reach(n.name):
            problems.append(f"{n.type} {n.name} does not reach {ROOT} through Is-A")
        if n.type == "concept" and n.name not in touched:
            problems.append(f"concept {n.name} has no edge")
    return problems


def diff(a: KGData, b: KGData) -> dict:
    """Nodes and edges added and removed from ``a`` to ``b``, grouped by source."""
    def group(items) -> dict:
        out: dict[str, list] = defaultdict(list)
        for it in items:
            out[it.source].append(it)
        return {k: sorted(v, key=lambda x: getattr(x, "key", None) or x.name) for k, v in sorted(out.items())}

    return {
        "nodes_added": group(n for k, n in b.nodes.items() if a.nodes.get(k) != n),
        "nodes_removed": group(n for k, n in a.nodes.items() if b.nodes.get(k) != n),
        "edges_added": group(e for k, e in b.edges.items() if k not in a.edges or a.edges[k] != e),
        "edges_removed": group(e for k, e in a.edges.items() if k not in b.edges or b.edges[k] != e),
    }
