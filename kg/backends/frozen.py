"""A read-only backend over records already in memory: a snapshot to query without touching a store.

    >>> from kg.backends.frozen import FrozenBackend
    >>> g = kg.KnowledgeGraph(FrozenBackend(data, "oxigraph:/srv/kg @ 5c0f..."))
    >>> g.affords("mug")                  # answered from ``data``; nothing is read from the store

``load`` returns the very ``data`` it was given (treat it as immutable); every write is refused.
The service (``tog serve``) answers its reads from one of these per graph version.
"""
from __future__ import annotations

from kg.backends.base import Backend
from kg.errors import ReadOnlyError
from kg.records import ChangeSet, KGData


class FrozenBackend(Backend):
    name = "frozen"
    persistent = False
    writable = False

    def __init__(self, data: KGData, where: str = "records in memory"):
        self._data = data
        self._where = where

    def load(self) -> KGData:
        return self._data

    def apply(self, changes: ChangeSet) -> None:
        raise ReadOnlyError(f"{self._where} is a read-only snapshot")

    def is_empty(self) -> bool:
        return not self._data.nodes

    def describe(self) -> str:
        return self._where
