"""Export a graph: RDF formats through rdflib, GraphML through networkx, tog's JSON."""
from __future__ import annotations

import io
import json
from pathlib import Path

from kg.errors import TogError
from kg.files import atomic_write
from kg.records import JSON_FORMAT, KGData, to_json

FORMATS = ("ttl", "nt", "trig", "nq", "jsonld", "graphml", "json")

__all__ = ["FORMATS", "JSON_FORMAT", "export", "to_graphml"]


def to_graphml(data: KGData) -> str:
    """GraphML of the records' networkx shape (:func:`kg.networkx_view.to_networkx`)."""
    import networkx as nx

    from kg.networkx_view import to_networkx

    buf = io.BytesIO()
    nx.write_graphml(to_networkx(data), buf)
    return buf.getvalue().decode("utf-8")


def export(data: KGData, fmt: str, path: str | Path | None = None) -> str | None:
    """Serialise ``data``; write atomically to ``path`` or return the text."""
    if fmt not in FORMATS:
        raise TogError(f"unknown export format {fmt!r}; use one of {', '.join(FORMATS)}")
    if fmt == "json":
        text = json.dumps(to_json(data), indent=1) + "\n"
    elif fmt == "graphml":
        text = to_graphml(data)
    else:
        from kg.rdf import serialize

        text = serialize(data, {"ttl": "turtle", "nq": "nquads", "jsonld": "json-ld"}.get(fmt, fmt))
    if path is None:
        return text
    atomic_write(path, text)
    return None
