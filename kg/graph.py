"""``KnowledgeGraph``: the queries tog offers, written once over any backend.

    >>> import kg
    >>> g = kg.open()                      # the shipped ontology, read-only
    >>> [a.task for a in g.affords("mug.n.04")]
    ['drink', 'handover', 'pour', 'scoop']
    >>> g.stats("tasks")["nodes"], g.stats("tasks")["edges"]
    (131, 693)

Queries load the backend's records once (:meth:`data`) and answer from plain dicts (a
:class:`kg.index.Index` per variant), so no query imports networkx or rdflib; ``used_for`` and
``affords`` first try the backend's fast path (a SPARQL query on RDF stores, the in-memory index
on the networkx backend) and fall back to the generic path when it is not implemented or finds
nothing.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

from kg import vocab as V
from kg.backends.base import Backend
from kg.errors import EmptyStoreError
from kg.index import Index, reachable, shortest_paths
from kg.names import resolve
from kg.records import ChangeSet, Edge, KGData, Node
from kg.variants import ALL, Variant

if TYPE_CHECKING:
    from kg.adjacency import Adjacency

@dataclass
class Affordance:
    """A task an object class or concept affords, with the evidence for it."""

    task: str
    label: str
    score: float  # 1.0 for a direct Used-For edge; else the weighted share of related classes
    direct: bool
    evidence: list[dict] = field(default_factory=list)
    # direct:    [{"edge": [head, "used_for", task], "source": "stage1", "score": None}]
    # inherited: [{"via": class, "path": [node, ..., class], "weight": 0.5}]

    def to_json(self) -> dict:
        return {"task": self.task, "label": self.label, "score": round(self.score, 4), "direct": self.direct,
                "evidence": self.evidence}


class KnowledgeGraph:
    def __init__(self, backend: Backend, extra: KGData | None = None):
        self.backend = backend
        self._extra = extra  # records layered on top in memory (a dataset's instances)
        self._data: KGData | None = None

    # ------------------------------------------------------------------ data
    def data(self) -> KGData:
        """Every record (cached until the next edit)."""
        if self._data is None:
            data = self.backend.load()
            if not data.nodes:
                raise EmptyStoreError(
                    f"{self.backend.describe()} holds no knowledge graph; fill it with `tog --kg SPEC kg init`"
                )
            if self._extra is not None:
                data = data.copy()
                data.nodes.update(self._extra.nodes)
                data.edges.update(self._extra.edges)
            self._data = data
        return self._data

    def apply(self, changes: ChangeSet) -> None:
        """Store ``changes`` atomically in the backend."""
        self.backend.check_writable()
        self.backend.apply(changes)
        self._invalidate()

    def replace(self, data: KGData) -> None:
        self.backend.check_writable()
        self.backend.replace(data)
        self._invalidate()

    def _invalidate(self) -> None:
        self._data = None
        for attr in ("_views",):
            self.__dict__.pop(attr, None)

    def with_instances(self, dataset_dir) -> "KnowledgeGraph":
        """A view with a dataset's object instances attached (nothing is stored)."""
        from kg.instances import instance_records

        return KnowledgeGraph(self.backend, instance_records(dataset_dir, self.data()))

    def close(self) -> None:
        self.backend.close()

    def __enter__(self) -> "KnowledgeGraph":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ views
    @cached_property
    def _views(self) -> dict:
        return {}

    def view(self, variant: str | Variant | None = ALL, min_score: float = 0.0) -> KGData:
        v = Variant.parse(variant, min_score)
        if v not in self._views:
            self._views[v] = v.select(self.data())
        return self._views[v]

    def index(self, variant=ALL, min_score: float = 0.0) -> Index:
        """Edges by endpoint and the Is-A lists of a variant (cached until the next edit)."""
        key = ("index", Variant.parse(variant, min_score))
        if key not in self._views:
            self._views[key] = Index(self.view(variant, min_score))
        return self._views[key]

    def _records_index(self) -> Index:
        """The index of every record (dangling edges included, unlike any variant's view)."""
        if "records" not in self._views:
            self._views["records"] = Index(self.data())
        return self._views["records"]

    # ------------------------------------------------------------------ names
    def resolve(self, name: str, types: tuple[str, ...] | None = None) -> str:
        """The node a user means: exact name, task label (``pick up``) or unambiguous lemma (``mug``)
        (see :func:`kg.names.resolve`)."""
        return resolve(self.data().nodes, name, types)

    def node(self, name: str) -> Node:
        return self.data().nodes[self.resolve(name)]

    # ------------------------------------------------------------------ queries
    def affords(self, name: str, variant=ALL, min_score: float = 0.0) -> list[Affordance]:
        """Tasks an object class or concept can be used for, best first.

        Direct Used-For edges give score 1. A concept or class without any (a hypernym, a
        class a user added) inherits from related classes through Is-A: the classes below
        it if it has any, else those under its nearest ancestor that has some; each related
        class weighs ``1 / (Is-A path length)``, and a task's score is the weighted share of
        related classes used for it.
        """
        v = Variant.parse(variant, min_score)
        if v == Variant.parse(ALL) and ".n." in name:
            try:
                edges = self.backend.edges_from(name, "used_for")
            except NotImplementedError:
                edges = []
            if edges:
                return self._direct(edges)
        node = self.resolve(name, V.HIERARCHY_TYPES)
        direct = self.index(v).edges_from(node, "used_for")
        if direct:
            return self._direct(direct)
        return self._inherited(node, v)

    def _direct(self, edges: list[Edge]) -> list[Affordance]:
        by_task: dict[str, list[Edge]] = {}
        for e in edges:
            by_task.setdefault(e.tail, []).append(e)
        labels = {n: nd.label for n, nd in self.data().nodes.items()} if self._data is not None else {}
        out = []
        for task, es in by_task.items():
            score = max(e.weight for e in es)
            ev = [{"edge": [e.head, "used_for", e.tail], "source": e.source, "score": e.score} for e in es]
            out.append(Affordance(task, labels.get(task, V.label_of(task)), score, True, ev))
        return sorted(out, key=lambda a: (-a.score, a.task))

    def _inherited(self, node: str, v: Variant) -> list[Affordance]:
        idx = self.index(v)
        tasks_of: dict[str, set[str]] = {}
        for e in self.view(v).edges.values():
            if e.relation == "used_for":
                tasks_of.setdefault(e.head, set()).add(e.tail)
        below = shortest_paths(idx.children, node)  # node -> descendants
        supporters = {c: p for c, p in below.items() if c != node and c in tasks_of}  # class -> path from node
        if not supporters:
            up = shortest_paths(idx.parents, node)  # node -> ancestors
            for dist in sorted({len(p) - 1 for p in up.values() if len(p) > 1}):
                for anc, up_path in ((a, p) for a, p in up.items() if len(p) - 1 == dist):
                    for c, dp in shortest_paths(idx.children, anc).items():
                        if c != node and c in tasks_of and c not in supporters:
                            supporters[c] = up_path + dp[1:]
                if supporters:
                    break
        if not supporters:
            return []
        weights = {c: 1.0 / (len(p) - 1) for c, p in supporters.items()}
        total = sum(weights.values())
        scores: Counter = Counter()
        for c, w in weights.items():
            for t in tasks_of[c]:
                scores[t] += w / total
        labels = {n: nd.label for n, nd in self.data().nodes.items()}
        out = []
        for task, s in scores.items():
            via = sorted((c for c in supporters if task in tasks_of[c]), key=lambda c: (-weights[c], c))
            ev = [{"via": c, "path": supporters[c], "weight": round(weights[c], 4)} for c in via]
            out.append(Affordance(task, labels.get(task, task), s, False, ev))
        return sorted(out, key=lambda a: (-a.score, a.task))

    def used_for(self, task: str, variant=ALL, min_score: float = 0.0) -> list[Edge]:
        """Used-For edges into ``task`` (one per class and source), sorted by class."""
        v = Variant.parse(variant, min_score)
        if v == Variant.parse(ALL) and ".n." not in task:
            try:
                edges = self.backend.edges_to(V.task_name(task), "used_for")
            except NotImplementedError:
                edges = []
            if edges:
                return edges
        t = self.resolve(task, ("task",))
        return self.index(v).edges_to(t, "used_for")

    def ancestors(self, name: str, variant=ALL) -> list[str]:
        """Every concept above ``name`` through Is-A (transitively), sorted."""
        n = self.resolve(name, V.HIERARCHY_TYPES)
        return sorted(reachable(self.index(variant).parents, n))

    def descendants(self, name: str, variant=ALL) -> list[str]:
        """Every class and concept below ``name`` through Is-A (transitively), sorted."""
        n = self.resolve(name, V.HIERARCHY_TYPES)
        return sorted(reachable(self.index(variant).children, n))

    def neighbours(self, name: str, variant=ALL, min_score: float = 0.0) -> list[dict]:
        """Every edge of the variant touching ``name``, as ``{direction, relation, node, source, score}``."""
        n = self.resolve(name)
        idx = self.index(variant, min_score)
        out = [{"direction": "out", "relation": e.relation, "node": e.tail, "source": e.source, "score": e.score}
               for e in idx.out.get(n, ())]
        out += [{"direction": "in", "relation": e.relation, "node": e.head, "source": e.source, "score": e.score}
                for e in idx.into.get(n, ())]
        return sorted(out, key=lambda r: (r["direction"], r["relation"], r["node"], r["source"]))

    def show(self, name: str) -> dict:
        """One node: type, label, source, parents, children, tasks (or classes), instances."""
        n = self.resolve(name)
        node = self.data().nodes[n]
        idx = self._records_index()
        out_e, in_e = idx.out.get(n, ()), idx.into.get(n, ())
        doc = {
            "name": n, "type": node.type, "label": node.label, "source": node.source,
            "iri": V.node_iri(n, node.type),
        }
        if node.gloss:
            doc["gloss"] = node.gloss
        if node.instance_count is not None:
            doc["instance_count"] = node.instance_count
        rel = lambda es, r, end: sorted({getattr(e, end) for e in es if e.relation == r})  # noqa: E731
        if node.type in V.HIERARCHY_TYPES:
            doc["parents"] = rel(out_e, "is_a", "tail")
            doc["children"] = rel(in_e, "is_a", "head")
            doc["tasks"] = rel(out_e, "used_for", "tail")
            doc["instances"] = rel(in_e, "instance_of", "head")
        elif node.type == "task":
            doc["classes"] = rel(in_e, "used_for", "head")
        else:
            doc["classes"] = rel(out_e, "instance_of", "tail")
        return doc

    def stats(self, variant=None, min_score: float = 0.0) -> dict:
        """Node and edge counts of a variant, by type, relation and source.

        ``edges`` counts distinct (head, relation, tail): an edge asserted by two sources
        counts once (``edges_by_source`` counts each record).
        """
        v = Variant.parse(variant, min_score)
        data = self.view(v)
        distinct = {(e.head, e.relation, e.tail) for e in data.edges.values()}
        return {
            "variant": v.name,
            "min_score": v.min_score,
            "nodes": len(data.nodes),
            "edges": len(distinct),
            "nodes_by_type": dict(sorted(Counter(n.type for n in data.nodes.values()).items())),
            "edges_by_relation": dict(sorted(Counter(r for _, r, _ in distinct).items())),
            "edges_by_source": dict(sorted(Counter(e.source for e in data.edges.values()).items())),
            "backend": self.backend.describe(),
        }

    def adjacency(self, variant=None, min_score: float = 0.0) -> "Adjacency":
        """The variant as numpy arrays (see :func:`kg.adjacency.adjacency`); deterministic order."""
        from kg.adjacency import adjacency

        return adjacency(self.data(), variant, min_score)

    # ------------------------------------------------------------------ RDF
    def sparql(self, query: str):
        """Run SPARQL: natively on backends that support it, else on an rdflib copy of the records."""
        if self.backend.supports_sparql:
            return self.backend.sparql(query)
        from kg.backends.rdflib_backend import RdflibBackend
        from kg.rdf import to_quads

        tmp = RdflibBackend(None)
        tmp.ds.addN(to_quads(self.data()))
        return tmp.sparql(query)

    def export(self, fmt: str, path=None) -> str | None:
        """Write the whole graph as ttl, nt, trig, nq, jsonld, graphml or json."""
        from kg.export import export

        return export(self.data(), fmt, path)


def open(spec: str | None = None, *, instances=None, **options) -> KnowledgeGraph:  # noqa: A001
    """Open a knowledge graph by backend spec (see :mod:`kg.backends.registry`)."""
    from kg.backends.registry import open_backend

    g = KnowledgeGraph(open_backend(spec, **options))
    return g.with_instances(instances) if instances is not None else g


__all__ = ["KnowledgeGraph", "Affordance", "open"]
