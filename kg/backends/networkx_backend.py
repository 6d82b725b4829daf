"""In-memory backend on a networkx ``MultiDiGraph`` (the default for experiments).

Nodes carry their :class:`~kg.records.Node` fields as attributes; each edge is keyed by its
source, so the same Used-For edge from two sources stays two records. With a file, every
change is written back through a temporary file and an atomic rename, under a lock file;
a second writer waits for the lock and applies its change on top of the first one's.
"""
from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import networkx as nx

from kg.backends.base import Backend
from kg.errors import ReadOnlyError
from kg.files import writer_lock
from kg.records import ChangeSet, Edge, KGData, Node


class NetworkxBackend(Backend):
    name = "networkx"

    def __init__(self, path: str | Path | None = None, *, read_only: bool = False, shipped: bool = False):
        self.path = Path(path) if path else None
        self.shipped = shipped
        self.writable = not (read_only or shipped)
        self.graph = nx.MultiDiGraph()
        if self.path is not None and self.path.exists():
            self._set(self._read())
        self._stamp = self._file_stamp()

    @classmethod
    def from_spec(cls, arg: str | None, *, read_only: bool = False, **_: object) -> "NetworkxBackend":
        if arg is None:
            from ontologies import SHIPPED

            return cls(SHIPPED, shipped=True)
        return cls(arg, read_only=read_only)

    # ----------------------------------------------------------- core
    def load(self) -> KGData:
        data = KGData()
        for name, attrs in self.graph.nodes(data=True):
            if "record" in attrs:  # an endpoint of a dangling edge has none
                data.add_node(Node(**attrs["record"]))
        for h, t, source, attrs in self.graph.edges(keys=True, data=True):
            data.add_edge(Edge(**attrs["record"]))
        return data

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
            self._set(changes.apply_to(self.load()))
            return
        from kg.rdf import write_file

        with writer_lock(self.path):
            # another writer may have changed the file since we read it: apply on top of its version
            current = self._read() if self._file_stamp() != self._stamp else self.load()
            new = changes.apply_to(current)
            write_file(new, self.path)  # temp file + fsync + rename: the old file or the new one
            self._set(new)
            self._stamp = self._file_stamp()

    def describe(self) -> str:
        if self.shipped:
            return "networkx (shipped ontology, read-only)"
        return f"networkx:{self.path}" if self.path else "networkx (in memory)"

    # ----------------------------------------------------------- fast paths
    def edges_from(self, name: str, relation: str) -> list[Edge]:
        if name not in self.graph:
            return []
        return [Edge(**a["record"]) for _, _, a in self.graph.out_edges(name, data=True) if a["record"]["relation"] == relation]

    def edges_to(self, name: str, relation: str) -> list[Edge]:
        if name not in self.graph:
            return []
        return [Edge(**a["record"]) for _, _, a in self.graph.in_edges(name, data=True) if a["record"]["relation"] == relation]

    # ----------------------------------------------------------- helpers
    def _read(self) -> KGData:
        from kg.cache import read_ontology

        return read_ontology(self.path)

    def _file_stamp(self):
        if self.path is None or not self.path.exists():
            return None
        st = self.path.stat()
        return (st.st_mtime_ns, st.st_size)

    def _set(self, data: KGData) -> None:
        g = nx.MultiDiGraph()
        for node in data.nodes.values():
            g.add_node(node.name, record=asdict(node))
        for edge in data.edges.values():
            g.add_edge(edge.head, edge.tail, key=edge.source + "|" + edge.relation, record=asdict(edge))
        self.graph = g
