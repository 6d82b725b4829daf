"""Records <-> RDF: the one mapping every RDF backend and every file format uses.

Quads are ``(subject, predicate, object, graph)`` tuples of rdflib terms; the graph is the
record's source graph. Files without named graphs (Turtle, N-Triples, JSON-LD) keep the
sources in the edge annotations, so every format round-trips exactly.
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Iterable, Iterator

from rdflib import Dataset, Graph, Literal, URIRef
from rdflib.namespace import RDF, RDFS, XSD

from kg import vocab as V
from kg.errors import OntologyFormatError
from kg.files import atomic_write
from kg.records import Edge, KGData, Node

Quad = tuple  # (URIRef, URIRef, term, URIRef)

# file suffix -> rdflib format name
FORMATS = {
    ".ttl": "turtle",
    ".turtle": "turtle",
    ".nt": "nt",
    ".trig": "trig",
    ".nq": "nquads",
    ".jsonld": "json-ld",
    ".json-ld": "json-ld",
}
QUAD_FORMATS = {"trig", "nquads", "json-ld"}


def node_quads(node: Node) -> list[Quad]:
    s = URIRef(V.node_iri(node.name, node.type))
    g = URIRef(V.source_iri(node.source))
    q = [
        (s, RDF.type, URIRef(V.NODE_TYPES[node.type][0]), g),
        (s, URIRef(V.P_NAME), Literal(node.name), g),
        (s, RDFS.label, Literal(node.label), g),
        (s, URIRef(V.P_SOURCE), Literal(node.source), g),
    ]
    if node.instance_count is not None:
        q.append((s, URIRef(V.P_INSTANCE_COUNT), Literal(int(node.instance_count)), g))
    if node.gloss:
        q.append((s, URIRef(V.P_GLOSS), Literal(node.gloss), g))
    return q


def edge_quads(edge: Edge, types: dict[str, str]) -> list[Quad]:
    """Quads of one edge; ``types`` maps node names to node types (to build their IRIs)."""
    h = URIRef(V.node_iri(edge.head, types[edge.head]))
    t = URIRef(V.node_iri(edge.tail, types[edge.tail]))
    p = URIRef(V.RELATIONS[edge.relation])
    g = URIRef(V.source_iri(edge.source))
    a = URIRef(V.edge_iri(edge.head, edge.relation, edge.tail, edge.source))
    q = [
        (h, p, t, g),
        (a, RDF.type, URIRef(V.EDGE_CLASS), g),
        (a, URIRef(V.P_HEAD), h, g),
        (a, URIRef(V.P_RELATION), p, g),
        (a, URIRef(V.P_TAIL), t, g),
        (a, URIRef(V.P_SOURCE), Literal(edge.source), g),
    ]
    if edge.score is not None:
        q.append((a, URIRef(V.P_SCORE), Literal(float(edge.score), datatype=XSD.double), g))
    if edge.evidence:
        q.append((a, URIRef(V.P_EVIDENCE), Literal(edge.evidence), g))
    return q


def to_quads(data: KGData) -> list[Quad]:
    types = {n.name: n.type for n in data.nodes.values()}
    out: list[Quad] = []
    for node in sorted(data.nodes.values(), key=lambda n: (n.type, n.name)):
        out.extend(node_quads(node))
    for edge in sorted(data.edges.values(), key=lambda e: e.key):
        out.extend(edge_quads(edge, types))
    return out


def from_triples(triples: Iterable[tuple]) -> KGData:
    """Rebuild records from triples (graphs ignored: provenance lives in the annotations).

    Direct Is-A / Used-For / instance-of triples without an annotation (a hand-written file)
    become edges of source ``user``.
    """
    by_subject: dict = defaultdict(lambda: defaultdict(list))
    for s, p, o, *_ in triples:
        by_subject[s][str(p)].append(o)

    data = KGData()
    iri_to_name: dict[str, str] = {}
    for s, props in by_subject.items():
        types = [V.TYPE_BY_IRI.get(str(t)) for t in props.get(V.RDF_TYPE, [])]
        types = [t for t in types if t]
        if not types:
            continue
        node_type = "class" if "class" in types else types[0]
        name = _one(props, V.P_NAME, s)
        name = str(name) if name is not None else V.name_from_iri(str(s))
        label = _one(props, V.RDFS_LABEL, s)
        source = _one(props, V.P_SOURCE, s)
        count = _one(props, V.P_INSTANCE_COUNT, s)
        gloss = _one(props, V.P_GLOSS, s)
        try:
            count = int(count) if count is not None else None
        except (TypeError, ValueError):
            raise OntologyFormatError(f"{s}: instanceCount {count!r} is not an integer") from None
        data.add_node(
            Node(
                name=name,
                type=node_type,
                label=str(label) if label is not None else V.label_of(name),
                source=str(source) if source is not None else "user",
                instance_count=count,
                gloss=str(gloss) if gloss is not None else None,
            )
        )
        iri_to_name[str(s)] = name

    annotated = set()
    for s, props in by_subject.items():
        if URIRef(V.EDGE_CLASS) not in props.get(V.RDF_TYPE, []):
            continue
        head, rel, tail, source = (_one(props, p, s) for p in (V.P_HEAD, V.P_RELATION, V.P_TAIL, V.P_SOURCE))
        if None in (head, rel, tail, source) or str(rel) not in V.RELATION_BY_IRI:
            raise OntologyFormatError(f"edge annotation {s} lacks head, relation, tail or source")
        score = _one(props, V.P_SCORE, s)
        evidence = _one(props, V.P_EVIDENCE, s)
        try:
            score = float(score) if score is not None else None
        except (TypeError, ValueError):
            raise OntologyFormatError(f"edge annotation {s}: score {score!r} is not a number") from None
        h, t = _resolve(iri_to_name, head), _resolve(iri_to_name, tail)
        relation = V.RELATION_BY_IRI[str(rel)]
        data.add_edge(Edge(h, relation, t, str(source), score, str(evidence) if evidence is not None else None))
        annotated.add((h, relation, t))

    for s, props in by_subject.items():
        for p_iri, relation in V.RELATION_BY_IRI.items():
            for o in props.get(p_iri, []):
                if str(s) not in iri_to_name or str(o) not in iri_to_name:
                    continue  # subClassOf between non-tog terms (e.g. OWL axioms): not ours
                h, t = iri_to_name[str(s)], iri_to_name[str(o)]
                if (h, relation, t) not in annotated:
                    data.add_edge(Edge(h, relation, t, "user"))
    return data


def _one(props: dict, predicate: str, subject) -> object:
    values = props.get(predicate, [])
    if len(set(values)) > 1:
        raise OntologyFormatError(f"{subject} has {len(set(values))} values for {predicate}")
    if not values:
        return None
    v = values[0]
    return v.toPython() if isinstance(v, Literal) else v


def _resolve(iri_to_name: dict[str, str], term) -> str:
    try:
        return iri_to_name[str(term)]
    except KeyError:
        try:
            return V.name_from_iri(str(term))
        except ValueError:
            raise OntologyFormatError(f"edge endpoint {term} is not a tog node") from None


# ---------------------------------------------------------------- files

def format_for(path: str | Path, fmt: str | None = None) -> str:
    if fmt:
        return {"ttl": "turtle", "nq": "nquads", "jsonld": "json-ld"}.get(fmt, fmt)
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise OntologyFormatError(f"{path}: unknown RDF file type {suffix!r}; use one of {', '.join(sorted(FORMATS))}")
    return FORMATS[suffix]


def read_file(path: str | Path) -> KGData:
    """Parse an ontology file into records; any syntax or vocabulary error is one clear line."""
    path = Path(path)
    fmt = format_for(path)
    if not path.is_file():
        raise OntologyFormatError(f"{path}: no such ontology file")
    ds = Dataset()
    try:
        ds.parse(str(path), format=fmt)
    except Exception as exc:  # rdflib raises many parser-specific types
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise OntologyFormatError(f"{path}: not a valid {fmt} file: {first}") from None
    data = from_triples(ds.quads((None, None, None, None)))
    if not data.nodes:
        raise OntologyFormatError(f"{path}: holds no tog nodes (see the vocabulary in README)")
    return data


def bind_prefixes(g: Graph) -> None:
    g.bind("tog", V.VOCAB)
    g.bind("syn", V.NODE_TYPES["class"][1])
    g.bind("task", V.NODE_TYPES["task"][1])
    g.bind("inst", V.NODE_TYPES["instance"][1])
    g.bind("edge", V.EDGE_PREFIX)
    g.bind("src", V.SOURCE_PREFIX)


def serialize(data: KGData, fmt: str) -> str:
    quads = to_quads(data)
    if fmt in QUAD_FORMATS:
        g: Graph = Dataset()
        g.addN(quads)
    else:
        g = Graph()
        for s, p, o, _ in quads:
            g.add((s, p, o))
    bind_prefixes(g)
    return g.serialize(format=fmt)


def write_file(data: KGData, path: str | Path, fmt: str | None = None) -> None:
    """Serialise ``data`` (format from the suffix unless ``fmt``) and write it atomically."""
    atomic_write(path, serialize(data, format_for(path, fmt)))


# ---------------------------------------------------------------- SPARQL Update text

def _quad_block(quads: Iterable[Quad]) -> Iterator[str]:
    by_graph: dict = defaultdict(list)
    for s, p, o, g in quads:
        by_graph[g].append(f"{s.n3()} {p.n3()} {o.n3()} .")
    for g, lines in by_graph.items():
        yield f"GRAPH {g.n3()} {{\n" + "\n".join(lines) + "\n}"


def update_text(remove: list[Quad], add: list[Quad]) -> str:
    """One SPARQL 1.1 Update request (executed as a single transaction by the stores)."""
    parts = []
    if remove:
        parts.append("DELETE DATA {\n" + "\n".join(_quad_block(remove)) + "\n}")
    if add:
        parts.append("INSERT DATA {\n" + "\n".join(_quad_block(add)) + "\n}")
    return " ;\n".join(parts)
