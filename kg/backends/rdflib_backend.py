"""rdflib in-memory ``Dataset`` backend, optionally loaded from and saved to a file.

rdflib's memory store has no transactions, so :meth:`_update` snapshots the quads first and
restores them if the update fails half way; a file is rewritten atomically like networkx's.
"""
from __future__ import annotations

from pathlib import Path

from rdflib import Dataset

from kg.backends.rdf_store import RDFStoreBackend, result_from_rdflib
from kg.errors import BackendError, TogError
from kg.files import writer_lock
from kg.rdf import from_triples, to_quads, write_file
from kg.vocab import SOURCE_PREFIX, source_from_iri
from kg.records import ChangeSet


class RdflibBackend(RDFStoreBackend):
    name = "rdflib"

    def __init__(self, path: str | Path | None = None, *, read_only: bool = False, copy_of: str | Path | None = None):
        """``path``: a file loaded and written back on every change; ``copy_of``: a file
        loaded into memory only (changes are never saved)."""
        from kg.cache import read_ontology

        self.path = Path(path) if path else None
        self.writable = not read_only
        self.ds = Dataset()
        source = self.path if self.path is not None and self.path.exists() else copy_of
        if source is not None:
            self.ds.addN(to_quads(read_ontology(source)))

    @classmethod
    def from_spec(cls, arg: str | None, *, read_only: bool = False, **_: object) -> "RdflibBackend":
        if arg is None:
            from ontologies import SHIPPED

            return cls(None, read_only=read_only, copy_of=SHIPPED)
        return cls(arg, read_only=read_only)

    def describe(self) -> str:
        return f"rdflib:{self.path}" if self.path else "rdflib (in memory)"

    # rdflib's SPARQL engine is slow on whole-graph scans: read through the store API
    def load(self):
        return from_triples(self._tog_quads())

    def is_empty(self) -> bool:
        return next(iter(self._tog_quads()), None) is None

    def _sources(self) -> list[str]:
        return sorted({source_from_iri(str(g.identifier)) for g in self.ds.graphs()
                       if str(g.identifier).startswith(SOURCE_PREFIX)})

    def _tog_quads(self):
        return (q for q in self.ds.quads((None, None, None, None))
                if q[3] is not None and str(getattr(q[3], "identifier", q[3])).startswith(SOURCE_PREFIX))

    def edges_from(self, name: str, relation: str):
        raise NotImplementedError  # rdflib's SPARQL engine is slower than the in-memory generic path

    def edges_to(self, name: str, relation: str):
        raise NotImplementedError

    def _select(self, query: str) -> list[tuple]:
        return [tuple(row) for row in self.ds.query(query)]

    def _query(self, query: str):
        try:
            return result_from_rdflib(self.ds.query(query))
        except Exception as exc:  # pyparsing / rdflib evaluation errors
            raise TogError(f"SPARQL query failed: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None

    def _update(self, text: str) -> None:
        self._transaction(lambda: self.ds.update(text))

    def _write(self, remove: list, add: list, drop_graphs: list | None = None) -> None:
        # rdflib parses SPARQL Update with pyparsing, far too slowly for thousands of quads:
        # the same change through the store API
        def change() -> None:
            for g in drop_graphs or []:
                self.ds.remove_graph(g)
            for s, p, o, g in remove:
                self.ds.remove((s, p, o, g))
            self.ds.addN(add)

        self._transaction(change)

    def _transaction(self, change) -> None:
        """rdflib's memory store has no transactions: snapshot, change, restore on failure."""
        before = list(self.ds.quads((None, None, None, None)))
        try:
            change()
        except Exception as exc:
            self.ds = Dataset()
            self.ds.addN(before)
            raise BackendError(f"rdflib update failed, nothing changed: {exc}") from None

    def apply(self, changes: ChangeSet) -> None:
        super().apply(changes)
        self._save()

    def replace(self, data) -> None:
        super().replace(data)
        self._save()

    def _save(self) -> None:
        if self.path is not None:
            with writer_lock(self.path):
                write_file(self.load(), self.path)
