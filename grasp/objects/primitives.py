"""Mesh primitives of the object factory: closed, outward-oriented, part-labelled solids (numpy only).

A solid is ``(vertices (V, 3) float, triangles (T, 3) int, labels (T,) int)``: a closed surface
with outward triangle orientation whose every triangle carries a part label. Objects are unions
of solids that may overlap but share no vertices, so each solid is one connected, closed
component of the final mesh (:func:`grasp.objects.mesh.merge_solids` joins them).

Builders: :func:`lathe` (surfaces of revolution, also rings), :func:`sweep` (a cross-section
swept along a path, capped or closed), :func:`tube` (a circular tube along a planar path),
:func:`slab` (an extruded plate), :func:`box`, :func:`rounded_bar`, :func:`rod`,
:func:`ellipsoid`, :func:`shell` (a bowl-shaped shell), :func:`heightfield`; transforms
:func:`place`, :func:`warp`, :func:`rot`; 2-D sections and paths :func:`circle`,
:func:`superellipse`, :func:`smooth_path`, :func:`bezier`.
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "Solid", "outward", "rot", "place", "warp", "circle", "superellipse", "smooth_path", "bezier", "sweep", "tube",
    "slab", "lathe", "box", "ellipsoid", "rounded_bar", "rod", "shell", "heightfield",
]

Solid = tuple[np.ndarray, np.ndarray, np.ndarray]


def outward(verts: np.ndarray, tris: np.ndarray, labels: np.ndarray) -> Solid:
    """Flip every triangle if the enclosed signed volume is negative (normals pointing in)."""
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    if np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) < 0:
        tris = tris[:, ::-1].copy()
    return verts, tris, labels


def rot(axis: str, deg: float) -> np.ndarray:
    """``(3, 3)`` rotation by ``deg`` degrees about ``axis`` in ``"xyz"``."""
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def place(solid: Solid, R: np.ndarray | None = None, t=(0.0, 0.0, 0.0), scale=None) -> Solid:
    """``solid`` scaled (per axis), rotated by ``R`` then translated by ``t``; orientation kept outward."""
    v, tri, lab = solid
    v = v.copy()
    if scale is not None:
        v = v * np.asarray(scale, float)
    if R is not None:
        v = v @ np.asarray(R, float).T
    return outward(v + np.asarray(t, float), tri.copy(), lab)


def warp(solid: Solid, fn) -> Solid:
    """Apply ``fn((V, 3)) -> (V, 3)`` to the vertices (a smooth map keeps the solid closed)."""
    v, tri, lab = solid
    return outward(fn(v.copy()), tri, lab)


def circle(r: float, n: int = 20) -> np.ndarray:
    """``(n, 2)`` points of the circle of radius ``r`` (counter-clockwise)."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return r * np.stack([np.cos(a), np.sin(a)], 1)


