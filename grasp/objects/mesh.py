"""Part-labelled open3d meshes: joining solids into one mesh, triangle areas, surface samples.

    mesh, labels = merge_solids(solids)                    # labels: (T,) int64
    points, tri = sample_cloud(mesh, 4096, seed=0)         # (4096, 3) float, (4096,) int
    point_labels = labels[tri]

open3d is imported only when a mesh is built.
"""
from __future__ import annotations

import numpy as np

from grasp.objects.primitives import Solid

__all__ = ["merge_solids", "triangle_areas", "part_areas", "sample_cloud"]


def merge_solids(solids: list[Solid]):
    """Join solids into one open3d mesh; returns ``(mesh, labels (T,) int)``."""
    import open3d as o3d

    verts, tris, labels, offset = [], [], [], 0
    for v, t, lab in solids:
        verts.append(v)
        tris.append(t + offset)
        labels.append(lab)
        offset += len(v)
    mesh = o3d.geometry.TriangleMesh(
        o3d.utility.Vector3dVector(np.concatenate(verts)), o3d.utility.Vector3iVector(np.concatenate(tris))
    )
    mesh.compute_triangle_normals()
    mesh.compute_vertex_normals()
    return mesh, np.concatenate(labels).astype(np.int64)


def triangle_areas(mesh) -> np.ndarray:
    """``(T,) float`` area of each triangle of an open3d mesh."""
    v = np.asarray(mesh.vertices)
    t = np.asarray(mesh.triangles)
    return 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)


def part_areas(mesh, triangle_labels: np.ndarray, n_parts: int) -> np.ndarray:
    """``(n_parts,) float``: surface area per part label."""
    return np.bincount(np.asarray(triangle_labels), weights=triangle_areas(mesh), minlength=n_parts)


def sample_cloud(mesh, n_points: int = 4096, seed: int = 0, noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Sample points uniformly by area on ``mesh`` (an open3d TriangleMesh).

    Returns ``(points (n_points, 3) float, triangle_ids (n_points,) int)``; per-point part labels
    are ``triangle_part_labels[triangle_ids]``. ``noise`` is the standard deviation (metres) of
    Gaussian jitter added to the points. Deterministic for a given ``seed``.
    """
    if n_points < 1:
        raise ValueError(f"n_points must be positive, got {n_points}")
    rng = np.random.default_rng(seed)
    v = np.asarray(mesh.vertices)
    t = np.asarray(mesh.triangles)
    area = triangle_areas(mesh)
    tri = rng.choice(len(t), size=n_points, p=area / area.sum())
    u, w = rng.random(n_points), rng.random(n_points)
    flip = u + w > 1.0
    u[flip], w[flip] = 1.0 - u[flip], 1.0 - w[flip]
    a, b, c = v[t[tri, 0]], v[t[tri, 1]], v[t[tri, 2]]
    pts = a + u[:, None] * (b - a) + w[:, None] * (c - a)
    if noise > 0:
        pts = pts + rng.normal(scale=noise, size=pts.shape)
    return pts, tri
