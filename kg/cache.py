"""Small on-disk caches in the user's cache folder (``$TOG_CACHE_DIR`` or ``~/.cache/tog``).

Parsing the shipped Turtle with rdflib costs far more than the query a user asked for, so
a parsed ontology is cached as JSON keyed by the sha256 of the file's bytes. A cache that
cannot be read or written is ignored: it only ever saves time.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path

from kg.records import Edge, KGData, Node

CACHE_VERSION = 1


def cache_dir() -> Path:
    root = os.environ.get("TOG_CACHE_DIR") or os.path.join(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache", "tog")
    return Path(root)


def data_to_json(data: KGData) -> dict:
    return {
        "nodes": [asdict(n) for n in sorted(data.nodes.values(), key=lambda n: n.name)],
        "edges": [asdict(e) for e in sorted(data.edges.values(), key=lambda e: e.key)],
    }


def data_from_json(doc: dict) -> KGData:
    data = KGData()
    for n in doc["nodes"]:
        data.add_node(Node(**n))
    for e in doc["edges"]:
        data.add_edge(Edge(**e))
    return data


def _key(path: Path) -> str:
    h = hashlib.sha256(path.read_bytes())
    h.update(f"v{CACHE_VERSION}".encode())
    return h.hexdigest()[:32]


def load_parsed(path: Path) -> KGData | None:
    try:
        f = cache_dir() / "kg" / f"{_key(path)}.json"
        with open(f, encoding="utf-8") as fh:
            return data_from_json(json.load(fh))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def store_parsed(path: Path, data: KGData) -> None:
    try:
        d = cache_dir() / "kg"
        d.mkdir(parents=True, exist_ok=True)
        f = d / f"{_key(path)}.json"
        tmp = f.with_name(f".{f.name}.{os.getpid()}")
        tmp.write_text(json.dumps(data_to_json(data)), encoding="utf-8")
        os.replace(tmp, f)
    except OSError:
        pass


def read_ontology(path: str | Path) -> KGData:
    """Records of an RDF file, through the cache."""
    path = Path(path)
    if path.is_file():
        cached = load_parsed(path)
        if cached is not None:
            return cached
    from kg.rdf import read_file  # rdflib is imported only on a cache miss

    data = read_file(path)
    store_parsed(path, data)
    return data
