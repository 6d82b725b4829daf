"""Backend registry: built-ins by name, third-party backends through entry points.

A spec string chooses the backend:

========================  ==================================================
``None`` / ``""``         the shipped ontology, read-only, in networkx
``networkx[:FILE]``       in memory (from FILE, written back atomically on edits)
``FILE.ttl`` (any RDF)    same as ``networkx:FILE``
``rdflib[:FILE]``         an rdflib in-memory Dataset (from FILE)
``oxigraph:DIR``          an on-disk Oxigraph store
``http(s)://...``         any SPARQL 1.1 endpoint (``sparql`` backend)
``NAME[:ARG]``            a backend registered under the ``tog.kg_backends`` entry-point group
========================  ==================================================

Classes are imported only when chosen, so choosing networkx never imports pyoxigraph.
"""
from __future__ import annotations

import importlib
from pathlib import Path

from kg.errors import UnknownBackendError

ENTRY_POINT_GROUP = "tog.kg_backends"

BUILTIN = {
    "networkx": "kg.backends.networkx_backend:NetworkxBackend",
    "rdflib": "kg.backends.rdflib_backend:RdflibBackend",
    "oxigraph": "kg.backends.oxigraph_backend:OxigraphBackend",
    "sparql": "kg.backends.sparql_backend:SparqlBackend",
    "tog+http": "kg.backends.service_client:ServiceBackend",
}
RDF_SUFFIXES = {".ttl", ".turtle", ".nt", ".trig", ".nq", ".jsonld", ".json-ld"}

_extra: dict[str, object] = {}


def entry_points(group: str = ENTRY_POINT_GROUP):
    """Installed entry points of ``group`` (importlib.metadata is imported only when a spec needs it)."""
    from importlib.metadata import entry_points as _entry_points

    return _entry_points(group=group)


def register(name: str, target) -> None:
    """Register a backend class (or ``"module:Class"``) under ``name`` at run time."""
    _extra[name] = target


def available() -> list[str]:
    names = set(BUILTIN) | set(_extra)
    names |= {ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)}
    return sorted(names)


def parse_spec(spec: str | None) -> tuple[str, str | None]:
    """``spec`` -> ``(backend name, argument)``."""
    if spec is None or not spec.strip():
        return "networkx", None
    spec = spec.strip()
    if spec.startswith(("http://", "https://")):
        return "sparql", spec
    name, sep, arg = spec.partition(":")
    if name in BUILTIN or name in _extra:
        return name, (arg or None) if sep else None
    is_file = Path(spec).suffix.lower() in RDF_SUFFIXES
    if is_file and not sep:  # a plain file name: no need to scan the installed entry points
        return "networkx", spec
    if name in {ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)}:
        return name, (arg or None) if sep else None
    if is_file:
        return "networkx", spec
    raise UnknownBackendError(
        f"unknown knowledge-graph spec {spec!r}: use an RDF file (.ttl, .trig, .nt, .nq, .jsonld), "
        f"http(s)://ENDPOINT, or one of {', '.join(n + '[:ARG]' for n in available())}"
    )


def backend_class(name: str) -> type:
    target = _extra.get(name) or BUILTIN.get(name)
    if target is None:
        for ep in entry_points(group=ENTRY_POINT_GROUP):
            if ep.name == name:
                return ep.load()
        raise UnknownBackendError(f"no knowledge-graph backend named {name!r}; available: {', '.join(available())}")
    if isinstance(target, str):
        module, attr = target.split(":")
        return getattr(importlib.import_module(module), attr)
    return target


def open_backend(spec: str | None = None, **options):
    """Instantiate the backend a spec names. ``options`` go to its ``from_spec``."""
    name, arg = parse_spec(spec)
    cls = backend_class(name)
    return cls.from_spec(arg, **options)
