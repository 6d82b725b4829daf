"""Generators of candidate edges (COMET-style, offline): they propose, they never write.

    >>> from kg import generators
    >>> gen = generators.get("both")                      # "embedding", "wordnet" or "both"
    >>> gen.propose(data, head="cleaver.n.01", top_k=5)   # tasks a class could be used for
    >>> gen.propose(data, task="chop", top_k=5)           # classes that could be used for a task

A proposal becomes an edge with ``proposal.to_edge()`` (source ``generated:<name>``).
Edges from COMET / COMET-ATOMIC output files: :func:`kg.generators.import_file.read_edges`.
"""
from __future__ import annotations

from kg.errors import TogError
from kg.generators.base import Generator, Proposal

NAMES = ("embedding", "wordnet", "both")


class UnknownGeneratorError(TogError):
    pass


def get(name: str) -> Generator:
    """A generator by name: ``embedding``, ``wordnet`` or ``both``."""
    key = (name or "").strip().lower()
    if key == "embedding":
        from kg.generators.embedding import EmbeddingGenerator

        return EmbeddingGenerator()
    if key == "wordnet":
        from kg.generators.wordnet_transfer import WordNetTransferGenerator

        return WordNetTransferGenerator()
    if key == "both":
        from kg.generators.both import CombinedGenerator

        return CombinedGenerator()
    raise UnknownGeneratorError(f"unknown generator {name!r}; choose one of: {', '.join(NAMES)}")


__all__ = ["get", "NAMES", "Generator", "Proposal", "UnknownGeneratorError"]
