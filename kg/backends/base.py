"""The backend interface: a small core, one capability flag, optional fast paths.

A backend must implement :meth:`Backend.from_spec` (how a spec string opens it),
:meth:`Backend.load` (every record) and :meth:`Backend.apply` (one atomic change: every
backend is transactional, there is no non-atomic mode). Everything else has a generic
implementation on top of those; a backend may override a fast path, and a fast path that
raises ``NotImplementedError`` makes the caller fall back to the generic path (the pattern
of rdflib's ``Store``). :attr:`Backend.supports_sparql` tells
:meth:`kg.graph.KnowledgeGraph.sparql` whether to ask the backend or an rdflib copy.
"""
from __future__ import annotations

from typing import Any, ClassVar

from kg.records import ChangeSet, Edge, KGData


class Backend:
    #: registry name (``networkx``, ``rdflib``, ``oxigraph``, ``sparql``)
    name: ClassVar[str] = "base"
    #: answers SPARQL 1.1 queries natively (:meth:`sparql`); read by ``KnowledgeGraph.sparql``
    supports_sparql: ClassVar[bool] = False

    #: instance flag: False for the shipped ontology and read-only opens
    writable: bool = True

    # ----------------------------------------------------------- the core
    @classmethod
    def from_spec(cls, arg: str | None, **options: Any) -> "Backend":
        """The backend a spec names (see :mod:`kg.backends.registry`).

        ``arg`` is the part after ``NAME:`` (``None`` when the spec has none); ``options`` are the
        caller's keywords: ``read_only``, ``create`` (make an empty store), ``update_url`` (SPARQL);
        a backend ignores the ones it does not know (accept ``**_``).
        """
        raise NotImplementedError(f"{cls.__name__} does not say how a spec opens it (from_spec)")

    def load(self) -> KGData:
        """Every node and edge the backend holds."""
        raise NotImplementedError

    def apply(self, changes: ChangeSet) -> None:
        """Apply ``changes`` atomically: afterwards all of it is stored, or none of it."""
        raise NotImplementedError

    def check_writable(self) -> None:
        """Raise :class:`~kg.errors.ReadOnlyError` (with what to do instead) unless writable."""
        if not self.writable:
            from kg.errors import ReadOnlyError

            raise ReadOnlyError(f"{self.describe()} was opened read-only")

    # ----------------------------------------------------------- generic paths
    def replace(self, data: KGData) -> None:
        """Make the stored graph equal to ``data`` (one atomic change)."""
        changes = ChangeSet.replace_all(self.load(), data)
        if changes:
            self.apply(changes)

    def is_empty(self) -> bool:
        return not self.load().nodes

    def describe(self) -> str:
        """One line naming the backend and where its data lives."""
        return self.name

    def close(self) -> None:
        """Release files, locks and connections."""

    # ----------------------------------------------------------- optional fast paths
    def sparql(self, query: str) -> Any:
        """Run a SPARQL query natively (RDF backends); else ``NotImplementedError``."""
        raise NotImplementedError

    def edges_from(self, name: str, relation: str) -> list[Edge]:
        """Edges ``name -relation-> *`` without loading the whole graph."""
        raise NotImplementedError

    def edges_to(self, name: str, relation: str) -> list[Edge]:
        """Edges ``* -relation-> name`` without loading the whole graph."""
        raise NotImplementedError

    def __enter__(self) -> "Backend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
