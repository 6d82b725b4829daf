"""Errors a user of the model package can cause. All derive from :class:`kg.errors.TogError`."""
from __future__ import annotations

from kg.errors import TogError, UnknownNodeError

__all__ = ["TogError", "UnknownNodeError", "ModelError", "ConfigError", "InputError",
           "GraphMismatchError", "EmbeddingError"]


class ModelError(TogError):
    """Base class of the model package's errors."""


class ConfigError(ModelError, ValueError):
    """A configuration that cannot build a model (unknown preset, inconsistent sizes)."""


class InputError(ModelError, ValueError):
    """Point clouds, grasps or indices of the wrong shape, type or range."""


class GraphMismatchError(ModelError):
    """A checkpoint or embedding table that belongs to another graph than the one given."""


class EmbeddingError(ModelError):
    """A word-vector file that cannot be read, or labels it does not cover."""
