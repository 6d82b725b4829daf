"""Grasps on a real object in a capture, checked against the full mesh *and* the table, and the
part each grasp holds.

- collision-free: :class:`grasp.mesh_checks.MeshChecker` on the full mesh (not the cloud), and
  every corner of the fingers and the palm above the table (``z >= 0`` in the scene frame), at
  the grasp and retreated ``retreat`` metres back along the approach (a hand cannot come up
  through the table);
- antipodal: the mesh checker's friction-cone test on the mesh's first-touch points, by its
  ``rule`` (default ``"mean"``: each jaw's mean contact normal in the cone; both rules are kept,
  ``antipodal_facet`` / ``antipodal_mean``, ``good_facet`` / ``good_mean``; see grasp.mesh_checks);
- held part: the part most (more than half) of the mesh surface between the fingers belongs to,
  -1 when no part has the majority or nothing is between the fingers.

    checker = SceneChecker(obj)                         # once per object (dense surface sampling)
    res = checker.check(poses, capture.object_pose)     # poses (K, 4, 4) in the scene frame
    res.good, res.held_part, res.summary()
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.geometry import DEFAULT_HAND, HandGeometry, as_poses, invert_poses

__all__ = ["SceneChecker", "SceneCheck", "hand_corners"]


def hand_corners(hand: HandGeometry = DEFAULT_HAND) -> np.ndarray:
    """``(24, 3) float``: the corners of the fingers and the palm in the gripper frame."""
    out = []
    for b in hand.boxes():
        out += [[x, y, z] for x in (b.lo[0], b.hi[0]) for y in (b.lo[1], b.hi[1]) for z in (b.lo[2], b.hi[2])]
    return np.array(out)


@dataclass
class SceneCheck:
    """Per grasp, all ``(K,)``: mesh and table collision, antipodal, held part and its share."""

    mesh_free: np.ndarray
    table_free: np.ndarray
    held_part: np.ndarray  # int, -1: none
    held_share: np.ndarray  # float, share of the surface between the fingers on held_part
    antipodal_facet: np.ndarray  # bool, the facet rule (grasp.mesh_checks)
    antipodal_mean: np.ndarray  # bool, the mean-normal rule
    rule: str = "mean"  # the rule of antipodal and good

    @property
    def antipodal(self) -> np.ndarray:
        return self.antipodal_mean if self.rule == "mean" else self.antipodal_facet

    @property
    def collision_free(self) -> np.ndarray:
        return self.mesh_free & self.table_free

    @property
    def good(self) -> np.ndarray:
        return self.collision_free & self.antipodal

    @property
    def good_facet(self) -> np.ndarray:
        """``(K,) bool``: collision-free and antipodal by the facet rule."""
        return self.collision_free & self.antipodal_facet

    @property
    def good_mean(self) -> np.ndarray:
        """``(K,) bool``: collision-free and antipodal by the mean-normal rule."""
        return self.collision_free & self.antipodal_mean

    def summary(self) -> dict:
        k = max(len(self.good), 1)
        return {"n": int(len(self.good)), "collision_free": float(self.collision_free.sum() / k),
                "table_free": float(self.table_free.sum() / k), "antipodal": float(self.antipodal.sum() / k),
                "good": float(self.good.sum() / k)}


class SceneChecker:
    """Checks grasps on one real object (built once: dense surface samples and occupancy scenes)."""

    def __init__(self, obj, hand: HandGeometry = DEFAULT_HAND, n_surface: int = 150_000, seed: int = 0,
                 retreat: float = 0.05, rule: str = "mean"):
        from grasp.mesh_checks import MeshChecker

        self.obj, self.hand, self.retreat = obj, hand, float(retreat)
        self.mesh = MeshChecker(obj.mesh, obj.triangle_labels, hand=hand, n_surface=n_surface, seed=seed, rule=rule)
        self.corners = hand_corners(hand)

    def table_free(self, poses: np.ndarray) -> np.ndarray:
        """``(K,) bool``: the hand above the table (``z >= 0``, scene frame) at the grasp and retreated."""
        P = as_poses(poses)
        c = np.einsum("kij,nj->kni", P[:, :3, :3], self.corners) + P[:, None, :3, 3]  # (K, 24, 3)
        back = c - self.retreat * P[:, None, :3, 0]
        return (c[..., 2].min(1) >= 0.0) & (back[..., 2].min(1) >= 0.0)

    def held(self, poses_mesh: np.ndarray, chunk: int = 32) -> tuple[np.ndarray, np.ndarray]:
        """``(part (K,) int, share (K,) float)`` for poses in the mesh frame: the majority part of the
        surface samples inside the closing region (-1 when none holds more than half)."""
        h = self.hand
        pts, lab = self.mesh.points, self.mesh.point_labels
        n_parts = len(self.obj.parts)
        part = np.full(len(poses_mesh), -1, np.int64)
        share = np.zeros(len(poses_mesh))
        for s in range(0, len(poses_mesh), chunk):
            P = poses_mesh[s : s + chunk]
            z = pts @ P[:, :3, 2].T - np.sum(P[:, :3, 2] * P[:, :3, 3], axis=1)
            for j in range(len(P)):
                sl = np.flatnonzero(np.abs(z[:, j]) <= h.hand_height / 2)
                local = (pts[sl] - P[j, :3, 3]) @ P[j, :3, :3]
                inside = (local[:, 0] >= h.palm_x) & (local[:, 0] <= h.tip_x) & (np.abs(local[:, 1]) < h.half_opening)
                if not inside.any():
                    continue
                counts = np.bincount(lab[sl[inside]], minlength=n_parts)
                best = int(np.argmax(counts))
                share[s + j] = counts[best] / counts.sum()
                if share[s + j] > 0.5:
                    part[s + j] = best
        return part, share

    def check(self, poses: np.ndarray, object_pose: np.ndarray) -> SceneCheck:
        """Check grasps ``poses`` ``(K, 4, 4)`` given in the scene frame, the object placed by
        ``object_pose`` ``(4, 4)`` (mesh frame -> scene)."""
        P = as_poses(poses) if len(np.asarray(poses)) else np.zeros((0, 4, 4))
        if len(P) == 0:
            e = np.zeros(0, bool)
            return SceneCheck(e, e, np.zeros(0, np.int64), np.zeros(0), e, e, self.mesh.rule)
        local = invert_poses(np.asarray(object_pose, float))[None] @ P
        m = self.mesh.check(local)
        part, share = self.held(local)
        return SceneCheck(mesh_free=m.collision_free, table_free=self.table_free(P), held_part=part, held_share=share,
                          antipodal_facet=m.antipodal_facet, antipodal_mean=m.antipodal_mean, rule=m.rule)
