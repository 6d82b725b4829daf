"""``GET|POST /v1/sparql``: the SPARQL 1.1 query protocol, SELECT / ASK / CONSTRUCT only.

Queries come as ``?query=`` (GET), a form field ``query`` (``application/x-www-form-urlencoded``)
or a ``application/sparql-query`` body. SELECT and ASK answer ``application/sparql-results+json``,
CONSTRUCT answers ``application/n-triples``. An update is refused with 403 and never executed:
the form field ``update``, an ``application/sparql-update`` body, or a query whose first keyword
after the prologue is an update keyword; the store is then only ever asked through its query API.
Answers are cached per graph version. Use full IRIs (``<https://w3id.org/tog/synset/mug.n.04>``).
"""
from __future__ import annotations

import re
from urllib.parse import parse_qsl

from fastapi import APIRouter, Request
from starlette.concurrency import run_in_threadpool
from starlette.responses import Response

from kg.errors import TogError
from service import schemas
from service.answers import Answer, dumps, respond
from service.errors import ServiceError, error_body

router = APIRouter()

QUERY_FORMS = {"SELECT", "ASK", "CONSTRUCT"}
UPDATE_WORDS = {"INSERT", "DELETE", "LOAD", "CLEAR", "CREATE", "DROP", "COPY", "MOVE", "ADD", "WITH"}
RESULTS_JSON = "application/sparql-results+json"
NTRIPLES = "application/n-triples"
_SKIP = re.compile(r"(?:\s+|#[^\n]*)*")
_DECL = re.compile(r"(?i)(?:BASE\s*<[^>]*>|PREFIX\s+[A-Za-z0-9_.\-]*:\s*<[^>]*>)")
_WORD = re.compile(r"[A-Za-z]+")


def query_form(query: str) -> str:
    """The first keyword after the prologue (BASE / PREFIX declarations and comments), upper case."""
    pos = 0
    while True:
        pos = _SKIP.match(query, pos).end()
        m = _DECL.match(query, pos)
        if m is None:
            break
        pos = m.end()
    m = _WORD.match(query, pos)
    return m.group(0).upper() if m else ""


def check_query(query: str) -> str:
    form = query_form(query)
    if form in UPDATE_WORDS:
        raise ServiceError(403, "SPARQL updates are not accepted; change the graph with POST /v1/edits")
    if form not in QUERY_FORMS:
        raise ServiceError(400, f"only SELECT, ASK and CONSTRUCT queries are answered (got {form or 'no query form'!r})")
    return form


async def _query_text(request: Request) -> str:
    params = dict(request.query_params)
    if request.method == "POST":
        ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
        body = await request.body()
        if ctype == "application/sparql-update":
            raise ServiceError(403, "SPARQL updates are not accepted; change the graph with POST /v1/edits")
        if ctype == "application/sparql-query":
            params["query"] = body.decode("utf-8", "replace")
        elif ctype == "application/x-www-form-urlencoded":
            try:
                fields = parse_qsl(body.decode("utf-8"), keep_blank_values=True, strict_parsing=bool(body))
            except (ValueError, UnicodeDecodeError):
                raise ServiceError(400, "malformed form body") from None
            params.update(fields)
        else:
            raise ServiceError(415, "send the query as application/x-www-form-urlencoded (query=...) "
                                    "or application/sparql-query")
    if "update" in params:
        raise ServiceError(403, "SPARQL updates are not accepted; change the graph with POST /v1/edits")
    if "default-graph-uri" in params or "named-graph-uri" in params:
        raise ServiceError(400, "default-graph-uri and named-graph-uri are not supported; name graphs in the query")
    query = params.get("query")
    if not query or not query.strip():
        raise ServiceError(400, "no query: pass query=... (SELECT, ASK or CONSTRUCT)")
    return query


def _run(state, query: str) -> tuple[object, Answer]:
    try:
        snap, res = state.sparql(query)
    except TogError as exc:
        status, body, headers = error_body(exc)
        return None, Answer(status, body, "application/json", headers)
    except Exception as exc:  # the query engines raise their own kinds for a malformed query
        first = (str(exc).strip().splitlines() or [""])[0][:300]
        return None, Answer(400, dumps({"error": f"SPARQL query failed: {type(exc).__name__}: {first}",
                                        "type": "SparqlError"}), "application/json", {})
    if res.kind == "graph":
        text = "".join(" ".join(t.n3() for t in triple) + " .\n" for triple in res.triples)
        return snap, Answer(200, text.encode("utf-8"), NTRIPLES, {})
    return snap, Answer(200, dumps(res.to_json()), RESULTS_JSON, {})


DOC = {"responses": {
    "200": {"description": "SELECT/ASK: SPARQL JSON results; CONSTRUCT: N-Triples",
            "content": {RESULTS_JSON: {}, NTRIPLES: {}}},
    "400": {"description": "malformed or unsupported query", "content": {"application/json": {
        "schema": {"$ref": "#/components/schemas/ErrorOut"}}}},
    "403": {"description": "an update (refused, never executed)", "content": {"application/json": {
        "schema": {"$ref": "#/components/schemas/ErrorOut"}}}}}}


QUERY_PARAM = {"parameters": [{"name": "query", "in": "query", "required": False, "schema": {"type": "string"},
                                "description": "SELECT, ASK or CONSTRUCT"}]}
FORM_BODY = {"requestBody": {"content": {
    "application/x-www-form-urlencoded": {"schema": {"type": "object", "properties": {"query": {"type": "string"}}}},
    "application/sparql-query": {"schema": {"type": "string"}}}}}


@router.get("/v1/sparql", tags=["graph"], operation_id="sparql_get", openapi_extra={**QUERY_PARAM, **DOC},
            responses={400: {"model": schemas.ErrorOut}})
@router.post("/v1/sparql", tags=["graph"], operation_id="sparql_post", openapi_extra={**FORM_BODY, **DOC},
             responses={400: {"model": schemas.ErrorOut}})
async def sparql(request: Request):
    """SPARQL 1.1 protocol queries (SELECT, ASK, CONSTRUCT); updates are refused."""
    query = await _query_text(request)
    check_query(query)
    state = request.app.state.graph
    key = ("sparql", query)
    snap = state.fresh_snapshot()
    entry = snap.answers.get(key) if snap is not None else None
    if entry is None or not isinstance(entry, Answer):
        snap, entry = await run_in_threadpool(_run, state, query)
        if entry.status < 500 and snap is not None:
            cache = snap.answers
            if len(cache) >= state.config.cache_size:
                cache.clear()
            cache[key] = entry
    if snap is None:
        return Response(entry.body, status_code=entry.status, media_type=entry.media_type, headers=entry.headers)
    return respond(request, snap.version, entry)
