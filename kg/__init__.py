"""tog's knowledge layer: the TaskGrasp ontology on pluggable graph backends.

``kg.open(spec)`` returns a :class:`~kg.graph.KnowledgeGraph`; see README for the
vocabulary and the backend specs. This package never imports torch or open3d, and
importing it (or ``kg.errors``) is cheap: the graph machinery loads on first use.
"""
from __future__ import annotations

import importlib

__all__ = ["KnowledgeGraph", "Affordance", "Variant", "open"]

_LAZY = {"KnowledgeGraph": "kg.graph", "Affordance": "kg.graph", "open": "kg.graph", "Variant": "kg.variants"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in ("graph", "backends", "edit", "errors", "records", "vocab", "variants"):
        return importlib.import_module(f"kg.{name}")
    raise AttributeError(f"module 'kg' has no attribute {name!r}")
