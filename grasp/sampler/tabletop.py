"""Preparing a tabletop capture for the sampler: the support plane as an obstacle, the hidden side
completed, the cloud thinned, the seen space (see :func:`grasp.sampler.sample_grasps`'s ``table``
and ``viewpoint``).

1. the table (:class:`~grasp.sampler.table.Table`), oriented towards the object;
2. with camera centres: the mirror-symmetric completion of the hidden side
   (:func:`~grasp.sampler.completion.complete_by_symmetry`, a second plane with
   ``config.second_mirror``) and the space the cameras saw
   (:class:`~grasp.sampler.completion.Visibility`, hands must stay in it, or in the space whose
   mirror image they saw: ``config.mirror_visibility``);
3. walls under the outline of low parts (:func:`~grasp.sampler.completion.support_walls`), and
   apart, a band under the edges of low plates for the sampler's last pass;
4. the union thinned to one point per ``config.voxel`` cube (observed points first).

Normals of the observed points are estimated on the full input (before thinning), mirrored for
the completion; walls carry their level normals, which refinement keeps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.errors import CloudError
from grasp.geometry import HandGeometry
from grasp.sampler.completion import Visibility, complete_by_symmetry, hand_grid, support_walls
from grasp.sampler.config import SamplerConfig
from grasp.sampler.normals import estimate_normals
from grasp.sampler.table import Table

__all__ = ["TabletopCloud", "prepare", "OBSERVED", "MIRRORED", "WALL"]

OBSERVED, MIRRORED, WALL = 0, 1, 2


@dataclass
class TabletopCloud:
    """The sampler's cloud of a tabletop capture: ``pts (N, 3)``, ``normals (N, 3)``, ``kind (N,)``
    (OBSERVED, MIRRORED or WALL), the table and, with cameras, the seen space (``visibility``,
    ``grid``: the hand's sample points) or None."""

    pts: np.ndarray
    normals: np.ndarray
    kind: np.ndarray
    table: Table
    visibility: Visibility | None
    grid: np.ndarray | None
    edges: np.ndarray | None = None  # (E, 3) the band under low plates' outlines (config.edge_band), thinned
    edge_normals: np.ndarray | None = None  # (E, 3) their level, outward normals
    skirt_depth: np.ndarray | None = None  # (N,) with SamplerConfig.skirt_span: depth of a skirt's (WALL) points below their outline, NaN elsewhere

    @property
    def added(self) -> np.ndarray:
        return self.pts[self.kind != OBSERVED]


def _voxel_first(points: np.ndarray, priority: np.ndarray, size: float) -> np.ndarray:
    """Sorted indices keeping one point per ``size`` cube: the lowest ``priority``, then the first."""
    q = np.floor((points - points.min(0)) / size).astype(np.int64)
    dims = q.max(0) + 1
    keys = (q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2]
    order = np.lexsort((np.arange(len(points)), priority))
    _, first = np.unique(keys[order], return_index=True)
    return np.sort(order[first])


def prepare(pts: np.ndarray, normals: np.ndarray | None, table, viewpoint, cfg: SamplerConfig, hand: HandGeometry,
            seed: int, capture: np.ndarray | None = None) -> TabletopCloud:
    """Build the :class:`TabletopCloud` of ``pts`` ``(N, 3)`` (optional ``normals``) on ``table``;
    ``capture`` ``(M, 3+)``: everything the cameras at ``viewpoint`` saw (default ``pts``)."""
    tab = Table(table, pts, hand, cfg.table_clearance, cfg.table_retreat)
    if normals is None:
        normals = estimate_normals(pts, cfg.normal_neighbours)
    kind = np.full(len(pts), OBSERVED, np.int8)
    depth = None  # of the skirt's points below their outline (skirt_span)
    vis = grid = None
    if viewpoint is not None:
        vp = np.atleast_2d(np.asarray(viewpoint, float))
        if vp.ndim != 2 or vp.shape[1] != 3 or not np.all(np.isfinite(vp)):
            raise CloudError(f"viewpoint must be a finite (3,) or (V, 3) array of camera centres, got shape {vp.shape}")
        seen = None  # everything the cameras saw, with capture
        if capture is not None and (cfg.unseen_occupied or cfg.lost_returns):
            seen = np.asarray(capture, float)
            if seen.ndim != 2 or seen.shape[1] < 3 or not np.all(np.isfinite(seen[:, :3])):
                raise CloudError(f"capture must be a finite (M, 3+) array, got shape {seen.shape}")
            seen = seen[:, :3]
        if cfg.unseen_occupied:
            vis, grid = Visibility(pts if seen is None else seen, vp, tab.normal, tab.offset, pts), hand_grid(hand)
        comp = complete_by_symmetry(pts, vp, tab.normal, tab.offset, seed=seed, second_plane=cfg.second_mirror,
                                    seen=seen if cfg.lost_returns else None)
        if len(comp.added):
            if vis is not None and cfg.mirror_visibility:
                planes = comp.planes if cfg.second_mirror_visibility else comp.planes[:1]
                vis.set_mirror(planes, turns=cfg.turn_visibility)
            normals = np.concatenate([normals, comp.mirror_vectors(normals)])
            pts = np.concatenate([pts, comp.added])
            kind = np.concatenate([kind, np.full(len(comp.added), MIRRORED, np.int8)])
    if cfg.support_walls > 0:
        walls, wall_n, skirt = support_walls(pts, tab.normal, tab.offset, normals, max_height=cfg.support_walls,
                                             bottom=cfg.table_clearance / 2, skirt=cfg.support_skirt, return_skirt=True)
        if len(walls):
            normals = np.concatenate([normals, wall_n])
            pts = np.concatenate([pts, walls])
            kind = np.concatenate([kind, np.full(len(walls), WALL, np.int8)])
            if cfg.skirt_span:
                depth = np.concatenate([np.full(len(pts) - len(walls), np.nan), skirt])
    edges = edge_n = None
    if cfg.edge_band > 0 and cfg.edge_grasps > 0 and cfg.support_walls > 0:
        edges, edge_n = support_walls(pts, tab.normal, tab.offset, normals, max_height=cfg.support_walls,
                                      bottom=cfg.table_clearance / 2, plate_edges=cfg.edge_band)
        if cfg.voxel > 0 and len(edges):
            keep = _voxel_first(edges, np.zeros(len(edges), np.int8), cfg.voxel)
            edges, edge_n = edges[keep], edge_n[keep]
    if vis is not None and (kind != OBSERVED).any():
        vis.footprint(pts)  # the completion's far side is under the object too
    if cfg.voxel > 0:
        keep = _voxel_first(pts, kind, cfg.voxel)
        pts, normals, kind = pts[keep], normals[keep], kind[keep]
        depth = None if depth is None else depth[keep]
    if len(pts) != len(tab.heights):
        tab = Table(tab.plane, pts, hand, cfg.table_clearance, cfg.table_retreat)
    return TabletopCloud(pts, normals, kind, tab, vis, grid, edges, edge_n, depth)
