"""What the three RDF backends share: SPARQL for reading, SPARQL Update for writing.

Each RDF backend only provides a transport: ``_select(query)`` returning rows of rdflib
terms and ``_update(text)`` executing one SPARQL Update request. Loading, atomic changes,
SPARQL pass-through and the neighbourhood fast paths are written once here, with full
IRIs everywhere (Oxigraph rejects prefixed names with dots such as ``ex:mug.n.04``).
"""
from __future__ import annotations

from typing import Any

from rdflib import URIRef

from kg import vocab as V
from kg.backends.base import Backend
from kg.errors import UnknownNodeError
from kg.rdf import edge_quads, from_triples, node_quads, to_quads, update_text
from kg.records import ChangeSet, Edge, KGData

LOAD_QUERY = f"""
SELECT ?s ?p ?o ?g WHERE {{
  GRAPH ?g {{ ?s ?p ?o }}
  FILTER(STRSTARTS(STR(?g), "{V.SOURCE_PREFIX}"))
}}"""

ASK_ANY = f"""
SELECT ?s WHERE {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(STRSTARTS(STR(?g), "{V.SOURCE_PREFIX}")) }} LIMIT 1"""

_EDGES = """
SELECT ?hi ?ti ?source ?score ?evidence WHERE {{
  {values}
  GRAPH ?g {{
    ?a <{type}> <{edge}> ; <{head}> ?hi ; <{rel}> <{relation}> ; <{tail}> ?ti ; <{src}> ?source .
    OPTIONAL {{ ?a <{score}> ?score }}
    OPTIONAL {{ ?a <{evid}> ?evidence }}
  }}
}}"""


def _edge_query(relation: str, *, head: str | None = None, tail: str | None = None) -> str:
    """Edges of one relation from ``head`` or into ``tail``; the known end is bound by its IRI."""
    heads, tails = V.RELATION_ENDPOINTS[relation]
    var, name, types = ("?hi", head, heads) if head is not None else ("?ti", tail, tails)
    iris = sorted({V.node_iri(name, t) for t in types})
    values = f"VALUES {var} {{ " + " ".join(f"<{i}>" for i in iris) + " }"
    return _EDGES.format(
        values=values, type=V.RDF_TYPE, edge=V.EDGE_CLASS, head=V.P_HEAD, rel=V.P_RELATION,
        relation=V.RELATIONS[relation], tail=V.P_TAIL, src=V.P_SOURCE, score=V.P_SCORE, evid=V.P_EVIDENCE,
    )