def superellipse(a: float, b: float, p: float = 4.0, n: int = 24) -> np.ndarray:
    """``(n, 2)`` rounded rectangle ``|u/a|^p + |v/b|^p = 1`` (p=2 ellipse, large p box)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    return np.stack([a * np.sign(c) * np.abs(c) ** (2 / p), b * np.sign(s) * np.abs(s) ** (2 / p)], 1)


def smooth_path(points, n: int = 40, iters: int = 3, closed: bool = False) -> np.ndarray:
    """Round the corners of a polyline (Chaikin) and resample it to ``n`` points by arc length."""
    p = np.asarray(points, float)
    for _ in range(iters):
        q = np.concatenate([p[1:], p[:1]]) if closed else p[1:]
        a = p if closed else p[:-1]
        new = np.empty((2 * len(a), 3))
        new[0::2], new[1::2] = 0.75 * a + 0.25 * q, 0.25 * a + 0.75 * q
        p = new if closed else np.concatenate([points[:1], new, np.asarray(points, float)[-1:]])
    seg = np.linalg.norm(np.diff(np.concatenate([p, p[:1]]) if closed else p, axis=0), axis=1)
    s = np.concatenate([[0], np.cumsum(seg)])
    pts = np.concatenate([p, p[:1]]) if closed else p
    target = np.linspace(0, s[-1], n + (1 if closed else 0))
    out = np.stack([np.interp(target, s, pts[:, k]) for k in range(3)], 1)
    return out[:-1] if closed else out


def sweep(path, section, label, scale=None, up=None, closed: bool = False) -> Solid:
    """A closed solid swept along ``path`` ``(M, 3)`` with cross-section ``section`` ``(S, 2)``.

    The section is star-shaped about the path; ``scale`` ``(M,)`` or ``(M, 2)`` scales it per path
    point; ``label`` is one int or ``(M-1,)`` per path segment. With ``up`` (a normal of a planar
    path) the section's second axis stays along ``up``; otherwise frames are propagated along the
    path. ``closed`` joins the last ring to the first (a ring, no caps); otherwise the ends are capped.
    """
    path = np.asarray(path, float)
    section = np.asarray(section, float)
    m, s_n = len(path), len(section)
    if closed:
        tangent = np.roll(path, -1, 0) - np.roll(path, 1, 0)
    else:
        tangent = np.gradient(path, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    if up is not None:
        b = np.broadcast_to(np.asarray(up, float) / np.linalg.norm(up), tangent.shape)
        n = np.cross(b, tangent)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        b = np.cross(tangent, n)
    else:
        n = np.empty_like(tangent)
        ref = np.array([0.0, 0.0, 1.0]) if abs(tangent[0, 2]) < 0.9 else np.array([0.0, 1.0, 0.0])
        cur = ref - tangent[0] * (ref @ tangent[0])
        for i in range(m):
            cur = cur - tangent[i] * (cur @ tangent[i])
            cur /= np.linalg.norm(cur)
            n[i] = cur
        b = np.cross(tangent, n)
    sc = np.ones((m, 2)) if scale is None else np.asarray(scale, float).reshape(m, -1) * np.ones((1, 2))
    rings = path[:, None] + (sc[:, None, 0:1] * section[None, :, 0:1]) * n[:, None] + (sc[:, None, 1:2] * section[None, :, 1:2]) * b[:, None]
    seg_lab = np.broadcast_to(np.asarray(label), (m if closed else m - 1,))
    tris, labs = [], []
    for i in range(m if closed else m - 1):
        i2 = (i + 1) % m
        for j in range(s_n):
            k = (j + 1) % s_n
            a, bb, c, d = i * s_n + j, i * s_n + k, i2 * s_n + k, i2 * s_n + j
            tris += [(a, bb, c), (a, c, d)]
            labs += [seg_lab[i]] * 2
    verts = [rings.reshape(-1, 3)]
    if not closed:
        start, end = m * s_n, m * s_n + 1
        verts.append(path[[0, -1]])
        for j in range(s_n):
            k = (j + 1) % s_n
            tris += [(start, k, j), (end, (m - 1) * s_n + j, (m - 1) * s_n + k)]
            labs += [seg_lab[0], seg_lab[-1]]
    return outward(np.concatenate(verts), np.array(tris, int), np.array(labs, int))


def slab(outline, half_t, label, centre=None, half_t_centre=None, z: float = 0.0) -> Solid:
    """A plate: the star-shaped polygon ``outline`` ``(M, 2)`` (xy) extruded symmetrically about
    ``z`` by ``half_t`` (one float or ``(M,)`` per vertex, e.g. thinner at a cutting edge)."""
    o = np.asarray(outline, float)
    m = len(o)
    h = np.broadcast_to(np.asarray(half_t, float), (m,))
    c = o.mean(0) if centre is None else np.asarray(centre, float)
    hc = float(h.max() if half_t_centre is None else half_t_centre)
    verts = np.concatenate([np.c_[o, z + h], np.c_[o, z - h], [[c[0], c[1], z + hc], [c[0], c[1], z - hc]]])
    ct, cb = 2 * m, 2 * m + 1
    tris = []
    for i in range(m):
        j = (i + 1) % m
        tris += [(ct, i, j), (cb, m + j, m + i), (i, m + i, m + j), (i, m + j, j)]
    tris = np.array(tris, int)
    return outward(verts, tris, np.full(len(tris), label))


def lathe(profile, labels, segments: int = 48, ring: bool = False) -> Solid:
    """Surface of revolution about z of the ``(r, z)`` ``profile`` ``(M, 2) float``.

    Without ``ring`` the profile starts and ends on the axis (``r = 0``, a pole: one vertex) and
    ``labels`` ``(M-1,) int`` label its segments. With ``ring`` the profile is a closed loop off the
    axis (a torus-like solid, ``labels`` one per segment including the closing one). Returns a
    closed surface with outward triangle orientation.
    """
    profile = np.asarray(profile, float)
    if not ring:
        labels = np.asarray(labels)
        ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
        ring_xy = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        verts, index = [], []
        for r, z in profile:
            if r == 0.0:  # a pole: one vertex
                index.append([len(verts)] * segments)
                verts.append([0.0, 0.0, z])
            else:
                index.append(list(range(len(verts), len(verts) + segments)))
                verts.extend([[r * c, r * s, z] for c, s in ring_xy])
        tris, labs = [], []
        for i in range(len(profile) - 1):
            a, b = index[i], index[i + 1]
            for j in range(segments):
                k = (j + 1) % segments
                for tri in ((a[j], a[k], b[k]), (a[j], b[k], b[j])):
                    if len(set(tri)) == 3:
                        tris.append(tri)
                        labs.append(labels[i])
        return outward(np.array(verts, float), np.array(tris, int), np.array(labs, int))
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    m = len(profile)
    verts = (profile[:, None, 0:1] * np.stack([np.cos(ang), np.sin(ang)], 1)[None]).reshape(-1, 2)
    verts = np.c_[verts, np.repeat(profile[:, 1], segments)]
    tris, labs = [], []
    for i in range(m):
        i2 = (i + 1) % m
        for j in range(segments):
            k = (j + 1) % segments
            a, b, c, d = i * segments + j, i * segments + k, i2 * segments + k, i2 * segments + j
            tris += [(a, b, c), (a, c, d)]
            labs += [labels[i]] * 2
    return outward(verts, np.array(tris, int), np.array(labs, int))



def ellipsoid(centre, radii, label, segments: int = 32) -> Solid:
    """An ellipsoid at ``centre`` ``(3,)`` with semi-axes ``radii`` ``(3,)``."""
    t = np.linspace(-np.pi / 2, np.pi / 2, 13)
    prof = np.c_[np.cos(t), np.sin(t)]
    prof[0, 0] = prof[-1, 0] = 0.0
    return place(lathe(prof, np.full(len(prof) - 1, label), segments), t=centre, scale=radii)


def rounded_bar(start, end, a: float, b: float, label, p: float = 4.0, up=(0.0, 0.0, 1.0), n: int = 8) -> Solid:
    """A straight bar with a rounded-rectangle section (half-widths ``a`` sideways, ``b`` along ``up``)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    path = start + np.linspace(0, 1, n)[:, None] * (end - start)
    up = np.asarray(up, float)
    axis = (end - start) / np.linalg.norm(end - start)
    up = up - axis * (up @ axis)
    if np.linalg.norm(up) < 1e-6:
        up = _perp(axis)
    return sweep(path, superellipse(a, b, p, 24), label, up=up)


