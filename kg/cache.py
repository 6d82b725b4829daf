"""The compiled records cache: an RDF file's records as JSON, keyed by the file's digest.

Parsing the shipped Turtle with rdflib costs far more than the query a user asked for, so
the records of a parsed file are stored as tog's JSON (:func:`kg.records.to_json`) in
``<cache>/kg/<sha256 of the file's bytes + cache version>.json`` (``<cache>``: see
:func:`kg.files.cache_dir`) and read back with the stdlib only: a query on an unchanged file
never imports rdflib. A cache that cannot be read or written is ignored: it only ever saves time.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from kg.files import atomic_write, cache_dir
from kg.records import KGData, from_json, to_json

CACHE_VERSION = 2

__all__ = ["read_ontology", "load_parsed", "store_parsed", "cache_file", "cache_dir"]


def cache_file(path: Path) -> Path:
    """Where the records of the RDF file ``path`` are cached (named by the file's content)."""
    h = hashlib.sha256(path.read_bytes())
    h.update(f"v{CACHE_VERSION}".encode())
    return cache_dir("kg") / f"{h.hexdigest()[:32]}.json"


def load_parsed(path: Path) -> KGData | None:
    """The cached records of ``path``, or ``None`` (no cache, or an unreadable one)."""
    try:
        with open(cache_file(path), encoding="utf-8") as fh:
            return from_json(json.load(fh))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def store_parsed(path: Path, data: KGData) -> None:
    try:
        atomic_write(cache_file(path), json.dumps(to_json(data), separators=(",", ":")))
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
