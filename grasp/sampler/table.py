"""The support plane as an obstacle: the table a capture's object stands on, removed from the
cloud but still solid. A hand is free of the table when its lowest corner (fingers and palm)
stays ``clearance`` above the plane, at the grasp and along its approach (retreated ``retreat``
metres back along -x: a hand cannot come up through the table).

For a hand at ``seed + d x + yc y`` the height of its lowest corner is linear in the depth ``d``
and the lateral offset ``yc`` (``base + d nx + yc ny`` over the clearance), so the table turns
into a depth window per hand and offset (:meth:`TableTerms.limits`) that the collision stage
intersects with the cloud's.

Also the frames of the table's own hand families: ``"vertical"`` (height axis = the table
normal: level fingers, approaches from every side) and ``"horizontal"`` (height axis along the
part, horizontal: approaches about it, straight down among them), for low parts lying on the
table (a knife handle, a spoon handle, scissors) that the surface frames cannot reach.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.errors import CloudError
from grasp.geometry import HandGeometry

__all__ = ["Table", "TableTerms", "TABLE_AXES"]

TABLE_AXES = ("vertical", "horizontal")
_F = np.float32


@dataclass
class TableTerms:
    """Per hand ``(H,) float32``: ``base`` (height of the lowest corner over the clearance with
    the hand origin at the seed), ``nx`` and ``ny`` (the table normal on the approach and closing
    axes); ``retreat`` metres."""

    base: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    retreat: float

    def take(self, rows: np.ndarray) -> "TableTerms":
        """The terms of the hands ``rows`` (ids or a mask)."""
        return TableTerms(self.base[rows], self.nx[rows], self.ny[rows], self.retreat)

    def limits(self, yc: np.ndarray, rows: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Depth window ``(lo, hi)`` (same shape as ``yc``: ``(H,)`` or ``(H, L)``) that keeps the
        hands (``rows`` of them, default all) at lateral offsets ``yc`` free of the table; an empty
        window (lo > hi) when none does."""
        b, nx, ny = (self.base, self.nx, self.ny) if rows is None else (self.base[rows], self.nx[rows], self.ny[rows])
        if np.ndim(yc) == 2:
            b, nx, ny = b[:, None], nx[:, None], ny[:, None]
        h = b + np.asarray(yc, np.float32) * ny  # height over the clearance at depth 0
        with np.errstate(divide="ignore", invalid="ignore"):
            down = nx < _F(-1e-6)  # deeper is lower: an upper bound
            up = nx > _F(1e-6)  # deeper is higher: the retreat must clear the table, a lower bound
            hi = np.where(down, h / -nx, np.where(up | (h >= 0), np.inf, -np.inf)).astype(np.float32)
            lo = np.where(up, _F(self.retreat) - h / nx, np.where(down | (h >= 0), -np.inf, np.inf)).astype(np.float32)
        return lo, hi


class Table:
    """A support plane ``(a, b, c, d)`` (``a x + b y + c z + d = 0``) oriented towards the object."""

    def __init__(self, plane, points: np.ndarray, hand: HandGeometry, clearance: float, retreat: float):
        p = np.asarray(plane, float).reshape(-1)
        if p.shape != (4,) or not np.all(np.isfinite(p)) or np.linalg.norm(p[:3]) == 0:
            raise CloudError(f"the table plane must be 4 finite numbers (a, b, c, d) with (a, b, c) not zero, got {plane!r}")
        p = p / np.linalg.norm(p[:3])
        h = points @ p[:3] + p[3]
        if np.median(h) < 0:  # the object's side is the positive one
            p, h = -p, -h
        self.plane = p
        self.normal, self.offset = p[:3], float(p[3])
        self.heights = h  # (N,) of the cloud's points
        self.hand, self.clearance, self.retreat = hand, float(clearance), float(retreat)

    def terms(self, origin: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> TableTerms:
        """:class:`TableTerms` of hands with origins ``origin`` and axes ``x, y, z`` (each ``(H, 3)``)."""
        hd = self.hand
        n = self.normal
        nx, ny, nz = x @ n, y @ n, z @ n
        lowest = np.minimum(hd.back_x * nx, hd.tip_x * nx) - hd.outer_half_width * np.abs(ny) - hd.hand_height / 2 * np.abs(nz)
        base = origin @ n + self.offset + lowest - self.clearance
        return TableTerms(base.astype(np.float32), nx.astype(np.float32), ny.astype(np.float32), self.retreat)

    def family_frames(self, n: np.ndarray, a: np.ndarray, names, rng) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per seed (normals ``n``, curvature axes ``a``, ``(S, 3)``) and table family of ``names``:
        in-plane basis ``u, v`` and height axis ``h`` (``u x v = h``), each ``(S, F, 3)``."""
        t = self.normal

        def horizontal(*cands):  # the first candidate with a usable horizontal part, unit
            out = np.zeros_like(cands[0])
            todo = np.ones(len(out), bool)
            for c in (*cands, rng.normal(size=cands[0].shape)):
                hc = c - (c @ t)[:, None] * t
                norm = np.linalg.norm(hc, axis=1)
                ok = todo & (norm > 0.3)
                out[ok] = hc[ok] / norm[ok, None]
                todo &= ~ok
                if not todo.any():
                    break
            if todo.any():  # a random draw near vertical: any horizontal direction
                e = np.eye(3)[np.argmin(np.abs(t))]
                hc = e - (e @ t) * t
                out[todo] = hc / np.linalg.norm(hc)
            return out

        T = np.broadcast_to(t, n.shape)
        fams = []
        for name in names:
            if name == "vertical":  # level fingers; u faces the seed's surface
                u = horizontal(n, a)
                fams.append((u, np.cross(T, u), T))
            elif name == "horizontal":  # height along the part; u = up, so orientation 0 comes straight down
                h = horizontal(a, np.cross(a, n))
                fams.append((T.copy(), np.cross(h, T), h))
            else:
                raise ValueError(f"unknown table hand axis {name!r}; use {TABLE_AXES}")
        u, v, h = (np.stack([f[i] for f in fams], axis=1) for i in range(3))
        return u, v, h
