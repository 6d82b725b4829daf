"""Edit operations as data, and a list of them planned as one change.

An operation is a dict ``{"op": NAME, ...}`` (the JSON that ``POST /v1/edits`` takes):

==================  ==============================================  ==============================
``add-class``       ``synset`` (or a lemma), ``label``?              :func:`kg.edit.add_class`
``add-task``        ``task``, ``like``?, ``label``?                  :func:`kg.edit.add_task`
``link``            ``head`` (class or concept), ``task``            :func:`kg.edit.link`
``unlink``          ``head``, ``task``                               :func:`kg.edit.unlink`
``remove-class``    ``class``                                        :func:`kg.edit.remove_class`
``remove-task``     ``task``                                         :func:`kg.edit.remove_task`
``import-edges``    ``rows`` (COMET rows: objects with ``head``,     as ``tog kg import-edges``
                    ``relation``, ``tail``, ``score``? or lists
                    ``[head, relation, tail, score?]``), ``source``?
                    (default ``comet``), ``min_score``?, ``name``?
``add-node``        ``node``: every field of a :class:`Node`         raw records: what a client
``remove-node``     ``name``                                         backend's ``apply(changes)``
``add-edge``        ``edge``: every field of an :class:`Edge`        sends
``remove-edge``     ``edge``: ``head``, ``relation``, ``tail``,
                    ``source``
==================  ==============================================  ==============================

Names are resolved as the CLI resolves them (``mug`` -> ``mug.n.04``, ``pick up`` -> ``pick_up``).
Each operation is computed on the graph the previous ones left; :func:`plan` returns the graph
after all of them and the one exact change between the two, for a backend to apply in one
transaction: all of the operations are stored, or none.

    >>> p = plan(data, [{"op": "add-task", "task": "chop", "like": "cut"},
    ...                 {"op": "link", "head": "mug", "task": "chop"}])
    >>> backend.apply(p.changes)          # one atomic change; p.after is the graph it leaves
"""
from __future__ import annotations

import json
import math
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from kg import edit
from kg import vocab as V
from kg.errors import TogError
from kg.records import ChangeSet, Edge, KGData, Node

OPS = ("add-class", "add-task", "link", "unlink", "remove-class", "remove-task", "import-edges",
       "add-node", "remove-node", "add-edge", "remove-edge")


class EditOpError(TogError):
    """A malformed operation (unknown op, missing or mistyped field)."""


@dataclass
class Plan:
    """What a list of operations does: the graph after them, the exact change, one report per op."""

    after: KGData
    changes: ChangeSet  # exact: ChangeSet.replace_all(before, after)
    reports: list[dict] = field(default_factory=list)


def plan(data: KGData, ops: list[dict]) -> Plan:
    """Compute every operation in order on ``data`` (left untouched); raise on the first bad one.

    An error raised by an operation carries its position as ``error.op_index``.
    """
    if not isinstance(ops, list) or not ops:
        raise EditOpError("expected a non-empty JSON list of operations")
    current = data
    reports = []
    for i, op in enumerate(ops):
        try:
            cs, extra = _one(current, op)
            current = cs.apply_to(current)
        except TogError as exc:
            exc.op_index = i
            raise
        reports.append({"op": op.get("op"), **summary(cs), **extra})
    try:
        _check_added_edges(data, current)
    except TogError as exc:
        exc.op_index = None
        raise
    return Plan(current, ChangeSet.replace_all(data, current), reports)


def summary(cs: ChangeSet) -> dict:
    """Nodes and edges a change adds, removes and changes (the shape of the CLI's ``--json``)."""
    removed = {n.name for n in cs.remove_nodes}
    added = {n.name for n in cs.add_nodes}
    return {
        "added_nodes": [n.name for n in cs.add_nodes if n.name not in removed],
        "removed_nodes": [n.name for n in cs.remove_nodes if n.name not in added],
        "changed_nodes": sorted(added & removed),
        "added_edges": [[e.head, e.relation, e.tail, e.source] + ([e.score] if e.score is not None else [])
                        for e in cs.add_edges],
        "removed_edges": [[e.head, e.relation, e.tail, e.source] for e in cs.remove_edges],
    }


