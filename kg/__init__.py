"""tog's knowledge layer: the TaskGrasp ontology on pluggable graph backends.

``kg.open(spec)`` returns a :class:`~kg.graph.KnowledgeGraph`; see README for the
vocabulary and the backend specs. This package never imports torch or open3d.
"""
from kg.graph import Affordance, KnowledgeGraph, open  # noqa: A004
from kg.variants import Variant

__all__ = ["KnowledgeGraph", "Affordance", "Variant", "open"]
