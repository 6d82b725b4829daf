"""A running ``tog serve`` as a backend: ``tog+http://HOST:PORT`` (stdlib HTTP, one kept-alive connection per thread).

    >>> g = kg.open("tog+http://127.0.0.1:8700")       # every KnowledgeGraph query works
    >>> g.affords("mug")                               # records loaded once from GET /v1/graph
    >>> g.apply(edit.link(g.data(), "mug.n.04", "stir"))   # one POST /v1/edits: one atomic change

Writes need the service's token: the ``token`` or ``token_file`` option of ``kg.open``, else the
environment variable ``TOG_TOKEN`` or ``TOG_TOKEN_FILE``. ``replace`` is conditional on the version
it read (``If-Match``), so a concurrent writer makes it retry instead of being overwritten. The
service's JSON errors come back as the library's own exceptions (``UnknownNodeError``,
``ReadOnlyError``, ``EndpointError`` when the service or its store is down, ...). The token is
never part of :meth:`describe` or of any message.
"""
from __future__ import annotations

import http.client
import json
import os
import socket
import threading
import urllib.parse
from typing import Any

from kg import errors as E
from kg.backends.base import Backend
from kg.records import ChangeSet, Edge, KGData, Node

TIMEOUT_S = 60.0
REPLACE_TRIES = 5


class ServiceBackend(Backend):
    name = "tog+http"
    persistent = True
    supports_sparql = True
    transactional = True

    def __init__(self, url: str, *, token: str | None = None, read_only: bool = False, timeout: float = TIMEOUT_S):
        parsed = urllib.parse.urlparse(url)
        if parsed.scheme != "http" or not parsed.hostname:
            raise E.BackendError(f"a tog service spec is tog+http://HOST:PORT, not {url!r}")
        self.host = parsed.hostname
        self.port = parsed.port or 80
        self.base = parsed.path.rstrip("/")
        self.url = f"http://{self.host}:{self.port}{self.base}"
        self._token = token
        self.writable = not read_only
        self.timeout = timeout
        self.version: str | None = None  # the graph version of the last load or edit
        self._local = threading.local()

    @classmethod
    def from_spec(cls, arg: str | None, *, token: str | None = None, token_file: str | None = None,
                  read_only: bool = False, **_: object) -> ServiceBackend:
        if not arg or not arg.startswith("//"):
            raise E.BackendError("a tog service spec is tog+http://HOST:PORT")
        return cls("http:" + arg, token=_token(token, token_file), read_only=read_only)

    def describe(self) -> str:
        return f"tog+{self.url}"

    # ----------------------------------------------------------- core
    def load(self) -> KGData:
        doc, headers = self._json("GET", "/v1/graph")
        self.version = _etag(headers) or self.version
        data = KGData()
        for n in doc["nodes"]:
            data.add_node(Node(**n))
        for e in doc["edges"]:
            data.add_edge(Edge(**e))
        return data

    def apply(self, changes: ChangeSet) -> None:
        self.check_writable()
        if changes:
            self.edit(_ops(changes))

    def replace(self, data: KGData) -> None:
        self.check_writable()
        for _ in range(REPLACE_TRIES):
            current = self.load()
            changes = ChangeSet.replace_all(current, data)
            if not changes:
                return
            try:
                self.edit(_ops(changes), if_match=self.version)
                return
            except E.BackendError as exc:
                if getattr(exc, "status", None) != 412:
                    raise
        raise E.BackendError(f"{self.describe()}: the graph kept changing during replace ({REPLACE_TRIES} tries)")

    def edit(self, ops: list[dict], if_match: str | None = None) -> dict:
        """POST the operations (see :mod:`kg.edit_ops`) as one change; returns the service's answer."""
        headers = {"Content-Type": "application/json"}
        if self._token:
            headers["Authorization"] = f"Bearer {self._token}"
        if if_match:
            headers["If-Match"] = f'"{if_match}"'
        doc, _ = self._json("POST", "/v1/edits", json.dumps(ops).encode("utf-8"), headers)
        self.version = doc.get("version", self.version)
        return doc

    def is_empty(self) -> bool:
        return not self.load().nodes

    # ----------------------------------------------------------- fast paths
    def edges_from(self, name: str, relation: str) -> list[Edge]:
        return self._edges(head=name, relation=relation)

    def edges_to(self, name: str, relation: str) -> list[Edge]:
        return self._edges(tail=name, relation=relation)

    def _edges(self, **query) -> list[Edge]:
        doc, _ = self._json("GET", "/v1/edges?" + urllib.parse.urlencode(query))
        return [Edge(**e) for e in doc["edges"]]

    def sparql(self, query: str) -> Any:
        from kg.backends.rdf_store import result_from_rdflib

        body = urllib.parse.urlencode({"query": query}).encode()
        status, headers, raw = self._request("POST", "/v1/sparql", body, {
            "Content-Type": "application/x-www-form-urlencoded",
            "Accept": "application/sparql-results+json, application/n-triples;q=0.9"})
        if status != 200:
            _raise(status, raw, self.describe())
        import io

        from rdflib.query import Result

        if headers.get("content-type", "").startswith("application/n-triples"):
            from rdflib import Graph

            g = Graph()
            g.parse(data=raw.decode("utf-8"), format="nt")
            res = Result("CONSTRUCT")
            res.graph = g
            return result_from_rdflib(res)
        return result_from_rdflib(Result.parse(io.BytesIO(raw), format="json"))

    def close(self) -> None:
        conn = getattr(self._local, "conn", None)
        if conn is not None:
            conn.close()
            self._local.conn = None

    # ----------------------------------------------------------- transport
    def _json(self, method: str, path: str, body: bytes | None = None, headers: dict | None = None):
        status, hdrs, raw = self._request(method, path, body, {"Accept": "application/json", **(headers or {})})
        if status != 200:
            _raise(status, raw, self.describe())
        try:
            return json.loads(raw), hdrs
        except ValueError:
            raise E.EndpointError(f"{self.describe()} answered something that is not JSON") from None

    def _request(self, method: str, path: str, body: bytes | None, headers: dict) -> tuple[int, dict, bytes]:
        for attempt in (0, 1):
            conn = getattr(self._local, "conn", None)
            fresh = conn is None
            if fresh:
                conn = http.client.HTTPConnection(self.host, self.port, timeout=self.timeout)
                self._local.conn = conn
            try:
                conn.request(method, self.base + path, body=body, headers=headers)
                resp = conn.getresponse()
                raw = resp.read()
                if resp.getheader("connection", "").lower() == "close":
                    self.close()
                return resp.status, {k.lower(): v for k, v in resp.getheaders()}, raw
            except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError) as exc:
                self.close()
                if fresh or attempt:  # a kept-alive connection the server had closed: retry once, fresh
                    raise E.EndpointError(f"cannot reach the tog service {self.url}: {exc}") from None
            except (OSError, http.client.HTTPException) as exc:
                self.close()
                reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
                if isinstance(exc, socket.timeout):
                    reason = f"no answer within {self.timeout:.0f} s"
                raise E.EndpointError(f"cannot reach the tog service {self.url}: {reason}") from None
        raise AssertionError("unreachable")