def changeset_ops(changes: ChangeSet) -> list[dict]:
    """Raw-record operations doing exactly ``changes`` (in the order ``ChangeSet.apply_to`` uses)."""
    ops: list[dict] = [{"op": "remove-edge", "edge": edge_json(e)} for e in changes.remove_edges]
    ops += [{"op": "remove-node", "name": n.name} for n in changes.remove_nodes]
    ops += [{"op": "add-node", "node": node_json(n)} for n in changes.add_nodes]
    ops += [{"op": "add-edge", "edge": edge_json(e)} for e in changes.add_edges]
    return ops


def node_json(n: Node) -> dict:
    return {"name": n.name, "type": n.type, "label": n.label, "source": n.source,
            "instance_count": n.instance_count, "gloss": n.gloss}


def edge_json(e: Edge) -> dict:
    return {"head": e.head, "relation": e.relation, "tail": e.tail, "source": e.source,
            "score": e.score, "evidence": e.evidence}


def node_from_json(doc) -> Node:
    doc = _obj(doc, "node")
    n = Node(_str(doc, "name"), _str(doc, "type"), _str(doc, "label"), _str(doc, "source"),
             _opt_int(doc, "instance_count"), _opt_str(doc, "gloss"))
    if n.type not in V.NODE_TYPES:
        raise EditOpError(f"node {n.name}: unknown type {n.type!r}; one of {', '.join(V.NODE_TYPES)}")
    return n


def edge_from_json(doc, key_only: bool = False) -> Edge:
    doc = _obj(doc, "edge")
    e = Edge(_str(doc, "head"), _str(doc, "relation"), _str(doc, "tail"), _str(doc, "source"),
             None if key_only else _opt_score(doc), None if key_only else _opt_str(doc, "evidence"))
    if e.relation not in V.RELATIONS:
        raise EditOpError(f"edge {e.head} -> {e.tail}: unknown relation {e.relation!r}; one of {', '.join(V.RELATIONS)}")
    return e


# ---------------------------------------------------------------------------- one operation
def _one(data: KGData, op) -> tuple[ChangeSet, dict]:
    if not isinstance(op, dict):
        raise EditOpError(f"an operation is a JSON object with an \"op\" field, not {type(op).__name__}")
    name = op.get("op")
    if name not in OPS:
        raise EditOpError(f"unknown op {name!r}; one of {', '.join(OPS)}")
    if name == "add-class":
        return edit.add_class(data, _str(op, "synset"), _opt_str(op, "label")), {}
    if name == "add-task":
        return edit.add_task(data, _str(op, "task"), _opt_str(op, "like"), _opt_str(op, "label")), {}
    if name in ("link", "unlink"):
        head = _resolve(data, _str(op, "head"), ("class", "concept"))
        return getattr(edit, name)(data, head, _str(op, "task")), {}
    if name == "remove-class":
        return edit.remove_class(data, _resolve(data, _str(op, "class"), ("class", "concept"))), {}
    if name == "remove-task":
        return edit.remove_task(data, _resolve(data, _str(op, "task"), ("task",))), {}
    if name == "import-edges":
        return _import_edges(data, op)
    if name == "add-node":
        return ChangeSet(add_nodes=[node_from_json(op.get("node"))]), {}
    if name == "remove-node":
        node = data.nodes.get(_str(op, "name"))
        return ChangeSet(remove_nodes=[node] if node else []), {}
    if name == "add-edge":
        return ChangeSet(add_edges=[edge_from_json(op.get("edge"))]), {}
    key = edge_from_json(op.get("edge"), key_only=True).key
    old = data.edges.get(key)
    return ChangeSet(remove_edges=[old] if old else []), {}


