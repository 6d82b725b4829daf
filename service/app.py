"""The ASGI application: ``create_app(config)`` wires the graph state, the routes and the error handlers.

    >>> from service.app import create_app
    >>> from service.config import ServiceConfig
    >>> app = create_app(ServiceConfig(spec="oxigraph:/srv/kg"))     # any ASGI server can run it

``tog serve`` (:mod:`service.server`) runs it on uvicorn. OpenAPI is at ``/openapi.json``, the
interactive docs at ``/docs`` (Swagger UI) and ``/redoc``, with their scripts served by the
service itself (no CDN: the docs work on a robot with no internet access).
"""
from __future__ import annotations

import logging
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.requests import ClientDisconnect
from starlette.responses import Response

from kg.errors import TogError
from service.config import ServiceConfig
from service.errors import error_body, json_error
from service.limits import BodyLimit
from service.state import GraphState

log = logging.getLogger("tog.service")

DESCRIPTION = """The tog knowledge graph over HTTP: which tasks an object affords, which objects serve a task,
the WordNet hierarchy, SPARQL, atomic edits and task-oriented grasps.

Reads are open; `POST /v1/edits` needs `Authorization: Bearer <token>` (the service is read-only
without `--token-file`). Every read carries `ETag: "<graph version>"`; send it back as `If-Match`
on an edit to make it conditional (412 when someone else changed the graph first). Errors are
JSON `{"error": "..."}`."""


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("tog")
    except Exception:
        return "0"


def create_app(config: ServiceConfig, state: GraphState | None = None) -> FastAPI:
    """The application for ``config`` (opens the backend now: a bad spec or a locked store raises here)."""
    from fastapi_offline import FastAPIOffline

    from service import routes_edits, routes_graph, routes_grasps, routes_sparql, schemas

    state = state or GraphState(config)

    @asynccontextmanager
    async def lifespan(app):
        if state._writer is None:
            state.start()
        try:
            yield
        finally:
            state.stop()

    app = FastAPIOffline(title="tog knowledge-graph service", version=_version(), description=DESCRIPTION,
                         lifespan=lifespan, swagger_ui_parameters={"validatorUrl": None},
                         static_url="/docs-assets")
    app.state.config = config
    app.state.graph = state
    app.add_middleware(BodyLimit, default=config.max_body, limits={"/v1/grasps": config.max_cloud})

    for module in (routes_graph, routes_sparql, routes_edits, routes_grasps):
        app.include_router(module.router)

    @app.exception_handler(TogError)
    async def tog_error(request: Request, exc: TogError):
        status, body, headers = error_body(exc)
        return Response(body, status_code=status, media_type="application/json", headers=headers)

    @app.exception_handler(RequestValidationError)
    async def invalid_request(request: Request, exc: RequestValidationError):
        parts = []
        for err in exc.errors()[:3]:
            loc = ".".join(str(x) for x in err.get("loc", ()) if x != "body")
            parts.append(f"{loc}: {err.get('msg')}" if loc else str(err.get("msg")))
        return Response(json_error(422, "invalid request: " + "; ".join(parts)), status_code=422,
                        media_type="application/json")

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException):
        if exc.status_code == 404:
            message = f"no route {request.method} {request.url.path} (see /docs)"
        elif exc.status_code == 405:
            message = f"{request.method} is not allowed on {request.url.path}"
        else:
            message = str(exc.detail)
        return Response(json_error(exc.status_code, message), status_code=exc.status_code,
                        media_type="application/json", headers=getattr(exc, "headers", None))

    @app.exception_handler(ClientDisconnect)
    async def client_left(request: Request, exc: ClientDisconnect):
        return Response(status_code=400)  # nobody reads it (or the body limit already answered 413)

    @app.exception_handler(Exception)
    async def unexpected(request: Request, exc: Exception):
        status, body, headers = error_body(exc)
        return Response(body, status_code=status, media_type="application/json", headers=headers)

    def openapi():
        if app.openapi_schema is None:
            from fastapi.openapi.utils import get_openapi

            doc = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes)
            ops, defs = routes_edits.ops_schema()
            components = doc.setdefault("components", {}).setdefault("schemas", {})
            components.update(defs)
            components["EditOps"] = ops
            components.setdefault("ErrorOut", schemas.ErrorOut.model_json_schema(ref_template="#/components/schemas/{model}"))
            error_ref = {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorOut"}}}
            for ops_of_path in doc["paths"].values():
                for op in ops_of_path.values():
                    if "422" in op.get("responses", {}):  # validation errors are answered as {"error": ...} too
                        op["responses"]["422"] = {"description": "invalid request", "content": error_ref}
            for name in ("HTTPValidationError", "ValidationError"):
                components.pop(name, None)
            doc["components"]["securitySchemes"] = {"bearer": {"type": "http", "scheme": "bearer"}}
            edits = doc["paths"].get("/v1/edits", {}).get("post")
            if edits is not None:
                edits["security"] = [{"bearer": []}]
            app.openapi_schema = doc
        return app.openapi_schema

    app.openapi = openapi
    return app
