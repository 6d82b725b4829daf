"""Errors of the knowledge layer. Every one carries a message fit for a user, on one line."""
from __future__ import annotations


class TogError(Exception):
    """Base class: anything a user can cause (bad input, unreachable store, ...)."""


class UnknownNodeError(TogError, KeyError):
    def __init__(self, name: str, suggestions: list[str] | None = None, kind: str = "node"):
        self.name = name
        self.suggestions = list(suggestions or [])
        msg = f"unknown {kind} {name!r}"
        if self.suggestions:
            msg += "; did you mean: " + ", ".join(self.suggestions)
        super().__init__(msg)

    def __str__(self) -> str:  # KeyError would add quotes
        return self.args[0]


class AmbiguousNameError(TogError):
    def __init__(self, name: str, candidates: list[str]):
        self.name = name
        self.candidates = list(candidates)
        super().__init__(f"{name!r} is ambiguous: " + ", ".join(candidates))


class OntologyFormatError(TogError):
    """A file that is not a readable ontology (syntax error, wrong vocabulary...)."""


class BackendError(TogError):
    """A backend could not be opened, read or written."""


class UnknownBackendError(BackendError):
    pass


class StoreLockedError(BackendError):
    pass


class EndpointError(BackendError):
    pass


class EmptyStoreError(BackendError):
    pass


class ReadOnlyError(BackendError):
    pass


class VariantError(TogError):
    pass