def rod(start, end, r: float, label, sides: int = 16) -> Solid:
    """A round bar of radius ``r`` from ``start`` to ``end`` ``(3,)`` (24 facets; ``sides`` is unused)."""
    return rounded_bar(start, end, r, r, label, p=2.0, up=_perp(np.asarray(end, float) - np.asarray(start, float)))


def _perp(v) -> np.ndarray:
    v = np.asarray(v, float)
    ref = np.array([0.0, 0.0, 1.0]) if abs(v[2]) < 0.9 * np.linalg.norm(v) else np.array([1.0, 0.0, 0.0])
    return np.cross(v, ref)


def bezier(p0, p1, p2, p3, n: int = 32) -> np.ndarray:
    """``(n, 3)`` points of the cubic Bezier curve with control points ``p0 .. p3`` ``(3,)``."""
    t = np.linspace(0, 1, n)[:, None]
    p0, p1, p2, p3 = (np.asarray(x, float) for x in (p0, p1, p2, p3))
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3



def tube(path: np.ndarray, radius: float, label: int, plane_normal: np.ndarray, sides: int = 24) -> Solid:
    """A closed tube of ``radius`` along a planar ``path`` ``(M, 3) float``, capped at both ends
    (``plane_normal`` ``(3,)``: the path's plane; ``sides`` facets around it)."""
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
    return outward(np.concatenate(verts), tris, np.full(len(tris), label))


