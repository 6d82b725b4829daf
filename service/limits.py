"""Request-body limits as a plain ASGI middleware (outermost, so nothing reads an oversize body).

A declared ``Content-Length`` above the limit is answered 413 before the body is read; a chunked
body is counted as it streams and cut at the limit (413, and the application sees a disconnect).
``limits`` maps a path prefix to its own limit (``/v1/grasps`` takes point clouds).
"""
from __future__ import annotations

from service.errors import json_error


class BodyLimit:
    def __init__(self, app, default: int, limits: dict[str, int] | None = None):
        self.app = app
        self.default = int(default)
        self.limits = dict(limits or {})

    def limit_for(self, path: str) -> int:
        for prefix, limit in self.limits.items():
            if path.startswith(prefix):
                return limit
        return self.default

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        limit = self.limit_for(scope.get("path", ""))
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    return await _respond(send, 400, json_error(400, "malformed Content-Length header"))
                if declared > limit:
                    return await _respond(send, 413, _too_large(limit))
                break
        state = {"received": 0, "answered": False, "started": False}

        async def counted_receive():
            if state["answered"]:
                return {"type": "http.disconnect"}
            message = await receive()
            if message["type"] == "http.request":
                state["received"] += len(message.get("body", b""))
                if state["received"] > limit:
                    if not state["started"]:
                        state["answered"] = True
                        await _respond(send, 413, _too_large(limit))
                    return {"type": "http.disconnect"}
            return message

        async def guarded_send(message):
            if state["answered"]:
                return  # we already answered 413; drop what the application tries to send
            if message["type"] == "http.response.start":
                state["started"] = True
            await send(message)

        await self.app(scope, counted_receive, guarded_send)


def _too_large(limit: int) -> bytes:
    return json_error(413, f"request body larger than the limit of {limit} bytes (see `tog serve --max-body/--max-cloud`)",
                      type="TooLarge", limit=limit)


async def _respond(send, status: int, body: bytes) -> None:
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
