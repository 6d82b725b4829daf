"""Part-labelled synthetic objects (mug, knife, spatula, pan) and clouds sampled from them.

Every object is a union of closed (watertight) solids built from numpy: surfaces of revolution
(mug and pan bodies with a real cavity), swept tubes (mug handle), boxes and cylinders.
Solids may overlap but share no vertices, so each is one connected component of the mesh.
Every triangle carries a part label; ``part_names[label]`` names it.

    mesh, labels, names = make_object("mug", seed=0)      # labels: (T,) int
    points, tri = sample_cloud(mesh, 4096, seed=0)         # (4096, 3) float, (4096,) int
    point_labels = labels[tri]

Dimensions vary with ``seed`` within plausible ranges (metres); objects stand on ``z = 0`` in
their canonical pose. open3d is imported only when a mesh is built.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from grasp.errors import UnknownObjectError

__all__ = ["KINDS", "make_object", "sample_cloud", "part_areas", "triangle_areas"]

_SEGMENTS = 64  # facets around a surface of revolution


# -- solids as (vertices (V, 3), triangles (T, 3), labels (T,)) ---------------------------------
Solid = tuple[np.ndarray, np.ndarray, np.ndarray]


def _lathe(profile: np.ndarray, labels: np.ndarray, segments: int = _SEGMENTS) -> Solid:
    """Revolve a closed profile ``(M, 2) float`` of ``(r, z)`` about the z axis.

    The profile starts and ends on the axis (``r = 0``); ``labels`` ``(M-1,) int`` label the
    profile segments. Returns a closed surface with outward triangle orientation.
    """
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    verts, index = [], []
    for r, z in profile:
        if r == 0.0:  # a pole: one vertex
            index.append([len(verts)] * segments)
            verts.append([0.0, 0.0, z])
        else:
            index.append(list(range(len(verts), len(verts) + segments)))
            verts.extend([[r * c, r * s, z] for c, s in ring])
    tris, labs = [], []
    for i in range(len(profile) - 1):
        a, b = index[i], index[i + 1]
        for j in range(segments):
            k = (j + 1) % segments
            for tri in ((a[j], a[k], b[k]), (a[j], b[k], b[j])):
                if len(set(tri)) == 3:
                    tris.append(tri)
                    labs.append(labels[i])
    return _outward(np.array(verts, float), np.array(tris, int), np.array(labs, int))


def _tube(path: np.ndarray, radius: float, label: int, plane_normal: np.ndarray, sides: int = 24) -> Solid:
    """A closed tube of ``radius`` along a planar ``path`` ``(M, 3) float``, capped at both ends."""
    tangent = np.gradient(path, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    binormal = np.broadcast_to(plane_normal / np.linalg.norm(plane_normal), tangent.shape)
    normal = np.cross(binormal, tangent)
    ang = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    rings = path[:, None] + radius * (np.cos(ang)[None, :, None] * normal[:, None] + np.sin(ang)[None, :, None] * binormal[:, None])
    verts = [rings.reshape(-1, 3), path[[0, -1]]]
    m = len(path)
    tris = []
    for i in range(m - 1):
        for j in range(sides):
            k = (j + 1) % sides
            a, b, c, d = i * sides + j, i * sides + k, (i + 1) * sides + k, (i + 1) * sides + j
            tris += [(a, b, c), (a, c, d)]
    start, end = m * sides, m * sides + 1
    for j in range(sides):
        k = (j + 1) % sides
        tris.append((start, k, j))
        tris.append((end, (m - 1) * sides + j, (m - 1) * sides + k))
    tris = np.array(tris, int)
    return _outward(np.concatenate(verts), tris, np.full(len(tris), label))


def _box(lo, hi, label: int) -> Solid:
    """An axis-aligned box from corner ``lo`` to ``hi``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    verts = lo + corners * (hi - lo)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], int)
    return _outward(verts, tris, np.full(len(tris), label))


def _rod(start, length: float, radius: float, label: int, sides: int = 24) -> Solid:
    """A closed cylinder along +x from ``start`` ``(3,)``."""
    x = np.linspace(0.0, length, 9)
    path = np.asarray(start, float) + x[:, None] * np.array([1.0, 0.0, 0.0])
    return _tube(path, radius, label, np.array([0.0, 0.0, 1.0]), sides)


def _outward(verts: np.ndarray, tris: np.ndarray, labels: np.ndarray) -> Solid:
    """Flip every triangle if the enclosed signed volume is negative (normals pointing in)."""
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    if np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) < 0:
        tris = tris[:, ::-1].copy()
    return verts, tris, labels


