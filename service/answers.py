"""Read answers computed once per graph version and kept as ready-to-send bytes.

    >>> return await answer(request, state, ("affords", node, explain), lambda g: {...})

``compute(graph)`` runs in a worker thread on the current :class:`~service.state.Snapshot`'s
graph; its JSON (or the JSON error it raised, 4xx only) is cached in the snapshot under ``key``.
Requests arriving while an answer is being computed wait for it instead of computing it again.
Every 200 carries ``ETag: "<version>"`` and a matching ``If-None-Match`` gets 304.

:class:`CachedReads`, the outermost ASGI layer, also files each cached answer under the request's
path, query string and ``Accept``; the next identical ``GET`` on the same version is sent from
there without entering the application (no routing, no parameter parsing): the hot path of a robot
asking the same questions many times a second.
"""
from __future__ import annotations

import asyncio
import json
from collections.abc import Callable
from typing import Any, NamedTuple

from starlette.concurrency import run_in_threadpool
from starlette.responses import Response

from service.errors import error_body

JSON = "application/json"


class Answer(NamedTuple):
    status: int
    body: bytes
    media_type: str
    headers: dict


def dumps(doc: Any) -> bytes:
    return json.dumps(doc, ensure_ascii=False, separators=(",", ":"), default=str).encode("utf-8")


async def current_snapshot(state):
    """The snapshot to answer from, re-reading the store in a thread only when it is due."""
    snap = state.fresh_snapshot()
    if snap is None:
        snap = await run_in_threadpool(state.snapshot)
    return snap


async def answer(request, state, key: tuple, compute: Callable, media_type: str = JSON,
                 raw: bool = False) -> Response:
    """The cached answer for ``key`` on the current version (computing it on a miss).

    ``compute(graph)`` returns a JSON-able document, or bytes when ``raw`` is true.
    """
    snap = await current_snapshot(state)
    entry = snap.answers.get(key)
    if entry is None:
        fut = asyncio.get_running_loop().create_future()
        cache = snap.answers
        if len(cache) >= state.config.cache_size:
            cache.clear()
        cache[key] = fut
        try:
            entry = await run_in_threadpool(_compute, snap, compute, media_type, raw)
        except BaseException as exc:
            cache.pop(key, None)
            fut.set_exception(exc)
            fut.exception()  # retrieved: no "never retrieved" warning when nobody waited
            raise
        if entry.status < 500:
            cache[key] = entry
        else:
            cache.pop(key, None)
        fut.set_result(entry)
    elif isinstance(entry, asyncio.Future):
        entry = await asyncio.shield(entry)
    return respond(request, snap.version, entry)


def _compute(snap, compute: Callable, media_type: str, raw: bool) -> Answer:
    try:
        doc = compute(snap.graph)
    except Exception as exc:
        status, body, headers = error_body(exc)
        return Answer(status, body, JSON, headers)
    return Answer(200, doc if raw else dumps(doc), media_type, {})


def respond(request, version: str, entry: Answer) -> Response:
    if request.method == "GET":
        request.scope["tog.answer"] = (version, entry)
    etag = f'"{version}"'
    headers = {"ETag": etag, **entry.headers} if entry.status == 200 else dict(entry.headers)
    if entry.status == 200:
        inm = request.headers.get("if-none-match")
        if inm is not None and (inm.strip() == "*" or etag in [t.strip().removeprefix("W/") for t in inm.split(",")]):
            return Response(status_code=304, headers={"ETag": etag})
    return Response(entry.body, status_code=entry.status, media_type=entry.media_type, headers=headers)


class CachedReads:
    """ASGI wrapper: answer a ``GET`` from the current version's cache when it is there."""

    def __init__(self, app, state):
        self.app = app
        self.state = state

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["method"] != "GET":
            return await self.app(scope, receive, send)
        snap = self.state.fresh_snapshot()
        accept = inm = b""
        for name, value in scope["headers"]:
            if name == b"accept":
                accept = value
            elif name == b"if-none-match":
                inm = value
        key = (scope["path"], scope["query_string"], accept)
        if snap is not None:
            hit = snap.http.get(key)
            if hit is not None:
                start, body, etag = hit
                if inm and etag is not None and _matches_inm(inm, etag):
                    await send({"type": "http.response.start", "status": 304, "headers": [(b"etag", etag)]})
                    await send({"type": "http.response.body", "body": b""})
                    return
                await send(start)
                await send({"type": "http.response.body", "body": body})
                return
        await self.app(scope, receive, send)
        filed = scope.get("tog.answer")
        if filed is not None:
            version, entry = filed
            current = self.state.fresh_snapshot()
            if current is not None and current.version == version:
                if len(current.http) >= self.state.config.cache_size:
                    current.http.clear()
                current.http[key] = _messages(version, entry)


def _matches_inm(header: bytes, etag: bytes) -> bool:
    if header.strip() == b"*":
        return True
    return etag in [t.strip().removeprefix(b"W/") for t in header.split(b",")]


def _messages(version: str, entry: Answer) -> tuple[dict, bytes, bytes | None]:
    etag = f'"{version}"'.encode() if entry.status == 200 else None
    headers = [(b"content-type", entry.media_type.encode()), (b"content-length", str(len(entry.body)).encode())]
    if etag is not None:
        headers.append((b"etag", etag))
    headers += [(k.lower().encode(), str(v).encode()) for k, v in entry.headers.items() if k.lower() != "etag"]
    return {"type": "http.response.start", "status": entry.status, "headers": headers}, entry.body, etag
