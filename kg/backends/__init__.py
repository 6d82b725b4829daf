"""Knowledge-graph backends (see :mod:`kg.backends.base` for the interface)."""
from kg.backends.base import Backend
from kg.backends.registry import available, open_backend, parse_spec, register

__all__ = ["Backend", "available", "open_backend", "parse_spec", "register"]
