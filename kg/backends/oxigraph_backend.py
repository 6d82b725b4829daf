"""On-disk Oxigraph store (``oxigraph:DIR``) through pyoxigraph; survives a restart.

Every change is one SPARQL Update request, which Oxigraph runs as a single transaction.
Oxigraph allows one process per store: a store held by another process is reported as
locked, in one line.
"""
from __future__ import annotations

from pathlib import Path

from rdflib import BNode, Literal, URIRef

from kg.backends.rdf_store import QueryResult, RDFStoreBackend
from kg.errors import BackendError, EmptyStoreError, StoreLockedError, TogError


def to_rdflib(term):
    """A pyoxigraph term as the equivalent rdflib term (``None`` stays ``None``)."""
    import pyoxigraph as ox

    if term is None:
        return None
    if isinstance(term, ox.NamedNode):
        return URIRef(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(term.value)
    if isinstance(term, ox.Literal):
        if term.language:
            return Literal(term.value, lang=term.language)
        return Literal(term.value, datatype=URIRef(term.datatype.value))
    if isinstance(term, ox.DefaultGraph):
        return None
    raise TypeError(f"unsupported term {term!r}")


class OxigraphBackend(RDFStoreBackend):
    name = "oxigraph"

    def __init__(self, path: str | Path, *, read_only: bool = False, create: bool = False):
        import pyoxigraph as ox

        self.path = Path(path)
        self.writable = not read_only
        if not create and not self.path.exists():
            raise EmptyStoreError(f"no Oxigraph store at {self.path}; create one with `tog --kg oxigraph:{self.path} kg init`")
        try:
            self.store = ox.Store(str(self.path))
        except OSError as exc:
            if "lock" in str(exc).lower():
                raise StoreLockedError(f"Oxigraph store {self.path} is in use by another process (one process at a time)") from None
            raise BackendError(f"cannot open Oxigraph store {self.path}: {exc}") from None

    @classmethod
    def from_spec(cls, arg: str | None, *, read_only: bool = False, create: bool = False, **_: object) -> "OxigraphBackend":
        if not arg:
            raise BackendError("oxigraph needs a folder: --kg oxigraph:DIR")
        return cls(arg, read_only=read_only, create=create)

    def describe(self) -> str:
        return f"oxigraph:{self.path}"

    def _select(self, query: str) -> list[tuple]:
        return [tuple(to_rdflib(t) for t in sol) for sol in self.store.query(query)]

    def _query(self, query: str) -> QueryResult:
        import pyoxigraph as ox

        try:
            res = self.store.query(query)
        except SyntaxError as exc:
            raise TogError(f"SPARQL syntax error: {exc}") from None
        if isinstance(res, ox.QueryBoolean):
            return QueryResult("ask", value=bool(res))
        if isinstance(res, ox.QueryTriples):
            return QueryResult("graph", triples=[(to_rdflib(t.subject), to_rdflib(t.predicate), to_rdflib(t.object)) for t in res])
        vars_ = [v.value for v in res.variables]
        return QueryResult("select", vars=vars_, rows=[tuple(to_rdflib(t) for t in sol) for sol in res])

    def _update(self, text: str) -> None:
        try:
            self.store.update(text)
        except (SyntaxError, OSError, RuntimeError) as exc:
            raise BackendError(f"Oxigraph update failed, nothing changed: {exc}") from None
        self.store.flush()

    def close(self) -> None:
        store = getattr(self, "store", None)
        if store is not None:
            store.flush()
            del self.store