def box(lo, hi, label: int) -> Solid:
    """An axis-aligned box from corner ``lo`` to ``hi``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    verts = lo + corners * (hi - lo)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], int)
    return outward(verts, tris, np.full(len(tris), label))


def shell(radius: float, depth: float, wall: float, lab_out: int, lab_rim: int, lab_in: int, flat: float = 0.3, segments: int = 40) -> Solid:
    """A bowl-shaped shell (spoon / ladle / strainer bowl), opening up, bottom at z = 0."""
    t = np.linspace(0, 1, 10)
    rf = flat * radius
    r_out = rf + (radius - rf) * np.sin(t * np.pi / 2)
    z_out = depth * (1 - np.cos(t * np.pi / 2)) ** 0.8
    inner = np.c_[np.maximum(r_out - wall, 0.0), np.maximum(z_out + wall * 0.7, wall)][::-1]
    inner[-1, 0] = 0.0
    prof = np.concatenate([[[0.0, 0.0]], np.c_[r_out, z_out], inner[:-1], [[0.0, inner[-1, 1]]]])
    # drop duplicate inner points that collapsed onto the axis
    keep = np.ones(len(prof), bool)
    keep[1:-1] = ~((prof[1:-1, 0] <= 1e-9))
    prof = prof[keep]
    n_out = 10
    labs = [lab_out] * n_out + [lab_rim] + [lab_in] * (len(prof) - n_out - 2)
    return lathe(prof, labs[: len(prof) - 1], segments)



def heightfield(size_x, size_y, top, labels_fn, nx=24, ny=16) -> Solid:
    """Closed slab on z = 0 with top surface ``top(x, y) > 0``; ``labels_fn(x, y)`` labels cells."""
    xs, ys = np.linspace(-size_x / 2, size_x / 2, nx), np.linspace(-size_y / 2, size_y / 2, ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    Z = top(X, Y)
    vt = np.c_[X.ravel(), Y.ravel(), Z.ravel()]
    vb = np.c_[X.ravel(), Y.ravel(), np.zeros(nx * ny)]
    idx = lambda i, j: i * ny + j  # noqa: E731
    off = nx * ny
    tris, labs = [], []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            lab = labels_fn(0.5 * (xs[i] + xs[i + 1]), 0.5 * (ys[j] + ys[j + 1]))
            tris += [(a, b, c), (a, c, d), (off + a, off + c, off + b), (off + a, off + d, off + c)]
            labs += [lab] * 4
    # side walls around the boundary loop
    loop = [idx(i, 0) for i in range(nx)] + [idx(nx - 1, j) for j in range(1, ny)] + [idx(i, ny - 1) for i in range(nx - 2, -1, -1)] + [idx(0, j) for j in range(ny - 2, 0, -1)]
    for k in range(len(loop)):
        a, b = loop[k], loop[(k + 1) % len(loop)]
        x, y = vt[a, 0], vt[a, 1]
        lab = labels_fn(x, y)
        tris += [(a, off + a, off + b), (a, off + b, b)]
        labs += [lab] * 2
    return outward(np.concatenate([vt, vb]), np.array(tris, int), np.array(labs, int))
