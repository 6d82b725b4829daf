"""Errors as JSON ``{"error": "...", "type": "..."}`` with the right HTTP status.

Library errors (:class:`kg.errors.TogError` and its kinds) map by class; the service's own refusals
are :class:`ServiceError` with a status. Every handler answers one line of text in ``error``, never a
traceback; an unexpected exception is logged on the server and answered as a plain 500.
"""
from __future__ import annotations

import json
import logging

from kg.errors import TogError

log = logging.getLogger("tog.service")

# class name (anywhere in the exception's MRO) -> status; the first match in MRO order wins
STATUS_BY_CLASS = {
    "UnknownNodeError": 404,
    "AmbiguousNameError": 400,
    "VariantError": 400,
    "EditOpError": 422,
    "ImportFormatError": 422,
    "EditError": 409,
    "InferError": 422,
    "GraspError": 422,
    "ReadOnlyError": 403,
    "UnknownGeneratorError": 400,
    "EmptyStoreError": 503,
    "BackendError": 503,
}


class ServiceError(TogError):
    """A refusal of the service itself: ``status`` and a one-line message (plus extra JSON fields)."""

    def __init__(self, status: int, message: str, headers: dict | None = None, kind: str | None = None, **extra):
        super().__init__(message)
        self.status = status
        self.kind = kind or "ServiceError"
        self.headers = headers or {}
        self.extra = extra


def status_of(exc: BaseException) -> int:
    if isinstance(exc, ServiceError):
        return exc.status
    for cls in type(exc).__mro__:
        if cls.__name__ in STATUS_BY_CLASS:
            return STATUS_BY_CLASS[cls.__name__]
    return 400 if isinstance(exc, TogError) else 500


def payload(exc: BaseException) -> dict:
    """The JSON body for ``exc``: ``error`` (one line), ``type`` and what a client needs to act."""
    if not isinstance(exc, TogError):
        return {"error": "internal error (see the server log)", "type": "InternalError"}
    doc = {"error": " ".join(str(exc).split()), "type": getattr(exc, "kind", None) or type(exc).__name__}
    for attr in ("suggestions", "candidates", "name"):
        value = getattr(exc, attr, None)
        if value is not None and not callable(value):
            doc[attr] = value
    if getattr(exc, "op_index", None) is not None:
        doc["op"] = exc.op_index
    if isinstance(exc, ServiceError):
        doc.update(exc.extra)
    return doc


def error_body(exc: BaseException) -> tuple[int, bytes, dict]:
    """``(status, JSON bytes, headers)`` for an exception."""
    status = status_of(exc)
    if status >= 500 and not isinstance(exc, TogError):
        log.error("unexpected error", exc_info=exc)
    headers = dict(getattr(exc, "headers", None) or {}) if isinstance(exc, ServiceError) else {}
    return status, json.dumps(payload(exc)).encode(), headers


def json_error(status: int, message: str, **extra) -> bytes:
    return json.dumps({"error": message, **extra}).encode()
