"""In-memory backend (the default for experiments and for the shipped ontology).

The records live in plain dicts with an :class:`~kg.index.Index` for the neighbourhood fast
paths, so opening and asking the shipped ontology never imports networkx; :attr:`graph` gives
them as a networkx ``MultiDiGraph`` (:func:`kg.networkx_view.to_networkx`) for whoever wants
networkx's algorithms. With a file, every change is written back through the atomic writer,
under a lock file; a second writer waits for the lock and applies its change on top of the
first one's.
"""
from __future__ import annotations

from pathlib import Path

from kg.backends.base import Backend
from kg.errors import ReadOnlyError
from kg.files import writer_lock
from kg.index import Index
from kg.records import ChangeSet, Edge, KGData


class NetworkxBackend(Backend):
    name = "networkx"

    def __init__(self, path: str | Path | None = None, *, read_only: bool = False, shipped: bool = False):
        self.path = Path(path) if path else None
        self.shipped = shipped
        self.writable = not (read_only or shipped)
        self._set(self._read() if self.path is not None and self.path.exists() else KGData())
        self._stamp = self._file_stamp()

    @classmethod
    def from_spec(cls, arg: str | None, *, read_only: bool = False, **_: object) -> "NetworkxBackend":
        if arg is None:
            from ontologies import SHIPPED

            return cls(SHIPPED, shipped=True)
        return cls(arg, read_only=read_only)

    # ----------------------------------------------------------- core
    def load(self) -> KGData:
        return self._data.copy()

    def check_writable(self) -> None:
        if self.shipped:
            raise ReadOnlyError(
                "the shipped ontology is read-only; copy it first with `tog --kg PATH kg init` "
                "(e.g. PATH = my.ttl or oxigraph:DIR) and edit that"
            )
        super().check_writable()

    def apply(self, changes: ChangeSet) -> None:
        self.check_writable()
        if self.path is None:
            self._set(changes.apply_to(self._data))
            return
        from kg.rdf import write_file

        with writer_lock(self.path):
            # another writer may have changed the file since we read it: apply on top of its version
            current = self._read() if self._file_stamp() != self._stamp else self._data
            new = changes.apply_to(current)
            write_file(new, self.path)  # atomic: the old file or the new one
            self._set(new)
            self._stamp = self._file_stamp()

    def describe(self) -> str:
        if self.shipped:
            return "networkx (shipped ontology, read-only)"
        return f"networkx:{self.path}" if self.path else "networkx (in memory)"

    @property
    def graph(self):
        """The records as a networkx ``MultiDiGraph`` (built on first use, after every change)."""
        if self._graph is None:
            from kg.networkx_view import to_networkx

            self._graph = to_networkx(self._data)
        return self._graph

    # ----------------------------------------------------------- fast paths
    def edges_from(self, name: str, relation: str) -> list[Edge]:
        return self._index().edges_from(name, relation)

    def edges_to(self, name: str, relation: str) -> list[Edge]:
        return self._index().edges_to(name, relation)

    # ----------------------------------------------------------- helpers
    def _index(self) -> Index:
        if self._idx is None:
            self._idx = Index(self._data)
        return self._idx

    def _read(self) -> KGData:
        from kg.cache import read_ontology

        return read_ontology(self.path)

    def _file_stamp(self):
        if self.path is None or not self.path.exists():
            return None
        st = self.path.stat()
        return (st.st_mtime_ns, st.st_size)

    def _set(self, data: KGData) -> None:
        self._data = data
        self._idx = None
        self._graph = None