def _merge(solids: list[Solid]):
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


# -- objects ------------------------------------------------------------------------------------
def _vessel_profile(radius: float, height: float, wall: float, bottom: float, rim_band: float) -> tuple[np.ndarray, np.ndarray]:
    """Profile of an open vessel with a solid wall; segment labels 0 = body, 1 = rim band."""
    r_in, z_band = radius - wall, height - rim_band
    prof = np.array(
        [[0, 0], [radius, 0], [radius, z_band], [radius, height], [r_in, height], [r_in, z_band], [r_in, bottom], [0, bottom]],
        float,
    )
    labels = np.array([0, 0, 1, 1, 1, 0, 0])
    return prof, labels


def _mug(rng: np.random.Generator):
    radius, height = rng.uniform(0.035, 0.045), rng.uniform(0.085, 0.11)
    wall, tube = rng.uniform(0.005, 0.007), rng.uniform(0.005, 0.0065)
    rho, gap = rng.uniform(0.028, 0.034), rng.uniform(0.006, 0.012)
    body = _lathe(*_vessel_profile(radius, height, wall, 0.006, 0.012))
    # Handle: an arc of a circle in the x-z plane whose ends sit half-way into the wall.
    depth = wall / 2.0
    cos0 = -(gap + depth) / rho
    phi0 = np.arccos(cos0)
    tube = min(tube, 0.9 * depth / abs(cos0))
    zc = height * 0.5
    phi = np.linspace(phi0, -phi0, 48)
    path = np.stack([radius + gap + rho * np.cos(phi), np.zeros_like(phi), zc + rho * np.sin(phi)], axis=1)
    handle = _tube(path, tube, 2, np.array([0.0, 1.0, 0.0]))
    return [body, handle], ["body", "rim", "handle"]


def _knife(rng: np.random.Generator):
    hl, hw, ht = rng.uniform(0.09, 0.11), rng.uniform(0.018, 0.024), rng.uniform(0.013, 0.017)
    bl, bw, bt = rng.uniform(0.11, 0.14), rng.uniform(0.022, 0.03), rng.uniform(0.0018, 0.0025)
    handle = _box([-hl, -hw / 2, 0.0], [0.0, hw / 2, ht], 0)
    zc = ht / 2
    blade = _box([-0.005, -bw / 2, zc - bt / 2], [bl, bw / 2, zc + bt / 2], 1)
    return [handle, blade], ["handle", "blade"]


def _spatula(rng: np.random.Generator):
    hl, hr = rng.uniform(0.14, 0.17), rng.uniform(0.008, 0.011)
    bl, bw, bt = rng.uniform(0.08, 0.1), rng.uniform(0.06, 0.075), rng.uniform(0.0025, 0.0035)
    handle = _rod([-hl, 0.0, hr], hl, hr, 0)
    blade = _box([-0.005, -bw / 2, hr - bt / 2], [bl, bw / 2, hr + bt / 2], 1)
    return [handle, blade], ["handle", "blade"]


def _pan(rng: np.random.Generator):
    radius, height = rng.uniform(0.1, 0.12), rng.uniform(0.04, 0.055)
    wall, hl, hr = rng.uniform(0.005, 0.007), rng.uniform(0.14, 0.17), rng.uniform(0.009, 0.012)
    body = _lathe(*_vessel_profile(radius, height, wall, 0.005, 0.012))
    handle = _rod([radius - wall / 2, 0.0, height * 0.55], hl + wall / 2, hr, 2)
    return [body, handle], ["body", "rim", "handle"]


_BUILDERS: dict[str, Callable] = {"mug": _mug, "knife": _knife, "spatula": _spatula, "pan": _pan}
KINDS: tuple[str, ...] = tuple(_BUILDERS)


def make_object(kind: str, seed: int = 0):
    """Build a part-labelled synthetic object.

    Returns ``(mesh, triangle_part_labels, part_names)``: an ``open3d.geometry.TriangleMesh``
    (outward triangle normals computed), ``(T,) int64`` labels indexing ``part_names``
    (``list[str]``). Raises :class:`~grasp.errors.UnknownObjectError` for an unknown ``kind``.
    """
    if kind not in _BUILDERS:
        raise UnknownObjectError(f"unknown synthetic object {kind!r}; choose one of: {', '.join(KINDS)}")
    rng = np.random.default_rng(seed)
    solids, names = _BUILDERS[kind](rng)
    mesh, labels = _merge(solids)
    return mesh, labels, list(names)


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
