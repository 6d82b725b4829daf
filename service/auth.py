"""Bearer-token check for writes: 401 without a token, 403 with a wrong one, 403 on a read-only service.

The comparison is constant-time (:func:`hmac.compare_digest`); neither the expected nor the
offered token is ever logged or echoed in an answer.
"""
from __future__ import annotations

import hmac

from fastapi import Request

from service.errors import ServiceError

CHALLENGE = {"WWW-Authenticate": 'Bearer realm="tog"'}


def require_writer(request: Request) -> None:
    """FastAPI dependency of every write route."""
    expected: bytes | None = request.app.state.config.token
    if expected is None:
        raise ServiceError(403, "this service is read-only: start it with `tog serve --token-file FILE` to accept edits",
                           kind="ReadOnlyError")
    header = request.headers.get("authorization")
    if not header:
        raise ServiceError(401, "edits need a token: send `Authorization: Bearer <token>`", headers=CHALLENGE, kind="AuthError")
    scheme, _, offered = header.partition(" ")
    if scheme.lower() != "bearer" or not offered.strip():
        raise ServiceError(401, "malformed Authorization header: expected `Bearer <token>`", headers=CHALLENGE, kind="AuthError")
    if not hmac.compare_digest(offered.strip().encode("utf-8", "surrogateescape"), expected):
        raise ServiceError(403, "wrong token", kind="AuthError")
