"""Read routes: health, stats, affords, used-for, nodes, hierarchy, suggestions, adjacency, records.

Every answer is computed on the current graph version and cached (see :mod:`service.answers`);
names are resolved as the CLI resolves them, and an unknown one answers 404 with suggestions.
"""
from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request
from starlette.responses import Response

from kg.errors import TogError
from service import schemas
from service.answers import answer, current_snapshot, dumps
from service.errors import error_body

router = APIRouter()

ERRORS = {404: {"model": schemas.ErrorOut, "description": "unknown name (with suggestions)"},
          400: {"model": schemas.ErrorOut, "description": "ambiguous name or bad parameter"},
          503: {"model": schemas.ErrorOut, "description": "the store is unavailable"}}
VariantQ = Annotated[str | None, Query(description="graph variant: tasks, wordnet, generated, instances joined by '+' "
                                                   "(default: everything; for stats: tasks+wordnet)")]
MinScoreQ = Annotated[float, Query(ge=0.0, le=1.0, description="keep generated edges with at least this score")]
HIER = ("class", "concept")


def _plus(variant: str | None) -> str | None:
    """``tasks wordnet`` (a ``+`` decoded as a space by a query string) -> ``tasks+wordnet``."""
    return None if variant is None else "+".join(variant.split())


def _variant(variant: str | None) -> str:
    from kg.variants import ALL

    return ALL if variant is None else _plus(variant)


def _state(request: Request):
    return request.app.state.graph


@router.get("/healthz", tags=["service"], response_model=schemas.Health,
            responses={503: {"model": schemas.ErrorOut, "description": "the store is unavailable"}})
async def healthz(request: Request):
    """The backend, the graph version and the uptime (503 while the store cannot be read)."""
    state = _state(request)
    try:
        snap = await current_snapshot(state)
    except TogError as exc:
        status = error_body(exc)[0]
        return Response(dumps({"error": " ".join(str(exc).split()), "type": type(exc).__name__,
                               "status": "unavailable", "backend": state.where,
                               "uptime_s": round(state.uptime(), 3)}), status_code=status, media_type="application/json")
    doc = {"status": "ok", "backend": state.where, "version": snap.version, "uptime_s": round(state.uptime(), 3),
           "writable": request.app.state.config.token is not None and state.store_writable,
           "nodes": len(snap.data.nodes), "edges": len(snap.data.edges), "commits": state.commits}
    return Response(dumps(doc), media_type="application/json", headers={"ETag": f'"{snap.version}"'})


@router.get("/v1/stats", tags=["graph"], responses=ERRORS)
async def stats(request: Request, variant: VariantQ = None, min_score: MinScoreQ = 0.0):
    """Nodes and edges of a graph variant, by type, relation and source (default variant tasks+wordnet)."""
    variant = _plus(variant)
    return await answer(request, _state(request), ("stats", variant, min_score),
                        lambda g: g.stats(variant, min_score))


@router.get("/v1/affords/{node}", tags=["graph"], response_model=schemas.AffordsOut, responses=ERRORS)
async def affords(request: Request, node: Annotated[str, Path(description="object class or concept: mug, mug.n.04")],
                  explain: Annotated[bool, Query(description="include the evidence of each task")] = False,
                  variant: VariantQ = None, min_score: MinScoreQ = 0.0):
    """Tasks an object class (or any concept) affords, best first."""
    v = _variant(variant)

    def compute(g):
        result = g.affords(node, v, min_score)
        name = g.resolve(node, HIER)
        tasks = []
        for a in result:
            doc = a.to_json()
            if not explain:
                doc.pop("evidence", None)
            tasks.append(doc)
        from kg.variants import Variant

        return {"node": name, "variant": Variant.parse(v, min_score).name, "tasks": tasks}

    return await answer(request, _state(request), ("affords", node, explain, v, min_score), compute)


@router.get("/v1/used-for/{task}", tags=["graph"], response_model=schemas.UsedForOut, responses=ERRORS)
async def used_for(request: Request, task: str, variant: VariantQ = None, min_score: MinScoreQ = 0.0):
    """Object classes (and concepts) that can be used for a task."""
    v = _variant(variant)

    def compute(g):
        from kg.variants import Variant

        edges = g.used_for(task, v, min_score)
        return {"task": g.resolve(task, ("task",)), "variant": Variant.parse(v, min_score).name,
                "classes": [{"class": e.head, "source": e.source, "score": e.score} for e in edges]}

    return await answer(request, _state(request), ("used_for", task, v, min_score), compute)


@router.get("/v1/nodes/{name}", tags=["graph"], responses=ERRORS)
async def show(request: Request, name: str):
    """One node: type, label, source, parents, children, tasks (or classes), instances."""
    return await answer(request, _state(request), ("show", name), lambda g: g.show(name))


