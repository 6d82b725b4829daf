"""Errors of the experiments package (runs, studies, checkpoints); each is one line fit for a user."""
from __future__ import annotations

from kg.errors import TogError


class RunError(TogError):
    """A run folder, configuration or checkpoint that cannot be used."""