# ---------------------------------------------------------------------------- helpers
def _token(token: str | None, token_file: str | None) -> str | None:
    if token:
        return token.strip()
    path = token_file or os.environ.get("TOG_TOKEN_FILE")
    if path:
        try:
            return open(path, encoding="utf-8").read().strip() or None
        except OSError as exc:
            raise E.BackendError(f"cannot read the token file {path}: {exc.strerror or exc}") from None
    return (os.environ.get("TOG_TOKEN") or "").strip() or None


def _etag(headers: dict) -> str | None:
    tag = headers.get("etag")
    return tag.strip().strip('"') if tag else None


def _ops(changes: ChangeSet) -> list[dict]:
    from kg.edit_ops import changeset_ops

    return changeset_ops(changes)


def _raise(status: int, raw: bytes, where: str):
    """The service's JSON error as the library exception it stands for."""
    try:
        doc = json.loads(raw)
        message, kind = doc.get("error") or f"HTTP {status}", doc.get("type") or ""
    except (ValueError, AttributeError):
        doc, message, kind = {}, f"HTTP {status}: {raw[:200].decode('utf-8', 'replace')}", ""
    if kind == "UnknownNodeError" or (status == 404 and "suggestions" in doc):
        exc = E.UnknownNodeError(doc.get("name", ""), doc.get("suggestions"))
        exc.args = (message,)
    elif kind == "AmbiguousNameError":
        exc = E.AmbiguousNameError(doc.get("name", ""), doc.get("candidates", []))
        exc.args = (message,)
    elif kind == "EditError":
        from kg.edit import EditError

        exc = EditError(message)
    elif kind == "VariantError":
        exc = E.VariantError(message)
    elif kind == "EmptyStoreError":
        exc = E.EmptyStoreError(message)
    elif status == 403 and kind == "ReadOnlyError":
        exc = E.ReadOnlyError(f"{where}: {message}")
    elif status >= 500:
        exc = E.EndpointError(f"{where} answered {status}: {message}")
    elif status in (401, 403, 412, 413):
        exc = E.BackendError(f"{where} answered {status}: {message}")
    else:
        exc = E.TogError(message)
    exc.status = status
    raise exc