@router.get("/v1/nodes/{name}/{listing}", tags=["graph"], responses=ERRORS)
async def listing(request: Request, name: str, listing: Literal["ancestors", "descendants", "neighbours"],
                  variant: VariantQ = None, min_score: MinScoreQ = 0.0):
    """Hypernyms above a node (ancestors), classes and concepts below it (descendants), or every edge
    touching it (neighbours; honours variant and min_score)."""
    v = _variant(variant)

    def compute(g):
        if listing == "neighbours":
            return {"node": g.resolve(name), "edges": g.neighbours(name, v, min_score)}
        return {"node": g.resolve(name, HIER), listing: getattr(g, listing)(name, v)}

    return await answer(request, _state(request), (listing, name, v, min_score), compute)


@router.get("/v1/suggest/{cls}", tags=["graph"], responses=ERRORS)
async def suggest(request: Request, cls: Annotated[str, Path(description="object class or concept")],
                  top_k: Annotated[int, Query(ge=1, le=1000)] = 10, min_score: MinScoreQ = 0.0,
                  method: Literal["embedding", "wordnet", "both"] = "both"):
    """Proposed Used-For edges for a class (nothing is stored; accept them with POST /v1/edits).

    ``embedding`` and ``both`` use the sentence model (the first call loads it); ``wordnet`` does not."""
    def compute(g):
        from kg import generators

        head = g.resolve(cls, HIER)
        proposals = generators.get(method).propose(g.data(), head=head, top_k=top_k, min_score=min_score)
        return {"class": head, "method": method,
                "proposals": [{"head": p.head, "relation": p.relation, "tail": p.tail,
                               "score": round(float(p.score), 4), "evidence": p.evidence} for p in proposals]}

    return await answer(request, _state(request), ("suggest", cls, top_k, min_score, method), compute)


NPZ_TYPES = ("application/x-npz", "application/octet-stream")


@router.get("/v1/adjacency", tags=["graph"], responses={
    **ERRORS, 200: {"content": {"application/json": {}, "application/x-npz": {}},
                    "description": "JSON arrays, or a numpy .npz when Accept asks for application/x-npz"}})
async def adjacency(request: Request, variant: VariantQ = None, min_score: MinScoreQ = 0.0):
    """A graph variant as arrays (the export the grasp models read); default variant tasks+wordnet.

    ``names``, ``labels`` and ``node_type`` ``(V,)``, ``edge_index`` ``(2, E)``, ``edge_type``
    and ``edge_score`` ``(E,)``, plus ``digest``. ``Accept: application/x-npz`` gives a numpy
    ``.npz`` of the same arrays."""
    accept = request.headers.get("accept", "")
    npz = any(t in accept for t in NPZ_TYPES)
    variant = _plus(variant)

    def compute(g):
        from kg.adjacency import NODE_TYPES, RELATIONS

        adj = g.adjacency(variant, min_score)
        if npz:
            import io

            import numpy as np

            buf = io.BytesIO()
            np.savez(buf, names=np.array(adj.names, dtype=str), labels=np.array(adj.labels, dtype=str),
                     node_type=adj.node_type, edge_index=adj.edge_index, edge_type=adj.edge_type,
                     edge_score=adj.edge_score, variant=np.array(adj.variant), digest=np.array(adj.digest))
            return buf.getvalue()
        return {"variant": adj.variant, "digest": adj.digest, "node_types": list(NODE_TYPES),
                "relations": list(RELATIONS), "names": list(adj.names), "labels": list(adj.labels),
                "node_type": adj.node_type.tolist(), "edge_index": adj.edge_index.tolist(),
                "edge_type": adj.edge_type.tolist(), "edge_score": adj.edge_score.tolist()}

    return await answer(request, _state(request), ("adjacency", variant, min_score, npz), compute,
                        media_type="application/x-npz" if npz else "application/json", raw=npz)


@router.get("/v1/graph", tags=["records"])
async def records(request: Request):
    """Every record (nodes and edges, every field) and the version: what a client backend loads."""
    def compute(g):
        from kg.edit_ops import edge_json, node_json

        data = g.backend.load()  # may be empty (a store to fill with POST /v1/edits)
        return {"backend": g.backend.describe(), "nodes": [node_json(n) for n in data.nodes.values()],
                "edges": [edge_json(e) for e in data.edges.values()]}

    return await answer(request, _state(request), ("records",), compute)


@router.get("/v1/edges", tags=["records"])
async def edges(request: Request, head: str | None = None, tail: str | None = None,
                relation: Literal["is_a", "used_for", "instance_of"] | None = None, source: str | None = None):
    """Edge records matching every given field (exact names)."""
    def compute(g):
        from kg.edit_ops import edge_json

        data = g.backend.load()
        return {"edges": [edge_json(e) for e in sorted(data.edges.values(), key=lambda e: e.key)
                          if (head is None or e.head == head) and (tail is None or e.tail == tail)
                          and (relation is None or e.relation == relation) and (source is None or e.source == source)]}

    return await answer(request, _state(request), ("edges", head, tail, relation, source), compute)
