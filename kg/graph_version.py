"""Graph versions: a digest of every record, kept up to date change by change.

    >>> from kg import graph_version
    >>> v = graph_version.digest(data)                    # int; the same records give the same value
    >>> graph_version.advance(v, changes) == graph_version.digest(changes.apply_to(data))
    True                                                   # for an exact change (ChangeSet.replace_all)
    >>> graph_version.text(v)                              # '5c0f...' (32 hex digits), an HTTP ETag

The version is the sum, modulo 2**128, of a sha256 of each record (node or edge, every field),
so it depends on the records only: two stores holding the same graph have the same version,
whatever their backend, and a restart gives the version the graph had. A change moves it in
time proportional to the change, not to the graph. Stdlib only.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import astuple

from kg.records import ChangeSet, Edge, KGData, Node

BITS = 128
MOD = 1 << BITS


def record_hash(record: Node | Edge) -> int:
    """A 128-bit hash of every field of one record (nodes and edges never collide by shape)."""
    kind = "node" if isinstance(record, Node) else "edge"
    text = json.dumps([kind, *astuple(record)], ensure_ascii=False, separators=(",", ":"))
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest()[:BITS // 8], "big")


def digest(data: KGData) -> int:
    """The version of ``data``: the sum of its records' hashes modulo 2**128."""
    total = 0
    for node in data.nodes.values():
        total += record_hash(node)
    for edge in data.edges.values():
        total += record_hash(edge)
    return total % MOD


def advance(value: int, changes: ChangeSet) -> int:
    """The version after ``changes``, from the version ``value`` before them.

    ``changes`` must be exact: every removed record present before, every added one absent
    (what :meth:`kg.records.ChangeSet.replace_all` returns).
    """
    for record in (*changes.remove_nodes, *changes.remove_edges):
        value -= record_hash(record)
    for record in (*changes.add_nodes, *changes.add_edges):
        value += record_hash(record)
    return value % MOD


def text(value: int) -> str:
    """A version as 32 lowercase hex digits."""
    return f"{value:0{BITS // 4}x}"


def version(data: KGData) -> str:
    """``text(digest(data))``."""
    return text(digest(data))


__all__ = ["advance", "digest", "record_hash", "text", "version"]
