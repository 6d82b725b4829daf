"""Any SPARQL 1.1 endpoint over HTTP (query + update protocol).

URL forms: ``http://host:port`` (no path) means the Oxigraph server layout ``/query`` and
``/update``; a URL with a path (``http://host/ds``, Fuseki style) is used for both; the
``update_url`` option (``--kg-update`` / ``TOG_KG_UPDATE``) names a separate update URL.
Every change is one update request. Results are read with rdflib's SPARQL JSON parser.
"""
from __future__ import annotations

import io
import socket
import urllib.error
import urllib.parse
import urllib.request

from kg.backends.rdf_store import RDFStoreBackend, result_from_rdflib
from kg.errors import EndpointError

TIMEOUT_S = 30.0


def endpoint_urls(url: str, update_url: str | None = None) -> tuple[str, str]:
    parsed = urllib.parse.urlparse(url)
    if parsed.path in ("", "/"):
        base = url.rstrip("/")
        return base + "/query", update_url or base + "/update"
    return url, update_url or url


class SparqlBackend(RDFStoreBackend):
    name = "sparql"

    def __init__(self, url: str, *, update_url: str | None = None, read_only: bool = False, timeout: float = TIMEOUT_S):
        self.url = url
        self.query_url, self.update_url = endpoint_urls(url, update_url)
        self.writable = not read_only
        self.timeout = timeout

    @classmethod
    def from_spec(cls, arg: str | None, *, update_url: str | None = None, read_only: bool = False, **_: object) -> "SparqlBackend":
        return cls(arg, update_url=update_url, read_only=read_only)

    def describe(self) -> str:
        return f"sparql:{self.query_url}"

    def _post(self, url: str, field: str, text: str, accept: str) -> bytes:
        body = urllib.parse.urlencode({field: text}).encode()
        req = urllib.request.Request(
            url, data=body, method="POST",
            headers={"Content-Type": "application/x-www-form-urlencoded", "Accept": accept},
        )
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as resp:
                return resp.read()
        except urllib.error.HTTPError as exc:
            detail = exc.read().decode("utf-8", "replace").strip().splitlines()
            raise EndpointError(f"SPARQL endpoint {url} answered {exc.code}: {detail[0] if detail else exc.reason}") from None
        except (urllib.error.URLError, socket.timeout, ConnectionError) as exc:
            reason = getattr(exc, "reason", exc)
            raise EndpointError(f"cannot reach SPARQL endpoint {url}: {reason}") from None

    def _result(self, query: str):
        from rdflib.query import Result

        raw = self._post(self.query_url, "query", query,
                         "application/sparql-results+json, application/n-triples;q=0.9")
        if raw.lstrip().startswith(b"{"):
            return Result.parse(io.BytesIO(raw), format="json")
        from rdflib import Graph

        g = Graph()
        g.parse(data=raw.decode("utf-8"), format="nt")
        res = Result("CONSTRUCT")
        res.graph = g
        return res

    def _select(self, query: str) -> list[tuple]:
        res = self._result(query)
        return [tuple(row) for row in res]

    def _query(self, query: str):
        return result_from_rdflib(self._result(query))

    def _update(self, text: str) -> None:
        self._post(self.update_url, "update", text, "*/*")
