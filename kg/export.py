"""Export a graph: RDF formats through rdflib, GraphML through networkx, tog's JSON."""
from __future__ import annotations

import io
import json
from dataclasses import asdict
from pathlib import Path

from kg.errors import TogError
from kg.records import KGData

FORMATS = ("ttl", "nt", "trig", "nq", "jsonld", "graphml", "json")
JSON_FORMAT = "tog-kg/1"


def to_json_doc(data: KGData) -> dict:
    """tog's JSON shape: ``{"format": "tog-kg/1", "nodes": [Node...], "edges": [Edge...]}``."""
    return {
        "format": JSON_FORMAT,
        "nodes": [asdict(n) for n in sorted(data.nodes.values(), key=lambda n: (n.type, n.name))],
        "edges": [asdict(e) for e in sorted(data.edges.values(), key=lambda e: e.key)],
    }


def to_graphml(data: KGData) -> str:
    import networkx as nx

    g = nx.MultiDiGraph()
    for n in data.nodes.values():
        g.add_node(n.name, **{k: v for k, v in asdict(n).items() if v is not None and k != "name"})
    for e in data.edges.values():
        attrs = {k: v for k, v in asdict(e).items() if v is not None and k not in ("head", "tail")}
        g.add_edge(e.head, e.tail, key=f"{e.relation}|{e.source}", **attrs)
    buf = io.BytesIO()
    nx.write_graphml(g, buf)
    return buf.getvalue().decode("utf-8")


def export(data: KGData, fmt: str, path: str | Path | None = None) -> str | None:
    """Serialise ``data``; write atomically to ``path`` or return the text."""
    from kg.rdf import serialize, write_file_atomic

    if fmt not in FORMATS:
        raise TogError(f"unknown export format {fmt!r}; use one of {', '.join(FORMATS)}")
    if fmt == "json":
        text = json.dumps(to_json_doc(data), indent=1) + "\n"
    elif fmt == "graphml":
        text = to_graphml(data)
    else:
        text = serialize(data, {"ttl": "turtle", "nq": "nquads", "jsonld": "json-ld"}.get(fmt, fmt))
    if path is None:
        return text
    write_file_atomic(text, path)
    return None