class RDFStoreBackend(Backend):
    supports_sparql = True

    # ----------------------------------------------------------- transport (per backend)
    def _select(self, query: str) -> list[tuple]:
        raise NotImplementedError

    def _update(self, text: str) -> None:
        raise NotImplementedError

    # ----------------------------------------------------------- core
    def load(self) -> KGData:
        return from_triples(self._select(LOAD_QUERY))

    def apply(self, changes: ChangeSet) -> None:
        self.check_writable()
        if not changes:
            return
        types = {n.name: n.type for n in changes.remove_nodes}
        types.update({n.name: n.type for n in changes.add_nodes})
        ends = {name for e in changes.remove_edges + changes.add_edges for name in (e.head, e.tail)}
        types.update(self._node_types(ends - types.keys()))
        missing = sorted(ends - types.keys())
        if missing:
            raise UnknownNodeError(missing[0])
        remove = [q for n in changes.remove_nodes for q in node_quads(n)]
        remove += [q for e in changes.remove_edges for q in edge_quads(e, types)]
        add = [q for n in changes.add_nodes for q in node_quads(n)]
        add += [q for e in changes.add_edges for q in edge_quads(e, types)]
        self._write(remove, add)

    def _node_types(self, names: set[str]) -> dict[str, str]:
        """The stored node type of each of ``names`` (those not stored are left out), in one SELECT.

        A node's IRI is its name under the prefix of its type, so the candidate IRIs of the names
        are asked for their ``rdf:type`` in the tog graphs; a class beats a concept (as in ``load``).
        """
        if not names:
            return {}
        by_iri = {V.node_iri(n, t): n for n in names for t in V.NODE_TYPES}
        values = " ".join(f"<{i}>" for i in sorted(by_iri))
        rows = self._select(
            f"SELECT DISTINCT ?s ?t WHERE {{ VALUES ?s {{ {values} }} GRAPH ?g {{ ?s <{V.RDF_TYPE}> ?t }} "
            f'FILTER(STRSTARTS(STR(?g), "{V.SOURCE_PREFIX}")) }}'
        )
        found: dict[str, set[str]] = {}
        for s, t in rows:
            node_type = V.TYPE_BY_IRI.get(str(t))
            if node_type is not None:
                found.setdefault(by_iri[str(s)], set()).add(node_type)
        return {name: next(t for t in V.NODE_TYPES if t in ts) for name, ts in found.items()}

    def replace(self, data: KGData) -> None:
        """Drop every tog graph and insert ``data``, in one transaction."""
        self.check_writable()
        graphs = sorted(URIRef(V.source_iri(s)) for s in self._sources())
        self._write([], to_quads(data), drop_graphs=graphs)

    def _write(self, remove: list, add: list, drop_graphs: list | None = None) -> None:
        """One transaction: drop graphs, delete quads, insert quads (as one SPARQL Update)."""
        drops = [f"DROP SILENT GRAPH {g.n3()}" for g in drop_graphs or []]
        data = update_text(remove, add)
        self._update(" ;\n".join(drops + ([data] if data else [])))

    def is_empty(self) -> bool:
        return not self._select(ASK_ANY)

    def _sources(self) -> list[str]:
        rows = self._select(
            f'SELECT DISTINCT ?g WHERE {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(STRSTARTS(STR(?g), "{V.SOURCE_PREFIX}")) }}'
        )
        return [V.source_from_iri(str(r[0])) for r in rows]

    # ----------------------------------------------------------- fast paths
    def sparql(self, query: str) -> Any:
        return self._query(query)

    def _query(self, query: str) -> Any:
        """Backend-native query returning an rdflib-like result (rows of terms)."""
        raise NotImplementedError

    def edges_from(self, name: str, relation: str) -> list[Edge]:
        return self._edges(_edge_query(relation, head=name), relation)

    def edges_to(self, name: str, relation: str) -> list[Edge]:
        return self._edges(_edge_query(relation, tail=name), relation)

    def _edges(self, query: str, relation: str) -> list[Edge]:
        out = []
        for h, t, source, score, evidence in self._select(query):
            out.append(
                Edge(V.name_from_iri(str(h)), relation, V.name_from_iri(str(t)), str(source),
                     float(score.toPython()) if score is not None else None,
                     str(evidence) if evidence is not None else None)
            )
        return sorted(out, key=lambda e: e.key)


class QueryResult:
    """A SPARQL result in one shape for every backend.

    ``kind`` is ``select`` (``vars`` and ``rows`` of rdflib terms or ``None``), ``ask``
    (``value``) or ``graph`` (``triples``, for CONSTRUCT / DESCRIBE).
    """

    def __init__(self, kind: str, vars: list[str] | None = None, rows: list[tuple] | None = None,
                 value: bool | None = None, triples: list[tuple] | None = None):
        self.kind, self.vars, self.rows, self.value, self.triples = kind, vars or [], rows or [], value, triples or []

    def to_json(self) -> dict:
        """SPARQL 1.1 JSON results style (``head``/``results``), triples as N-Triples terms."""
        if self.kind == "ask":
            return {"head": {}, "boolean": bool(self.value)}
        if self.kind == "graph":
            return {"triples": [[t.n3() for t in tr] for tr in self.triples]}
        return {
            "head": {"vars": self.vars},
            "results": {"bindings": [
                {v: _term_json(t) for v, t in zip(self.vars, row) if t is not None} for row in self.rows
            ]},
        }


def _term_json(term) -> dict:
    from rdflib import BNode, Literal

    if isinstance(term, Literal):
        d = {"type": "literal", "value": str(term)}
        if term.language:
            d["xml:lang"] = term.language
        elif term.datatype:
            d["datatype"] = str(term.datatype)
        return d
    if isinstance(term, BNode):
        return {"type": "bnode", "value": str(term)}
    return {"type": "uri", "value": str(term)}


def result_from_rdflib(res) -> QueryResult:
    """An ``rdflib.query.Result`` as a :class:`QueryResult`."""
    if res.type == "ASK":
        return QueryResult("ask", value=bool(res.askAnswer))
    if res.type in ("CONSTRUCT", "DESCRIBE"):
        return QueryResult("graph", triples=list(res.graph))
    vars_ = [str(v) for v in res.vars]
    return QueryResult("select", vars=vars_, rows=[tuple(row) for row in res])
