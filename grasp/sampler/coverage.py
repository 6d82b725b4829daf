"""Choosing a few grasps that cover the object: every region of its surface, not only far-apart
poses. Farthest point sampling over grasp positions (:func:`grasp.sampler.select`) spreads the
picks by distance, so a small part (a mug's handle, a spoon's handle when the bowl holds most
candidates) may get none of the 50; here the cloud is cut into regions first and the picks go
round the regions.

1. regions: ``n_regions`` centres spread over the cloud by farthest point sampling (small
   protruding parts get their own: the farthest points come first), each point to its nearest;
2. each grasp belongs to the region most of the cloud points between its fingers lie in;
3. rounds: each round takes, from every region that still has candidates (in the centres'
   order), the grasp farthest from those already taken (position, and approach direction scaled
   by ``approach_scale`` metres), until ``k`` are taken; isolated grasps (no other nearby) only
   when the region has nothing else.

    keep = select_covering(poses, cloud, 50, seed=0)      # (50,) int indices into poses
"""
from __future__ import annotations

import numpy as np

from grasp.geometry import DEFAULT_HAND, HandGeometry, as_poses
from grasp.sampler.seeds import farthest_point_order

__all__ = ["select_covering", "grasp_regions"]


def grasp_regions(poses: np.ndarray, cloud: np.ndarray, n_regions: int, hand: HandGeometry = DEFAULT_HAND,
                  seed: int = 0, max_points: int = 1500) -> tuple[np.ndarray, np.ndarray]:
    """``(region of each grasp (K,) int, order of the regions (R,) int)``: regions are the Voronoi
    cells of ``n_regions`` farthest-point centres of ``cloud`` ``(N, 3)`` (a random subset of at
    most ``max_points``); a grasp's region holds most of the points between its fingers (the
    region nearest its centre when none lies there)."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    pts = np.asarray(cloud, float)[:, :3]
    if len(pts) > max_points:
        pts = pts[rng.choice(len(pts), max_points, replace=False)]
    centres = farthest_point_order(pts, n_regions, int(rng.integers(len(pts))))
    tree = cKDTree(pts[centres])
    _, lab = tree.query(pts)
    P = as_poses(poses)
    region = np.empty(len(P), np.int64)
    R = len(centres)
    pts32 = pts.astype(np.float32)
    onehot = np.zeros((len(pts), R), np.float32)
    onehot[np.arange(len(pts)), lab] = 1.0
    for s in range(0, len(P), 64):
        Q = P[s : s + 64]
        R3 = Q[:, :3, :3].astype(np.float32)
        t = np.einsum("kji,kj->ki", R3, Q[:, :3, 3].astype(np.float32))  # (k, 3) the origins in each hand frame
        inside = np.ones((len(Q), len(pts)), bool)
        for i, lim in enumerate((None, hand.half_opening, hand.hand_height / 2)):
            c = R3[:, :, i] @ pts32.T - t[:, i : i + 1]  # (k, N) coordinate i of the points in each hand frame
            inside &= ((c >= hand.palm_x) & (c <= hand.tip_x)) if lim is None else (np.abs(c) <= lim)
        counts = inside.astype(np.float32) @ onehot  # (k, R) points of each region between the fingers
        near = tree.query(Q[:, :3, 3])[1]
        region[s : s + 64] = np.where(counts.sum(1) > 0, counts.argmax(1), near)
    return region, np.arange(R)


def select_covering(poses: np.ndarray, cloud: np.ndarray, k: int, seed: int | None = None, n_regions: int | None = None,
                    hand: HandGeometry = DEFAULT_HAND, approach_scale: float = 0.05, min_neighbours: int = 1,
                    neighbour_radius: float = 0.012) -> np.ndarray:
    """Indices ``(min(k, K),) int`` of grasps ``poses`` ``(K, 4, 4)`` that cover ``cloud``
    ``(N, 3+)`` (the object they were sampled on): see the module. ``n_regions`` defaults to
    ``ceil(k / 2)``. A grasp with fewer than ``min_neighbours`` others within ``neighbour_radius``
    (position and scaled approach, as the spread) is taken only when its region has no other left:
    farthest-first picks isolated grasps, and an isolated grasp is more often a fluke of the
    cloud (on the development set: good 17-60 % against about 90 %). Deterministic for ``seed``."""
    if k < 0:
        raise ValueError(f"k must be non-negative, got {k}")
    P = as_poses(poses) if len(np.asarray(poses)) else np.zeros((0, 4, 4))
    k = min(int(k), len(P))
    if k == 0:
        return np.empty(0, np.int64)
    n_regions = int(np.ceil(k / 2)) if n_regions is None else int(n_regions)
    region, order = grasp_regions(P, cloud, max(1, n_regions), hand, seed=0 if seed is None else seed)
    feat = np.concatenate([P[:, :3, 3], approach_scale * P[:, :3, 0]], 1)
    supported = np.ones(len(P), bool)
    if min_neighbours > 0:
        from scipy.spatial import cKDTree

        supported = cKDTree(feat).query_ball_point(feat, neighbour_radius, return_length=True) - 1 >= min_neighbours
    dist = np.full(len(P), np.inf)
    taken = np.zeros(len(P), bool)
    out: list[int] = []
    members = [np.flatnonzero(region == r) for r in order]
    members = [m for m in members if len(m)]
    while len(out) < k:
        for m in members:
            free = m[~taken[m]]
            if not len(free):
                continue
            if supported[free].any():
                free = free[supported[free]]
            j = int(free[np.argmax(dist[free])])  # ties: the first (lowest index)
            out.append(j)
            taken[j] = True
            dist = np.minimum(dist, np.sum((feat - feat[j]) ** 2, axis=1))
            if len(out) == k:
                break
    return np.asarray(out, np.int64)
