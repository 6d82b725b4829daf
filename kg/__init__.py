"""tog's knowledge layer: the TaskGrasp ontology on pluggable graph backends.

``kg.open(spec)`` returns a :class:`~kg.graph.KnowledgeGraph`; see README for the
vocabulary and the backend specs. This package never imports torch or open3d, and
importing it (or ``kg.errors``) is cheap: the graph machinery loads on first use.
Asking the shipped ontology imports neither rdflib nor networkx (the records come from
the compiled cache, :mod:`kg.cache`; the queries run on plain dicts, :mod:`kg.index`).

Where things live: :mod:`kg.vocab` (node types, relations, IRIs), :mod:`kg.records`
(nodes, edges, changes, their JSON), :mod:`kg.names` (the name resolver), :mod:`kg.graph`
(the queries), :mod:`kg.variants`, :mod:`kg.adjacency` (numpy export, ``adjacency(records,
variant)``), :mod:`kg.edit` (edits as changes), :mod:`kg.backends` (stores), :mod:`kg.rdf`
(records <-> RDF), :mod:`kg.networkx_view` (records <-> networkx), :mod:`kg.export`,
:mod:`kg.files` (atomic writer, writer lock, cache folder), :mod:`kg.sentence_model` (the
text model), :mod:`kg.wordnet`, :mod:`kg.generators`, :mod:`kg.instances`, :mod:`kg.paper`.
"""
from __future__ import annotations

import importlib

__all__ = ["KnowledgeGraph", "Affordance", "Variant", "open"]

_LAZY = {"KnowledgeGraph": "kg.graph", "Affordance": "kg.graph", "open": "kg.graph", "Variant": "kg.variants"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in ("graph", "backends", "edit", "errors", "records", "vocab", "variants", "names", "files", "index",
                "adjacency", "cache", "export", "wordnet", "generators", "sentence_model", "networkx_view"):
        return importlib.import_module(f"kg.{name}")
    raise AttributeError(f"module 'kg' has no attribute {name!r}")