def _resolve(data: KGData, name: str, types: tuple[str, ...]) -> str:
    from kg.backends.frozen import FrozenBackend
    from kg.graph import KnowledgeGraph

    return KnowledgeGraph(FrozenBackend(data)).resolve(name, types)


def _import_edges(data: KGData, op: dict) -> tuple[ChangeSet, dict]:
    from kg.generators.import_file import read_edges

    rows = op.get("rows")
    if not isinstance(rows, list):
        raise EditOpError("import-edges needs \"rows\": a list of [head, relation, tail, score?] or objects")
    source = _opt_str(op, "source") or "comet"
    min_score = op.get("min_score", 0.0)
    if not isinstance(min_score, (int, float)) or isinstance(min_score, bool) or not 0.0 <= min_score <= 1.0:
        raise EditOpError("import-edges: min_score must be a number in [0, 1]")
    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", _opt_str(op, "name") or "request")[:64] or "request"
    lines = []
    for row in rows:
        if isinstance(row, list) and 3 <= len(row) <= 4:
            row = dict(zip(("head", "relation", "tail", "score"), row))
        lines.append(json.dumps(row))
    with tempfile.TemporaryDirectory(prefix="tog-import-") as tmp:
        path = Path(tmp) / f"{stem}.jsonl"
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        proposals, unresolved = read_edges(path, data)
    kept = [p for p in proposals if p.score is None or float(p.score) >= min_score]
    cs = edit.accept(kept, source, existing=data)
    return cs, {"imported": len(cs.add_edges), "below_min_score": len(proposals) - len(kept),
                "unresolved": [u.to_json() for u in unresolved]}


def _check_added_edges(before: KGData, after: KGData) -> None:
    """Every edge the operations add joins nodes of the graph, of the types its relation allows."""
    for key, e in after.edges.items():
        if before.edges.get(key) == e:
            continue
        heads, tails = V.RELATION_ENDPOINTS[e.relation]
        for end, allowed in ((e.head, heads), (e.tail, tails)):
            node = after.nodes.get(end)
            if node is None:
                raise EditOpError(f"edge {e.head} -{e.relation}-> {e.tail}: unknown node {end!r} (add it first)")
            if node.type not in allowed:
                raise EditOpError(f"edge {e.head} -{e.relation}-> {e.tail}: {end} is a {node.type}, "
                                  f"{e.relation} needs {' or '.join(sorted(allowed))}")
        if e.score is not None and not (0.0 <= e.score <= 1.0):
            raise EditOpError(f"edge {e.head} -{e.relation}-> {e.tail}: score {e.score} outside [0, 1]")


# ---------------------------------------------------------------------------- fields
def _obj(doc, what: str) -> dict:
    if not isinstance(doc, dict):
        raise EditOpError(f"\"{what}\" must be a JSON object")
    return doc


def _str(doc: dict, key: str) -> str:
    value = doc.get(key)
    if not isinstance(value, str) or not value.strip():
        raise EditOpError(f"{doc.get('op') or 'record'}: field \"{key}\" must be a non-empty string")
    return value


def _opt_str(doc: dict, key: str) -> str | None:
    value = doc.get(key)
    if value is not None and not isinstance(value, str):
        raise EditOpError(f"{doc.get('op') or 'record'}: field \"{key}\" must be a string")
    return value


def _opt_int(doc: dict, key: str) -> int | None:
    value = doc.get(key)
    if value is not None and (not isinstance(value, int) or isinstance(value, bool) or value < 0):
        raise EditOpError(f"field \"{key}\" must be a non-negative integer")
    return value


def _opt_score(doc: dict) -> float | None:
    value = doc.get("score")
    if value is None:
        return None
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise EditOpError("field \"score\" must be a number in [0, 1] or null")
    return float(value)


__all__ = [
    "OPS",
    "EditOpError",
    "Plan",
    "changeset_ops",
    "edge_from_json",
    "edge_json",
    "node_from_json",
    "node_json",
    "plan",
    "summary",
]
