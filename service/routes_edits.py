"""``POST /v1/edits``: a JSON list of operations, applied as one atomic change.

Needs ``Authorization: Bearer <token>``, checked before the body is read. ``If-Match:
"<version>"`` makes the change conditional on the graph still being at that version (412
otherwise: another writer got there first). The answer carries the new version, also as ``ETag``.
A body that is not JSON answers 400; operations that do not fit their schema answer 422.
"""
from __future__ import annotations

import asyncio
import json
from functools import lru_cache
from typing import Annotated

from fastapi import APIRouter, Header, Request
from pydantic import TypeAdapter, ValidationError
from starlette.responses import Response

from service import schemas
from service.answers import dumps
from service.auth import require_writer
from service.errors import ServiceError
from service.state import parse_etags

router = APIRouter()
OPS_REF = "#/components/schemas/{model}"


@lru_cache(maxsize=1)
def ops_adapter() -> TypeAdapter:
    return TypeAdapter(list[schemas.EditOp])


def ops_schema() -> tuple[dict, dict]:
    """(the request-body schema, the models it refers to) for the OpenAPI document."""
    schema = ops_adapter().json_schema(ref_template=OPS_REF)
    defs = schema.pop("$defs", {})
    schema["minItems"] = 1
    return schema, defs


def validation_message(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors()[:3]:
        loc = ".".join(str(x) for x in err["loc"])
        parts.append(f"{loc}: {err['msg']}" if loc else err["msg"])
    more = len(exc.errors()) - 3
    return "invalid operations: " + "; ".join(parts) + (f" (+{more} more)" if more > 0 else "")


@router.post("/v1/edits", tags=["edits"], response_model=schemas.EditResult,
             openapi_extra={"requestBody": {"required": True, "content": {"application/json": {
                 "schema": {"$ref": "#/components/schemas/EditOps"}}}}},
             responses={400: {"model": schemas.ErrorOut, "description": "the body is not JSON"},
                        401: {"model": schemas.ErrorOut, "description": "no token"},
                        403: {"model": schemas.ErrorOut, "description": "wrong token, or a read-only service or store"},
                        404: {"model": schemas.ErrorOut, "description": "an operation names an unknown node"},
                        409: {"model": schemas.ErrorOut, "description": "an operation conflicts with the graph"},
                        412: {"model": schemas.ErrorOut, "description": "If-Match names an older version"},
                        413: {"model": schemas.ErrorOut, "description": "the body is larger than the limit"},
                        422: {"model": schemas.ErrorOut, "description": "malformed operations"},
                        503: {"model": schemas.ErrorOut, "description": "the store is unavailable; nothing changed"}})
async def post_edits(request: Request,
                     if_match: Annotated[str | None, Header(description='"<version>" from an ETag, or *')] = None):
    """Apply the operations in order as one change: all of them are stored, or none.

    Operations: ``add-class`` {synset, label?}, ``add-task`` {task, like?, label?}, ``link`` /
    ``unlink`` {head, task}, ``remove-class`` {class}, ``remove-task`` {task}, ``import-edges``
    {rows, source?, min_score?}, and raw records ``add-node`` {node}, ``remove-node`` {name},
    ``add-edge`` {edge}, ``remove-edge`` {edge}.
    """
    require_writer(request)
    body = await request.body()
    try:
        doc = json.loads(body)
    except ValueError as exc:
        raise ServiceError(400, f"the body is not JSON ({exc})") from None
    if not isinstance(doc, list) or not doc:
        raise ServiceError(422, "expected a non-empty JSON list of operations")
    try:
        ops = ops_adapter().validate_python(doc)
    except ValidationError as exc:
        raise ServiceError(422, validation_message(exc)) from None
    state = request.app.state.graph
    future = state.submit([schemas.op_dict(op) for op in ops], parse_etags(if_match))
    result = await asyncio.wrap_future(future)
    return Response(dumps(result), media_type="application/json", headers={"ETag": f'"{result["version"]}"'})
