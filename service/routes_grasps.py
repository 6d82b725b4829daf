"""``POST /v1/grasps``: a point cloud + task + object -> the ranked grasps ``tog infer`` writes.

The cloud comes as the body (``.npy`` as ``application/x-npy`` or ``application/octet-stream``,
``.ply`` as ``application/x-ply``, ``.pcd`` as ``application/x-pcd``, ``.xyz`` as ``text/plain``)
with ``task`` and ``object`` in the query string, or as ``multipart/form-data`` with a file field
``cloud`` (its name's suffix tells the format) and ``task`` / ``object`` fields. The answer is the
``grasps.json`` document of ``tog infer`` (poses in the input frame, best first), computed on the
served graph's current version, so a class added through ``POST /v1/edits`` can be grasped at once.

torch, open3d and the grasp package are imported on the first call only: a service that never
answers this route never loads them. One cloud is scored at a time; others wait their turn.
"""
from __future__ import annotations

import json
import tempfile
import threading
import uuid
from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Query, Request
from starlette.concurrency import run_in_threadpool
from starlette.responses import Response

from kg.errors import TogError
from service import schemas
from service.answers import current_snapshot, dumps
from service.errors import ServiceError

router = APIRouter()

SUFFIX_BY_TYPE = {"application/x-npy": ".npy", "application/octet-stream": ".npy", "application/x-ply": ".ply",
                  "application/ply": ".ply", "application/x-pcd": ".pcd", "text/plain": ".xyz", "text/x-xyz": ".xyz"}
SUFFIXES = (".npy", ".ply", ".pcd", ".xyz")
SNAPSHOT_BACKEND = "tog-serve-snapshot"
_one_at_a_time = threading.Lock()


class _SnapshotSpec:
    """A registry entry: ``tog-serve-snapshot:KEY`` opens the service's snapshot KEY (in this process)."""

    snapshots: dict = {}

    @classmethod
    def from_spec(cls, arg, **_):
        from kg.backends.frozen import FrozenBackend

        data, where = cls.snapshots[arg]
        return FrozenBackend(data, where)


def _run_dir(request: Request) -> Path:
    configured = request.app.state.config.checkpoint
    if configured:
        return Path(configured)
    from grasp.infer import default_run_dir

    d = default_run_dir()
    if not (d / "config.json").is_file():
        raise ServiceError(503, "no grasp model: start the service with `tog serve --checkpoint RUN` (a `tog train` "
                                "run folder), or run `tog infer` once to train the default model")
    return d


def _infer(snap, run_dir: Path, cloud: bytes, suffix: str, task: str, obj: str, params: dict) -> dict:
    from kg.backends.registry import register

    register(SNAPSHOT_BACKEND, _SnapshotSpec)
    from grasp.infer import infer, write_outputs

    key = uuid.uuid4().hex
    _SnapshotSpec.snapshots[key] = (snap.data, snap.where)
    try:
        with _one_at_a_time, tempfile.TemporaryDirectory(prefix="tog-grasps-") as tmp:
            path = Path(tmp) / f"cloud{suffix}"
            path.write_bytes(cloud)
            try:
                res = infer(str(path), task, obj, run_dir=run_dir, kg_spec=f"{SNAPSHOT_BACKEND}:{key}",
                            progress=False, **params)
            except TogError as exc:
                if str(path) not in str(exc):
                    raise
                raise ServiceError(422, str(exc).replace(str(path), "the uploaded cloud")) from None
            write_outputs(res, Path(tmp) / "out", render=False)
            doc = json.loads((Path(tmp) / "out" / "grasps.json").read_text(encoding="utf-8"))
    finally:
        _SnapshotSpec.snapshots.pop(key, None)
    doc.setdefault("graph", {})["spec"] = snap.where
    doc["graph"]["version"] = snap.version
    return doc


@router.post("/v1/grasps", tags=["grasps"], openapi_extra={"requestBody": {"required": True, "content": {
    "application/x-npy": {"schema": {"type": "string", "format": "binary"}},
    "application/x-ply": {"schema": {"type": "string", "format": "binary"}},
    "multipart/form-data": {"schema": {"type": "object", "required": ["cloud"], "properties": {
        "cloud": {"type": "string", "format": "binary"}, "task": {"type": "string"}, "object": {"type": "string"}}}}}}},
    responses={413: {"model": schemas.ErrorOut}, 415: {"model": schemas.ErrorOut}, 422: {"model": schemas.ErrorOut},
               503: {"model": schemas.ErrorOut, "description": "no trained model"}})
async def grasps(request: Request,
                 task: Annotated[str | None, Query(description="a task of the graph (pour, handover, ...)")] = None,
                 obj: Annotated[str | None, Query(alias="object", description="object class: mug.n.04 or mug")] = None,
                 candidates: Annotated[int, Query(ge=1, le=5000)] = 600,
                 keep: Annotated[int, Query(ge=1, le=1000, description="candidates scored")] = 50,
                 seed: int = 0, no_table: bool = False, scale: Annotated[float, Query(gt=0)] = 1.0,
                 voxel: Annotated[float | None, Query(gt=0)] = None,
                 object_index: Annotated[int | None, Query(ge=0)] = None):
    """Segment the table, sample stable grasps, score them for the task, answer them ranked (``tog infer``'s JSON)."""
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype == "multipart/form-data":
        limit = request.app.state.config.max_cloud
        try:
            form = await request.form(max_files=1, max_fields=8, max_part_size=limit)
        except Exception as exc:
            raise ServiceError(400, f"malformed multipart body: {exc}") from None
        upload = form.get("cloud")
        if upload is None or isinstance(upload, str):
            raise ServiceError(422, "multipart body needs a file field \"cloud\"")
        cloud = await upload.read()
        suffix = Path(upload.filename or "").suffix.lower() or ".npy"
        task = task or (form.get("task") if isinstance(form.get("task"), str) else None)
        obj = obj or (form.get("object") if isinstance(form.get("object"), str) else None)
    elif ctype in SUFFIX_BY_TYPE:
        cloud = await request.body()
        suffix = SUFFIX_BY_TYPE[ctype]
    else:
        raise ServiceError(415, f"unsupported cloud type {ctype or '(none)'!r}: send application/x-npy, "
                                "application/x-ply, application/x-pcd, text/plain (.xyz) or multipart/form-data")
    if suffix not in SUFFIXES:
        raise ServiceError(415, f"unknown cloud format {suffix!r}; one of {', '.join(SUFFIXES)}")
    if not cloud:
        raise ServiceError(400, "empty cloud")
    if not task or not obj:
        raise ServiceError(422, "name the task and the object: ?task=pour&object=mug")
    run_dir = _run_dir(request)
    snap = await current_snapshot(request.app.state.graph)
    params = {"n_candidates": candidates, "n_scored": keep, "seed": seed, "remove_table": not no_table,
              "scale": scale, "voxel": voxel, "object_index": object_index}
    doc = await run_in_threadpool(_infer, snap, run_dir, cloud, suffix, task, obj, params)
    return Response(dumps(doc), media_type="application/json", headers={"ETag": f'"{snap.version}"'})
