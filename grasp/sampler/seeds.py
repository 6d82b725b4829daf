"""Seed points and spread-out subsets: farthest point sampling, :func:`select` of grasps, and the
adaptive :class:`SeedSchedule` of the sampler."""
from __future__ import annotations

import numpy as np

from grasp.geometry import positions

__all__ = ["farthest_point_order", "select", "SeedSchedule"]


def farthest_point_order(points: np.ndarray, k: int, start: int = 0) -> np.ndarray:
    """``(min(k, N),) int``: greedy farthest point sampling of ``points`` ``(N, D)`` from ``start``."""
    pts = np.asarray(points, float)
    k = min(int(k), len(pts))
    order = np.empty(k, dtype=np.int64)
    if k == 0:
        return order
    dist = np.full(len(pts), np.inf)
    cur = int(start)
    for i in range(k):
        order[i] = cur
        dist = np.minimum(dist, np.sum((pts - pts[cur]) ** 2, axis=1))
        cur = int(np.argmax(dist))
    return order


def select(poses: np.ndarray, k: int, seed: int | None = None) -> np.ndarray:
    """Indices ``(min(k, K),) int`` of a spread-out subset of ``poses`` ``(K, 4, 4)``: farthest point
    sampling on the grasp positions, starting from the grasp nearest their centroid (or from a
    random one when ``seed`` is given). Use as ``poses[select(poses, 25)]``."""
    if k < 0:
        raise ValueError(f"k must be non-negative, got {k}")
    pos = positions(poses)
    if len(pos) == 0:
        return np.empty(0, dtype=np.int64)
    if seed is None:
        start = int(np.argmin(np.sum((pos - pos.mean(0)) ** 2, axis=1)))
    else:
        start = int(np.random.default_rng(seed).integers(len(pos)))
    return farthest_point_order(pos, k, start)


class SeedSchedule:
    """Seed order: farthest point sampling first, then random points, preferably those whose
    nearest tried seed gave grasps (re-ranked after every batch)."""

    def __init__(self, pts: np.ndarray, n_spread: int, budget: int, rng: np.random.Generator,
                 allowed: np.ndarray | None = None):
        """``allowed``: optional ``(N,) bool``, the points that may be seeds (default all)."""
        self.pts, self.budget = pts, budget
        self.crowd_radius = 0.02
        n_spread = min(n_spread, budget)
        if allowed is None:
            self.spread = farthest_point_order(pts, n_spread, int(rng.integers(len(pts))))
            rest = np.ones(len(pts), bool)
        else:
            ids = np.flatnonzero(allowed)
            self.budget = budget = min(budget, len(ids))
            self.spread = ids[farthest_point_order(pts[ids], min(n_spread, budget), int(rng.integers(max(len(ids), 1))))]
            rest = np.asarray(allowed, bool).copy()
        rest[self.spread] = False
        self.rest = rng.permutation(np.flatnonzero(rest))
        self.tried: list[np.ndarray] = []
        self.success: list[np.ndarray] = []
        self.n_tried = 0

    def next(self, k: int) -> np.ndarray:
        k = min(k, self.budget - self.n_tried)
        if k <= 0:
            return np.empty(0, np.int64)
        if self.n_tried < len(self.spread):
            out = self.spread[self.n_tried : self.n_tried + k]
        else:
            if self.tried:  # rank the untried points: next to a successful seed first
                from scipy.spatial import cKDTree

                tried = np.concatenate(self.tried)
                good = np.concatenate(self.success)
                _, j = cKDTree(self.pts[tried]).query(self.pts[self.rest], k=1)
                # next to a successful seed first, the least covered (thin parts, small handles) first
                ok_pts = self.pts[tried[good]]
                crowd = np.zeros(len(self.rest))
                if len(ok_pts):
                    crowd = cKDTree(ok_pts).query_ball_point(self.pts[self.rest], self.crowd_radius, return_length=True)
                self.rest = self.rest[np.lexsort((crowd, ~good[j]))]
            out, self.rest = self.rest[:k], self.rest[k:]
        self.n_tried += len(out)
        return out

    def report(self, seeds: np.ndarray, success: np.ndarray) -> None:
        self.tried.append(seeds)
        self.success.append(success)
