"""Check grasps against an object's mesh (not the cloud they were sampled from).

Collision-free: no point of a dense, area-uniform sampling of the surface lies inside a finger
or the palm box, and no point of those boxes lies inside the solid (open3d ``RaycastingScene``
occupancy, one scene per connected, closed component of the mesh).

Antipodal: closing the jaws along y, each jaw first touches the surface points within
``contact_band`` of the extreme of what lies between the jaws (at least three). Two rules judge
those contacts, both with the friction cone about the closing axis (facing the jaw):

- ``"mean"`` (the default, ``rule=``): each jaw's *mean* outward normal of its contacts lies inside
  the cone. A flat pad touches a smooth surface where the surface's normal is the closing axis,
  if that extreme lies under the pad; the band about such an extreme is symmetric about it, so
  its mean normal is the axis. Where the pad's border meets a slope instead, the band's normals
  all lean one way and the mean leaves the cone. On a convex edge the mean of its faces' normals
  stands for the pad's own normal, which is the contact normal of a rigid pad on an edge.
- ``"facet"``: on each jaw at least ``min_cone_fraction`` of the contacts have their own normal
  inside the cone (the rule of the benchmarks until 20 December 2026). The band has a fixed
  depth ``b``; on a smooth rod of radius ``r`` closed on exactly across, it covers the surface up
  to ``acos(1 - b / r)`` either side of the extreme, so with ``b`` = 0.25 mm and a 20 degree cone
  fewer than half its normals lie in the cone for any ``r`` under 1.07 mm (a test checks 0.8 mm):
  the rule refuses every grasp across a thin edge (a knife's blade, a spoon's or bowl's rim)
  however well it is aligned, and scanned edges' scattered facets make it worse.

Both are computed (``antipodal_facet``, ``antipodal_mean``); ``antipodal`` is the chosen one.
Neither tests the line between the two contact patches (the sampler's own antipodal test has
that condition, on the cloud): on a handle the two jaws' extremes often lie at opposite ends of the
fingers' height (the knife's pose 0: 72 of 186 candidates, 12 mm apart along it), a twist that the
squeeze undoes.

    checker = MeshChecker(mesh, triangle_labels)
    result = checker.check(poses)           # poses (K, 4, 4)
    result.collision_free.mean(), result.antipodal.mean(), result.contact_part
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.geometry import DEFAULT_HAND, HandGeometry, as_poses

__all__ = ["MeshChecker", "MeshCheck", "check_grasps", "RULES"]

RULES = ("mean", "facet")  # MeshChecker(rule=...): the antipodal rules (see the module)


@dataclass
class MeshCheck:
    """Per-grasp results, all ``(K,)``: ``collision_free`` and ``antipodal`` bool (by ``rule``),
    ``contact_part`` int (majority part label of the contact points, -1 when nothing is between the
    jaws), ``antipodal_facet`` and ``antipodal_mean`` bool (the two rules, see the module)."""

    collision_free: np.ndarray
    contact_part: np.ndarray
    antipodal_facet: np.ndarray
    antipodal_mean: np.ndarray
    rule: str = "mean"

    @property
    def antipodal(self) -> np.ndarray:
        """``(K,) bool``: antipodal by ``rule``."""
        return self.antipodal_mean if self.rule == "mean" else self.antipodal_facet

    @property
    def good(self) -> np.ndarray:
        """``(K,) bool``: collision-free and antipodal."""
        return self.collision_free & self.antipodal

    def summary(self) -> dict[str, float]:
        """Fractions of collision-free, antipodal and good grasps."""
        k = max(len(self.collision_free), 1)
        return {
            "n": int(len(self.collision_free)),
            "collision_free": float(self.collision_free.sum() / k),
            "antipodal": float(self.antipodal.sum() / k),
            "good": float(self.good.sum() / k),
        }


class MeshChecker:
    """Checks grasps on one mesh; build once, call :meth:`check` for any number of poses.

    mesh: ``open3d.geometry.TriangleMesh`` (outward triangle orientation); triangle_labels:
    optional ``(T,) int`` part labels; n_surface: surface samples used for contacts and
    collisions (their density must resolve the thinnest part); rule: ``"mean"`` or ``"facet"``, the
    antipodal rule of ``antipodal`` and ``good`` (see the module; both are always computed).
    """

    def __init__(
        self,
        mesh,
        triangle_labels: np.ndarray | None = None,
        hand: HandGeometry = DEFAULT_HAND,
        friction_deg: float = 20.0,
        contact_band: float = 0.00025,
        min_cone_fraction: float = 0.5,
        n_surface: int = 150_000,
        seed: int = 0,
        rule: str = "mean",
    ):
        import open3d as o3d

        from grasp.objects.mesh import sample_cloud

        if len(mesh.triangles) == 0:
            raise ValueError("the mesh has no triangles")
        if rule not in RULES:
            raise ValueError(f"unknown antipodal rule {rule!r}; choose one of: {', '.join(RULES)}")
        self.rule = rule
        self.hand = hand
        self.cos_mu = float(np.cos(np.radians(friction_deg)))
        self.contact_band = float(contact_band)
        self.min_cone_fraction = float(min_cone_fraction)
        tris = np.asarray(mesh.triangles)
        verts = np.asarray(mesh.vertices)
        self.labels = np.zeros(len(tris), np.int64) if triangle_labels is None else np.asarray(triangle_labels, np.int64)
        if self.labels.shape != (len(tris),):
            raise ValueError(f"triangle_labels must have shape ({len(tris)},), got {self.labels.shape}")
        self.points, tri = sample_cloud(mesh, n_surface, seed=seed)
        e1, e2 = verts[tris[:, 1]] - verts[tris[:, 0]], verts[tris[:, 2]] - verts[tris[:, 0]]
        tn = np.cross(e1, e2)
        tn /= np.maximum(np.linalg.norm(tn, axis=1, keepdims=True), 1e-15)
        self.normals = tn[tri]
        self.point_labels = self.labels[tri]
        # one occupancy scene per connected component (each assumed closed)
        comp, _, _ = mesh.cluster_connected_triangles()
        comp = np.asarray(comp)
        self._scenes = []
        for c in range(comp.max() + 1):
            scene = o3d.t.geometry.RaycastingScene()
            scene.add_triangles(
                o3d.core.Tensor(verts.astype(np.float32)), o3d.core.Tensor(tris[comp == c].astype(np.uint32))
            )
            self._scenes.append(scene)
        self._box_grid = np.concatenate([b.grid(4) for b in hand.boxes()])

    def inside(self, points: np.ndarray) -> np.ndarray:
        """``(N,) bool``: which of ``points`` ``(N, 3) float`` lie inside the solid."""
        import open3d as o3d

        q = o3d.core.Tensor(np.ascontiguousarray(points, dtype=np.float32))
        occ = np.zeros(len(points), bool)
        for scene in self._scenes:
            occ |= scene.compute_occupancy(q, nsamples=3).numpy().astype(bool)
        return occ

    def check(self, poses: np.ndarray, chunk: int = 16) -> MeshCheck:
        """Check ``poses`` ``(K, 4, 4)``; returns a :class:`MeshCheck`."""
        poses = as_poses(poses)
        k = len(poses)
        free = np.ones(k, bool)
        anti = np.zeros(k, bool)
        anti_mean = np.zeros(k, bool)
        part = np.full(k, -1, np.int64)
        h = self.hand
        half_h = h.hand_height / 2.0
        for s in range(0, k, chunk):
            P = poses[s : s + chunk]
            z = self.points @ P[:, :3, 2].T - np.sum(P[:, :3, 2] * P[:, :3, 3], axis=1)  # (N, C)
            for j in range(len(P)):
                sl = np.flatnonzero(np.abs(z[:, j]) <= half_h)
                local = (self.points[sl] - P[j, :3, 3]) @ P[j, :3, :3]
                x, y = local[:, 0], local[:, 1]
                ay = np.abs(y)
                in_x_fingers = (x >= h.palm_x) & (x <= h.tip_x)
                hit_fingers = in_x_fingers & (ay >= h.half_opening) & (ay <= h.outer_half_width)
                hit_palm = (x >= h.back_x) & (x < h.palm_x) & (ay <= h.outer_half_width)
                free[s + j] = not (hit_fingers.any() or hit_palm.any())
                held = in_x_fingers & (ay < h.half_opening)
                if held.any():
                    a, lab, am = self._antipodal(y[held], self.normals[sl[held]] @ P[j, :3, :3], self.point_labels[sl[held]])
                    anti[s + j], part[s + j], anti_mean[s + j] = a, lab, am
        grid = np.einsum("kij,nj->kni", poses[:, :3, :3], self._box_grid) + poses[:, None, :3, 3]
        occupied = self.inside(grid.reshape(-1, 3)).reshape(k, -1).any(1)
        free &= ~occupied
        return MeshCheck(collision_free=free, contact_part=part, antipodal_facet=anti, antipodal_mean=anti_mean,
                         rule=self.rule)

    def _antipodal(self, y, normals, labels) -> tuple[bool, int, bool]:
        # y (n,) along the closing axis, normals (n, 3) in the hand frame; returns (facet rule,
        # contact part, mean-normal rule)
        normal_y = normals[:, 1]
        # first-touch points: within contact_band of each extreme, at least three of them
        srt = np.sort(y)
        m = min(2, len(y) - 1)
        left = y <= max(srt[0] + self.contact_band, srt[m])
        right = y >= min(srt[-1] - self.contact_band, srt[-1 - m])
        ok_l = np.mean(normal_y[left] <= -self.cos_mu) >= self.min_cone_fraction
        ok_r = np.mean(normal_y[right] >= self.cos_mu) >= self.min_cone_fraction
        contacts = np.concatenate([labels[left], labels[right]])
        m_l, m_r = -normals[left].mean(0), normals[right].mean(0)
        mean_ok = (m_l[1] >= self.cos_mu * np.linalg.norm(m_l)) and (m_r[1] >= self.cos_mu * np.linalg.norm(m_r))
        return bool(ok_l and ok_r), int(np.bincount(contacts).argmax()), bool(mean_ok)


def check_grasps(mesh, poses: np.ndarray, triangle_labels: np.ndarray | None = None, **kwargs) -> MeshCheck:
    """One-shot :class:`MeshChecker` ``(mesh, triangle_labels, **kwargs).check(poses)``."""
    return MeshChecker(mesh, triangle_labels, **kwargs).check(poses)
