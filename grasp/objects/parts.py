"""Part roles: what each part of an object is for (the one definition, used by the object factory,
the catalog and the Stage-2 rules of :mod:`grasp.data.rules`).

``handle`` (where a person holds it), ``working`` (what does the task: blade, bowl of a spoon,
bristles, tines, hammer head, roller, jaws), ``opening`` (rim, mouth, spout) and ``body`` (the rest).
"""
from __future__ import annotations

__all__ = ["ROLES", "Parts"]

ROLES = ("handle", "working", "opening", "body")


class Parts:
    """Ordered part table: ``P("blade", "working")`` returns the label of that part."""

    def __init__(self) -> None:
        self.items: list[tuple[str, str]] = []

    def __call__(self, name: str, role: str) -> int:
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r}")
        for i, (n, _) in enumerate(self.items):
            if n == name:
                return i
        self.items.append((name, role))
        return len(self.items) - 1
