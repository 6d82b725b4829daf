"""Simulated single-view tabletop captures of a real object: one depth camera (optionally a
second one) looking at the object on a table, ray cast with open3d.

The object rests on the table (``z = 0``, the scene frame) in one of its stable poses (by default
the one nearest its scan pose), turned about z at random and moved a little; the camera stands
``distance`` (about 0.55 m) from the object at ``elevation`` (40-65 degrees) and a random azimuth,
aimed at the object with a small error. Every pixel of a 640x480, 58-degree camera is cast
(:func:`grasp.objects.views.cast_on_table`, the procedural views' robot camera); a return keeps
the part label of the triangle it hit (-1 for the table). Depth noise is Gaussian along the ray
(``noise`` metres at 0.55 m, growing with the squared distance), grazing returns are dropped.
The table is cropped to ``table_margin`` around the object's footprint (the robot's
workspace box).

    cap = tabletop_capture(load("032_knife"), seed=4)
    cap.cloud, cap.labels      # (N, 3) float scene points, (N,) int64 part index or -1 (table)
    cap.object_pose            # (4, 4) float mesh frame -> scene
    cap.plane                  # (4,) float the table plane (a, b, c, d), object side positive
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Capture", "tabletop_capture", "object_pose"]


@dataclass
class Capture:
    """A simulated capture (scene frame: the table is ``z = 0``, z up)."""

    name: str
    cloud: np.ndarray  # (N, 3) float
    labels: np.ndarray  # (N,) int64 part index into the object's parts, -1 for the table
    object_pose: np.ndarray  # (4, 4) float mesh frame -> scene
    plane: np.ndarray  # (4,) float (0, 0, 1, 0)
    cameras: np.ndarray  # (V, 3) float camera centres
    seed: int

    @property
    def object_cloud(self) -> np.ndarray:
        """``(M, 3) float``: the returns from the object (ground truth segmentation)."""
        return self.cloud[self.labels >= 0]

    def parts_seen(self, n_parts: int) -> np.ndarray:
        """``(n_parts,) int``: returns per part."""
        lab = self.labels[self.labels >= 0]
        return np.bincount(lab, minlength=n_parts)


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def object_pose(obj, rng: np.random.Generator, resting: str = "upright", spread: float = 0.05) -> np.ndarray:
    """``(4, 4)`` mesh -> scene: a stable resting rotation (``"upright"``: the one nearest the scan
    pose; ``"any"``: drawn by probability), a random turn about z, the lowest point on ``z = 0`` and
    the footprint's centre within ``spread`` metres of the origin."""
    R_rest, prob = obj.resting_poses
    if resting == "upright":
        R0 = R_rest[obj.upright]
    elif resting == "any":
        R0 = R_rest[rng.choice(len(prob), p=prob / prob.sum())]
    else:
        raise ValueError(f"resting must be 'upright' or 'any', got {resting!r}")
    R = _rot_z(rng.uniform(0, 2 * np.pi)) @ R0
    v = np.asarray(obj.mesh.vertices) @ R.T
    lo, hi = v.min(0), v.max(0)
    t = np.array([-(lo[0] + hi[0]) / 2 + rng.uniform(-spread, spread), -(lo[1] + hi[1]) / 2 + rng.uniform(-spread, spread), -lo[2]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def tabletop_capture(obj, seed: int = 0, n_views: int = 1, distance: float = 0.55, elevation=(40.0, 65.0),
                     noise: float = 0.001, resting: str = "upright", table_margin: float = 0.10,
                     second_view_azimuth=(60.0, 120.0)) -> Capture:
    """Ray cast ``n_views`` (1 or 2) depth images of ``obj`` (a :class:`~grasp.realobjects.ycb.RealObject`)
    on a table; returns a :class:`Capture`. ``distance`` is the camera's distance to the object's
    centre (drawn within +-10 %), ``elevation`` the range of its elevation in degrees; a second
    view is ``second_view_azimuth`` degrees around from the first. Deterministic for ``seed``."""
    from grasp.objects.views import cast_on_table

    rng = np.random.default_rng(seed)
    T = object_pose(obj, rng, resting)
    verts = np.asarray(obj.mesh.vertices) @ T[:3, :3].T + T[:3, 3]
    tri_n = np.asarray(obj.mesh.triangle_normals) @ T[:3, :3].T
    p, tri, eyes = cast_on_table(verts, np.asarray(obj.mesh.triangles), tri_n, rng, n_views=n_views, distance=distance,
                                 elevation=elevation, noise=noise, second_view_azimuth=second_view_azimuth)
    lab = np.where(tri >= 0, np.asarray(obj.triangle_labels)[np.maximum(tri, 0)], -1)
    lo, hi = verts.min(0), verts.max(0)
    m = table_margin
    crop = np.all((p[:, :2] >= lo[:2] - m) & (p[:, :2] <= hi[:2] + m), axis=1) & (p[:, 2] <= hi[2] + m)
    p, lab = p[crop], lab[crop]
    return Capture(name=obj.name, cloud=p, labels=lab.astype(np.int64), object_pose=T,
                   plane=np.array([0.0, 0.0, 1.0, 0.0]), cameras=eyes, seed=int(seed))
