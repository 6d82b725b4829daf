"""Part regions in a mesh's own frame and the labels they give (numpy only).

A part is a list of regions (their union); a region is one of

- ``{"box": {"min": [x, y, z], "max": [x, y, z]}}``: an axis-aligned box, ``null`` for an open side;
- ``{"halfspace": {"normal": [a, b, c], "offset": d}}``: the points with ``normal . p >= d``;
- ``{"cylinder": {"from": [x, y, z], "to": [x, y, z], "radius": r}}``: a solid capsule-free cylinder
  (the segment's slab only);
- ``{"sphere": {"centre": [x, y, z], "radius": r}}``;
- ``{"all": [region, ...]}``: the intersection of regions.

Lengths are metres. Parts are tried in order and the first one whose regions hold a point labels
it; exactly one part has no regions (``"rest": true``) and takes every point left.

    parts = parse_parts(spec["parts"], where="025_mug")     # tuple of Part
    labels = label_points(points, parts)                     # (N,) int64 indices into parts
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.errors import GraspError

__all__ = ["Part", "parse_parts", "label_points", "region_mask", "RegionError"]

ROLES = ("handle", "working", "opening", "body")


class RegionError(GraspError, ValueError):
    """A part-region specification that cannot be used."""


@dataclass(frozen=True)
class Part:
    name: str
    role: str  # one of ROLES (see grasp.objects.parts)
    regions: tuple  # parsed region specs; empty for the rest part

    @property
    def is_rest(self) -> bool:
        return not self.regions


def _vec(v, what: str, allow_null: bool = False) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise RegionError(f"{what} must be a list of 3 numbers, got {v!r}")
    out = []
    for x in v:
        if x is None and allow_null:
            out.append(np.nan)
        elif isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x):
            out.append(float(x))
        else:
            raise RegionError(f"{what} must be a list of 3 numbers{' or null' if allow_null else ''}, got {v!r}")
    return np.array(out)


def _num(v, what: str, positive: bool = False) -> float:
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v) or (positive and v <= 0):
        raise RegionError(f"{what} must be a {'positive ' if positive else ''}number, got {v!r}")
    return float(v)


def _parse_region(r, what: str):
    if not isinstance(r, dict) or len(r) != 1:
        raise RegionError(f"{what}: a region is one of box, halfspace, cylinder, sphere, all; got {r!r}")
    (kind, body), = r.items()
    if kind == "all":
        if not isinstance(body, list) or not body:
            raise RegionError(f"{what}: 'all' takes a non-empty list of regions")
        return ("all", tuple(_parse_region(x, what) for x in body))
    if not isinstance(body, dict):
        raise RegionError(f"{what}: {kind} takes an object, got {body!r}")
    if kind == "box":
        lo = _vec(body.get("min", [None] * 3), f"{what}: box min", allow_null=True)
        hi = _vec(body.get("max", [None] * 3), f"{what}: box max", allow_null=True)
        lo, hi = np.where(np.isnan(lo), -np.inf, lo), np.where(np.isnan(hi), np.inf, hi)
        if np.any(lo >= hi):
            raise RegionError(f"{what}: box min must be below max on every axis")
        return ("box", lo, hi)
    if kind == "halfspace":
        n = _vec(body.get("normal"), f"{what}: halfspace normal")
        if np.linalg.norm(n) == 0:
            raise RegionError(f"{what}: halfspace normal must not be zero")
        return ("halfspace", n / np.linalg.norm(n), _num(body.get("offset"), f"{what}: halfspace offset"))
    if kind == "cylinder":
        a, b = _vec(body.get("from"), f"{what}: cylinder from"), _vec(body.get("to"), f"{what}: cylinder to")
        if np.linalg.norm(b - a) == 0:
            raise RegionError(f"{what}: cylinder from and to must differ")
        return ("cylinder", a, b, _num(body.get("radius"), f"{what}: cylinder radius", positive=True))
    if kind == "sphere":
        return ("sphere", _vec(body.get("centre"), f"{what}: sphere centre"),
                _num(body.get("radius"), f"{what}: sphere radius", positive=True))
    raise RegionError(f"{what}: unknown region kind {kind!r} (box, halfspace, cylinder, sphere, all)")


def parse_parts(spec, where: str = "parts") -> tuple[Part, ...]:
    """Parse a list of ``{"name", "role", "regions" | "rest": true}`` into :class:`Part` s."""
    if not isinstance(spec, list) or not spec:
        raise RegionError(f"{where}: parts must be a non-empty list")
    parts, names = [], set()
    for i, p in enumerate(spec):
        if not isinstance(p, dict) or not isinstance(p.get("name"), str) or not p["name"]:
            raise RegionError(f"{where}: part {i} needs a name")
        name, what = p["name"], f"{where}/{p['name']}"
        if name in names:
            raise RegionError(f"{where}: part {name!r} appears twice")
        names.add(name)
        role = p.get("role")
        if role not in ROLES:
            raise RegionError(f"{what}: role must be one of {', '.join(ROLES)}, got {role!r}")
        if p.get("rest"):
            if "regions" in p:
                raise RegionError(f"{what}: the rest part takes no regions")
            parts.append(Part(name, role, ()))
            continue
        regions = p.get("regions")
        if not isinstance(regions, list) or not regions:
            raise RegionError(f"{what}: give a non-empty list of regions (or \"rest\": true)")
        parts.append(Part(name, role, tuple(_parse_region(r, what) for r in regions)))
    if sum(p.is_rest for p in parts) != 1:
        raise RegionError(f"{where}: exactly one part must be the rest part (\"rest\": true)")
    return tuple(parts)


def region_mask(points: np.ndarray, region) -> np.ndarray:
    """``(N,) bool``: which of ``points`` ``(N, 3) float`` lie in one parsed region."""
    kind = region[0]
    if kind == "all":
        m = np.ones(len(points), bool)
        for r in region[1]:
            m &= region_mask(points, r)
        return m
    if kind == "box":
        return np.all((points >= region[1]) & (points <= region[2]), axis=1)
    if kind == "halfspace":
        return points @ region[1] >= region[2]
    if kind == "cylinder":
        a, b, r = region[1], region[2], region[3]
        ax = b - a
        t = (points - a) @ ax / (ax @ ax)
        d = points - a - t[:, None] * ax
        return (t >= 0) & (t <= 1) & (np.einsum("ij,ij->i", d, d) <= r * r)
    if kind == "sphere":
        d = points - region[1]
        return np.einsum("ij,ij->i", d, d) <= region[2] ** 2
    raise RegionError(f"unknown region kind {kind!r}")


def label_points(points: np.ndarray, parts: tuple[Part, ...]) -> np.ndarray:
    """``(N,) int64``: index into ``parts`` of the first part holding each of ``points`` ``(N, 3)``
    (the rest part for points no region holds)."""
    pts = np.asarray(points, float)
    rest = next(i for i, p in enumerate(parts) if p.is_rest)
    out = np.full(len(pts), rest, np.int64)
    free = np.ones(len(pts), bool)
    for i, p in enumerate(parts):
        if p.is_rest:
            continue
        m = np.zeros(len(pts), bool)
        for r in p.regions:
            m |= region_mask(pts, r)
        m &= free
        out[m] = i
        free &= ~m
    return out
