"""tog's knowledge-graph service: an HTTP API (FastAPI on uvicorn) over any backend.

Modules: :mod:`service.app` (the ASGI application), :mod:`service.server` (``tog serve``),
:mod:`service.state` (snapshots per graph version, the group-committing writer),
:mod:`service.answers` (cached read answers), ``service.routes_*`` (graph reads, SPARQL, edits,
grasps), :mod:`service.auth`, :mod:`service.limits`, :mod:`service.errors`, :mod:`service.config`,
:mod:`service.schemas`. The client is the backend ``tog+http://HOST:PORT``
(:mod:`kg.backends.service_client`). Importing this package is cheap; nothing here imports torch
except ``POST /v1/grasps`` on its first call.
"""
