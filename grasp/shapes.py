"""Shape families of part-labelled closed solids, built from numpy (no open3d here).

Each builder takes ``p`` (a dict of sampled parameters, see :mod:`grasp.catalog`) and ``rng``
(``numpy.random.Generator``, for small extra variation) and returns ``(solids, parts)``:
``solids`` is a list of ``(vertices (V, 3), triangles (T, 3), labels (T,))`` closed surfaces with
outward orientation, ``parts`` a list of ``(name, role)`` pairs indexed by the labels.
Solids may overlap but share no vertices, so each is one connected, closed component.

Conventions (metres): long tools lie along +x with the handle at negative x; containers stand on
``z = 0`` with their opening up (+z). :func:`grasp.catalog.make_instance` moves every object so
that it rests on ``z = 0`` centred in x and y.

Families (builders): ``vessel`` (handled and open containers), ``tool`` (long-handled tools with a
working head, bladed tools), ``limbs`` (two-limbed tools), ``bottle`` (bottles and sprayers),
``flat`` (flat or soft objects), ``cylinder`` (rolling pins, rollers).
"""
from __future__ import annotations

import numpy as np

from grasp.synthetic import _box, _lathe, _outward

__all__ = ["BUILDERS", "ROLES", "sweep", "slab", "lathe", "place", "rot", "circle", "superellipse"]

ROLES = ("handle", "working", "opening", "body")
Solid = tuple[np.ndarray, np.ndarray, np.ndarray]


# -- primitives ---------------------------------------------------------------------------------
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
    return _outward(v + np.asarray(t, float), tri.copy(), lab)


def warp(solid: Solid, fn) -> Solid:
    """Apply ``fn((V, 3)) -> (V, 3)`` to the vertices (a smooth map keeps the solid closed)."""
    v, tri, lab = solid
    return _outward(fn(v.copy()), tri, lab)


def circle(r: float, n: int = 20) -> np.ndarray:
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
    return _outward(np.concatenate(verts), np.array(tris, int), np.array(labs, int))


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
    return _outward(verts, tris, np.full(len(tris), label))


def lathe(profile, labels, segments: int = 48, ring: bool = False) -> Solid:
    """Surface of revolution about z of the ``(r, z)`` ``profile``; ``ring``: the profile is a closed
    loop off the axis (a torus-like solid, ``labels`` one per segment including the closing one)."""
    profile = np.asarray(profile, float)
    if not ring:
        return _lathe(profile, np.asarray(labels), segments)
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
    return _outward(verts, np.array(tris, int), np.array(labs, int))


def ellipsoid(centre, radii, label, segments: int = 32) -> Solid:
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
    return rounded_bar(start, end, r, r, label, p=2.0, up=_perp(np.asarray(end, float) - np.asarray(start, float)))


def _perp(v) -> np.ndarray:
    v = np.asarray(v, float)
    ref = np.array([0.0, 0.0, 1.0]) if abs(v[2]) < 0.9 * np.linalg.norm(v) else np.array([1.0, 0.0, 0.0])
    return np.cross(v, ref)


def bezier(p0, p1, p2, p3, n: int = 32) -> np.ndarray:
    t = np.linspace(0, 1, n)[:, None]
    p0, p1, p2, p3 = (np.asarray(x, float) for x in (p0, p1, p2, p3))
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3


class Parts:
    """Ordered part table: ``P("blade", "working")`` returns the label of that part."""

    def __init__(self) -> None:
        self.items: list[tuple[str, str]] = []

    def __call__(self, name: str, role: str) -> int:
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r}")
        for i, (n, _) in enumerate(self.items):
            if n == name:
                return i
        self.items.append((name, role))
        return len(self.items) - 1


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


# -- vessels: handled and open containers -------------------------------------------------------
def _outer_radius(p, z):
    """Outer radius of a vessel at height ``z`` for the profile kinds of :func:`vessel`."""
    R, h, kind = p["radius"], p["height"], p.get("profile", "straight")
    u = np.clip(np.asarray(z, float) / h, 0, 1)
    foot = p.get("foot", 0.8)
    if kind == "straight":
        return R * (foot + (1 - foot) * np.minimum(u / 0.15, 1.0)) if foot < 1 else np.full_like(u, R)
    if kind == "taper":  # wider at the top
        return R * (foot + (1 - foot) * u)
    if kind == "bowl":
        return R * (foot + (1 - foot) * np.sin(np.minimum(u, 1) * np.pi / 2) ** 0.7)
    if kind == "bulge":  # pitcher / keg-like belly
        return R * (foot + (1 - foot) * np.sin(np.pi * np.minimum(u * 0.8 + 0.1, 1.0)))
    if kind == "vase":  # belly then a neck and a flared mouth
        neck = p.get("neck", 0.45)
        return R * (foot + (1 - foot) * np.sin(np.pi * np.minimum(u / 0.75, 1.0)) ** 1.2) * (u < 0.75) + (
            u >= 0.75
        ) * R * (neck + (1 - neck) * ((u - 0.75) / 0.25) ** 2 * 0.6)
    if kind == "cone":  # funnel: narrow spout at the bottom, cone above
        rs, zs = p["spout_radius"], p["spout_len"] / h
        return np.where(u < zs, rs, rs + (R - rs) * np.clip((u - zs) / (1 - zs), 0, 1) ** 1.1)
    raise ValueError(f"unknown vessel profile {kind!r}")


def vessel(p, rng):
    """Open container of revolution with optional handles, spout, foot ring and working interior.

    p: radius, height, wall, bottom, rim_band, profile; handle in {none, loop, rod, two_loops,
    two_tabs, arc}; spout in {none, lip, tube}; interior ("body" or a working part name).
    """
    P = Parts()
    R, h, wall = p["radius"], p["height"], p["wall"]
    bottom, band = p.get("bottom", 0.006), p.get("rim_band", 0.012)
    body, rim = P(p.get("body_name", "body"), p.get("body_role", "body")), P(p.get("rim_name", "rim"), "opening")
    bands = [(P(n, r), lo * h, hi * h) for n, r, lo, hi in p.get("bands", ())]  # extra outer bands
    inner_lab = P(p["interior"], "working") if p.get("interior") else body
    open_bottom = p.get("profile") == "cone"
    zs = np.linspace(0, h, 24)
    r_out = _outer_radius(p, zs)
    r_in = np.maximum(r_out - wall, 0.002)
    z_in = np.linspace(bottom, h, 24) if not open_bottom else zs
    r_in = np.maximum(_outer_radius(p, z_in) - wall, 0.002)
    def outer_label(z):
        for lab, lo, hi in bands:
            if lo <= z < hi:
                return lab
        return rim if z > h - band else body

    lab_out = [outer_label(z) for z in 0.5 * (zs[1:] + zs[:-1])]
    lab_in = [rim if z > h - band else inner_lab for z in 0.5 * (z_in[1:] + z_in[:-1])][::-1]
    if open_bottom:  # a tube-like ring profile: outer up, inner down, closed loop
        prof = np.concatenate([np.c_[r_out, zs], np.c_[r_in, z_in][::-1]])
        spout = P("spout", "opening")
        ls = p["spout_len"]
        lab_out = [spout if z < ls else l for z, l in zip(0.5 * (zs[1:] + zs[:-1]), lab_out)]
        lab_in = [spout if z < ls else l for z, l in zip(0.5 * (z_in[1:] + z_in[:-1])[::-1], lab_in)]
        labs = lab_out + [rim] + lab_in + [spout]
        solids = [lathe(prof, labs, 48, ring=True)]
    else:
        prof = np.concatenate([[[0.0, 0.0]], np.c_[r_out, zs], np.c_[r_in, z_in][::-1], [[0.0, bottom]]])
        labs = [body] + lab_out + [rim] + lab_in + [inner_lab]
        solids = [lathe(prof, labs, 48)]
    ra = lambda z: float(_outer_radius(p, z)) - wall / 2  # noqa: E731 (mid-wall radius)
    kind = p.get("handle", "none")
    if kind != "none":
        hl = P(p.get("handle_name", "handle"), "handle")
        hr = p.get("handle_r", 0.006)
        if kind in ("loop", "two_loops", "back_loop"):
            z1, z2 = h * p.get("handle_top", 0.8), h * p.get("handle_bottom", 0.3)
            ext = p.get("handle_ext", 0.035)
            a, b = ra(z1), ra(z2)
            path = bezier([a, 0, z1], [a + 1.4 * ext, 0, z1 + 0.25 * ext], [b + 1.4 * ext, 0, z2 - 0.1 * ext], [b, 0, z2], 40)
            loop = sweep(path, superellipse(hr, hr * p.get("handle_flat", 1.0), 3, 16), hl, up=[0, 1, 0])
            if kind == "back_loop":
                solids.append(place(loop, rot("z", 180)))
            else:
                solids.append(loop)
            if kind == "two_loops":
                solids.append(place(loop, rot("z", 180)))
        elif kind == "rod":
            zh = h * p.get("handle_z", 0.7)
            L, rise = p["handle_len"], np.radians(p.get("handle_rise", 10.0))
            a = ra(zh)
            end = [a + L * np.cos(rise), 0, zh + L * np.sin(rise)]
            w, t = p.get("handle_w", 0.012), p.get("handle_t", 0.008)
            path = np.linspace([a, 0, zh], end, 12)
            sc = np.c_[np.linspace(0.8, 1.0, 12), np.ones(12)]
            solids.append(sweep(path, superellipse(w, t, 3, 20), hl, scale=sc, up=[0, 0, 1]))
        elif kind in ("two_tabs", "tab"):
            zt = h - band * 0.6
            for sgn in (1, -1) if kind == "two_tabs" else (1,):
                a = ra(zt)
                L = p.get("tab_len", 0.03)
                tab = rounded_bar([sgn * a, 0, zt], [sgn * (a + L), 0, zt], p.get("tab_w", 0.03), 0.005, hl)
                solids.append(tab)
        elif kind == "arc":  # basket handle over the top
            a = ra(h - band)
            H = p.get("arc_height", 0.8 * R)
            th = np.linspace(0, np.pi, 40)
            path = np.c_[-a * np.cos(th), np.zeros_like(th), h - band + H * np.sin(th)]
            solids.append(sweep(path, superellipse(hr * 1.6, hr, 3, 16), hl, up=[0, 1, 0]))
    spout = p.get("spout", "none")
    if spout == "lip":
        sp = P("spout", "opening")
        L, w = p.get("spout_len", 0.02), p.get("spout_w", 0.03)
        a = ra(h)
        outline = [[-a + wall, -w], [-a - L * 0.3, -w * 0.6], [-a - L, 0.0], [-a - L * 0.3, w * 0.6], [-a + wall, w]]
        lip = slab(outline, 0.003, sp, z=h - 0.004)
        solids.append(warp(lip, lambda v: v + np.c_[0 * v[:, :2], 0.25 * np.maximum(-v[:, 0] - a, 0)]))
    elif spout == "tube":
        sp = P("spout", "opening")
        z0 = h * 0.25
        a = ra(z0) - 0.002
        L, ang = p.get("spout_len", 0.2), np.radians(p.get("spout_angle", 40))
        path = np.linspace([-a, 0, z0], [-a - L * np.cos(ang), 0, z0 + L * np.sin(ang)], 16)
        rs = p.get("spout_r", 0.009)
        sc = np.linspace(1.0, 0.6, 16)
        solids.append(sweep(path, circle(rs, 16), sp, scale=sc, up=[0, 1, 0]))
        tip = path[-1]
        solids.append(place(lathe([[0, 0], [rs * 0.6, 0], [rs * 1.8, 0.02], [rs * 1.8, 0.026], [0, 0.026]], [sp] * 4, 24),
                            rot("y", -90 + np.degrees(ang)), t=tip - 0.005 * np.array([-np.cos(ang), 0, np.sin(ang)])))
    if p.get("foot_ring"):
        rf = float(_outer_radius(p, 0.0))
        solids.append(lathe([[rf * 0.7, 0.0], [rf * 1.02, 0.0], [rf * 1.02, 0.008], [rf * 0.7, 0.008]], [body] * 4, 48, ring=True))
    if p.get("cone"):  # citrus reamer: ridged cone in the middle (working)
        cn = P("cone", "working")
        rc, hc = p["cone_r"], p["cone_h"]
        prof = [[0, bottom - 0.001], [rc, bottom - 0.001], [rc * 0.5, bottom + hc * 0.55], [0, bottom + hc]]
        cone = lathe(prof, [cn] * 3, 48)

        def ridges(v):
            th = np.arctan2(v[:, 1], v[:, 0])
            f = 1 + 0.12 * np.cos(12 * th) * np.clip((v[:, 2] - bottom) / hc, 0, 1) ** 0.5
            return np.c_[v[:, 0] * f, v[:, 1] * f, v[:, 2]]

        solids.append(warp(cone, ridges))
    return solids, P.items


# -- long-handled tools with a working head, bladed tools ---------------------------------------
def _handle(P, p, x0=0.0, z0=None, name="handle"):
    """A rounded handle along -x from ``x0``; returns the solid and the handle's centre height."""
    hl, hw, ht = p["handle_len"], p["handle_w"], p.get("handle_t", p["handle_w"])
    z0 = ht if z0 is None else z0
    lab = P(name, "handle")
    n = 16
    x = np.linspace(x0 - hl, x0, n)
    taper = p.get("handle_taper", 0.85)
    u = (x - x[0]) / hl
    sc = taper + (1 - taper) * np.sin(np.pi * np.clip(u * 0.9 + 0.1, 0, 1)) if p.get("handle_bulge") else 1.0 - (1 - taper) * u
    sc = np.maximum(sc, 0.3)
    end = np.linspace(1, 1, n)
    end[0] = 0.75  # rounded butt
    path = np.c_[x, np.zeros(n), np.full(n, z0)]
    shape = superellipse(hw, ht, p.get("handle_p", 2.6), 24)
    return sweep(path, shape, lab, scale=np.c_[sc * end, sc * end], up=[0, 0, 1]), z0


def tool(p, rng):
    """Handle along -x, optional neck, and a working head at +x (kind ``p["head"]``)."""
    P = Parts()
    head = p["head"]
    hw, ht = p["handle_w"], p.get("handle_t", p["handle_w"])
    solids = []
    if head in ("spoon", "ladle", "skimmer", "scoop"):
        a, d = p["bowl_r"], p["bowl_depth"]
        wall = p.get("bowl_wall", 0.002)
        name = p.get("head_name", "bowl")
        lab = P(name, "working")
        bowl = shell(a, d, wall, lab, lab, lab, flat=p.get("bowl_flat", 0.3))
        el = p.get("bowl_elong", 1.0)
        solids.append(place(bowl, t=[a * el - wall, 0, 0], scale=[el, 1, 1]))
        # neck from the bowl rim, rising, then the handle going back down towards the table
        nl = p.get("neck_len", 0.05)
        rise = np.radians(p.get("handle_rise", 15.0))
        neck_lab = P("neck", "body") if p.get("neck_part", True) else P(p.get("handle_name", "handle"), "handle")
        p0 = np.array([0.002, 0.0, d - wall])
        hlen = p["handle_len"]
        p1 = p0 + nl * np.array([-np.cos(rise), 0, np.sin(rise) + p.get("neck_lift", 0.0)])
        hook = p.get("hook", 0.0)
        slope = np.radians(p.get("handle_slope", -3.0))
        pts = p1 + np.linspace(0, 1, 10)[1:, None] * hlen * np.array([-np.cos(slope), 0, np.sin(slope)])
        full = np.concatenate([[p0], smooth_path(np.array([p0, p1, pts[-1]]), 30, 2)[1:]])
        if hook:  # ladle: hooked end
            full = np.concatenate([full, full[-1] + hook * np.array([[-0.5, 0, -0.2], [-0.9, 0, -0.7], [-1.0, 0, -1.3]])])
            full = smooth_path(full, 40, 2)
        m = len(full)
        s = np.r_[0, np.cumsum(np.linalg.norm(np.diff(full, axis=0), axis=1))]
        u = s / s[-1]
        neck_frac = nl / s[-1]
        seg_u = 0.5 * (u[1:] + u[:-1])
        hlab = P(p.get("handle_name", "handle"), "handle")
        labs = np.where(seg_u < neck_frac, neck_lab, hlab)
        w = np.interp(u, [0, neck_frac, min(neck_frac + 0.15, 0.95), 1], [0.35, 0.45, 1.0, 0.9])
        sc = np.c_[w * hw, w * ht]
        solids.append(sweep(full, superellipse(1, 1, p.get("handle_p", 2.6), 20), labs, scale=sc, up=[0, 1, 0]))
        return solids, P.items
    # Straight tools: handle along -x at height z0, head from x = 0.
    neck_len = p.get("neck_len", 0.0)
    h_solid, z0 = _handle(P, p, x0=-neck_len, z0=p.get("handle_z"), name=p.get("handle_name", "handle"))
    solids.append(h_solid)
    if neck_len > 0:
        nlab = P(p.get("neck_name", "neck"), "body")
        nr = p.get("neck_r", 0.004)
        drop = p.get("neck_drop", 0.0)
        path = smooth_path([[-neck_len - 0.01, 0, z0], [-neck_len * 0.4, 0, z0 - drop * 0.2], [0.005, 0, z0 - drop]], 16, 2)
        solids.append(sweep(path, superellipse(nr * p.get("neck_flat", 1.0), nr, 2.5, 16), nlab, up=[0, 1, 0]))
        z0 = z0 - drop
    solids += _head(P, p, z0, rng)
    return solids, P.items


def _blade_outline(shape: str, L: float, W: float, n: int = 40) -> np.ndarray:
    """Blade outlines in xy from x = 0 (the handle end) to x = L, ``W`` wide (ccw)."""
    t = np.linspace(0, 1, n)
    if shape == "knife":  # straight spine on +y, curved edge rising to the tip
        edge = np.c_[L * t, -W / 2 + W * 0.9 * t**3]
        spine = np.c_[L * t[::-1], np.full(n, W / 2) - W * 0.1 * t[::-1] ** 4]
        return np.concatenate([edge, spine[1:-1]])
    if shape == "rect":  # turner / scraper: slight flare, rounded front corners
        yy = W / 2 * (0.8 + 0.2 * t)
        right = np.c_[L * t * 0.92, -yy]
        a = np.linspace(-np.pi / 2, np.pi / 2, 12)
        front = np.c_[L * 0.92 + 0.08 * L * np.cos(a), W / 2 * np.sin(a)]
        return np.concatenate([right, front[1:-1], right[::-1] * [1, -1]])
    if shape == "round":  # spatula: rounded tip
        a = np.linspace(-np.pi / 2, np.pi / 2, 20)
        side = np.c_[(L - W / 2) * t[:20], np.full(20, -W / 2)]
        front = np.c_[L - W / 2 + W / 2 * np.cos(a), W / 2 * np.sin(a)]
        return np.concatenate([side, front[1:-1], side[::-1] * [1, -1]])
    if shape == "tri":  # pie server: narrow at the handle, wide then pointed
        right = np.c_[L * t, -W / 2 * np.minimum(1, 0.35 + 1.6 * t) * (1 - np.maximum(t - 0.6, 0) * 2.4)]
        return np.concatenate([right[:-1], [[L, 0.0]], right[::-1][1:-1] * [1, -1]])
    if shape == "point":  # trowel: leaf shape
        y = W / 2 * np.sin(np.pi * np.clip(t * 0.9 + 0.1, 0, 1)) ** 0.7 * (1 - t**3)
        right = np.c_[L * t, -np.maximum(y, 0.004)]
        return np.concatenate([right[:-1], [[L, 0.0]], right[::-1][1:-1] * [1, -1]])
    raise ValueError(shape)


def _head(P, p, z0, rng):
    head = p["head"]
    hw, ht = p["handle_w"], p.get("handle_t", p["handle_w"])
    out = []
    if head == "blade":
        lab = P(p.get("head_name", "blade"), "working")
        L, W, t = p["blade_len"], p["blade_w"], p["blade_t"]
        o = _blade_outline(p.get("blade_shape", "knife"), L, W)
        o[:, 0] -= 0.01  # into the handle / neck
        # thinner towards the cutting edge (lower y for knives, the front for turners)
        ht_v = t / 2 * (0.35 + 0.65 * np.clip((o[:, 1] + W / 2) / W * 1.5, 0, 1)) if p.get("blade_shape") == "knife" else np.full(len(o), t / 2)
        bz = p.get("blade_z", z0)
        blade = slab(o, ht_v, lab, centre=[L * 0.4, W * 0.1 if p.get("blade_shape") == "knife" else 0.0], z=bz)
        if p.get("blade_curl"):  # trowel: a trough across the blade
            k = p["blade_curl"]
            blade = warp(blade, lambda v: v + np.c_[0 * v[:, :2], k * v[:, 1] ** 2])
        if p.get("bolster"):
            out.append(rounded_bar([-0.012, 0, z0], [0.004, 0, z0], hw * 0.8, ht * 0.8, P("bolster", "body"), p=3))
        out.append(blade)
    elif head == "peeler":
        fl = P("frame", "body")
        lab = P("blade", "working")
        L, W = p["blade_len"], p["blade_w"]
        for s in (1, -1):
            out.append(rounded_bar([-0.005, s * W / 2, z0], [L, s * W / 2, z0], 0.0025, 0.003, fl, p=2.5, n=6))
        out.append(rounded_bar([L - 0.002, -W / 2, z0], [L + 0.004, W / 2, z0], 0.003, 0.003, fl, p=2.5, up=[0, 0, 1]))
        out.append(slab([[0.004, -W / 2 + 0.002], [L - 0.004, -W / 2 + 0.002], [L - 0.004, W / 2 - 0.006], [0.004, W / 2 - 0.006]], 0.0012, lab, z=z0))
    elif head == "tines":
        lab = P("tines", "working")
        n, L, W = p["n_tines"], p["tine_len"], p["head_w"]
        base = p.get("palm_len", 0.025)
        bt = p.get("tine_t", 0.0025)
        curl = p.get("tine_curl", 0.0)
        palm = slab([[-0.006, -hw * 0.6], [base * 0.6, -W / 2], [base, -W / 2], [base, W / 2], [base * 0.6, W / 2], [-0.006, hw * 0.6]], bt, lab, z=z0)
        out.append(palm)
        tw = p.get("tine_w", W / n * 0.45)
        for k in range(n):
            y = -W / 2 + tw + (W - 2 * tw) * k / max(n - 1, 1)
            x = np.linspace(base - 0.004, base + L, 10)
            path = np.c_[x, np.full(10, y), z0 + curl * ((x - base) / L).clip(0) ** 2]
            sc = np.linspace(1.0, 0.55, 10)
            out.append(sweep(path, superellipse(tw, bt, 2.5, 12), lab, scale=sc, up=[0, 0, 1]))
    elif head == "whisk":
        lab = P("wires", "working")
        L, Rw, n = p["whisk_len"], p["whisk_r"], p["n_wires"]
        r0, wr = hw * 0.55, p.get("wire_r", 0.0013)
        phi = np.linspace(0.02, np.pi - 0.02, 50)
        for k in range(n):
            th = np.pi * k / n + 0.1
            lat = np.cos(phi) * (r0 + (Rw - r0) * np.sin(phi) ** 0.8)
            x = -0.01 + (L + 0.01) * np.sin(phi) ** 0.9
            d = np.array([0, np.cos(th), np.sin(th)])
            off = 0.0015 * (k - n / 2) / n  # keep the loops from meeting at one point
            path = np.stack([x + off, lat * d[1], z0 + lat * d[2]], 1)
            out.append(sweep(path, circle(wr, 8), lab, up=np.cross([1, 0, 0], d) + 1e-9))
    elif head in ("bristle_tuft", "bristle_cyl"):
        lab = P("bristles", "working")
        if head == "bristle_tuft":  # dish brush: a ferrule and a round tuft on the axis
            fer = P("head", "body")
            fr, fl = p["tuft_r"] * 1.05, p.get("ferrule_len", 0.02)
            out.append(place(lathe([[0, 0], [fr, 0], [fr, fl], [0, fl]], [fer] * 3, 32), rot("y", 90), t=[-0.005, 0, z0]))
            tr, tl = p["tuft_r"], p["tuft_len"]
            prof = [[0, 0], [tr * 0.9, 0], [tr, tl * 0.6], [tr * 0.9, tl], [0, tl * 1.02]]
            tuft = place(lathe(prof, [lab] * 4, 32), rot("y", 90), t=[fl - 0.006, 0, z0])
            out.append(warp(tuft, lambda v: v + 0.0006 * np.sin(v * 2400)))
        else:  # bottle brush: long cylinder of bristles around a wire
            wl = P("wire", "body")
            L, rb = p["bristle_len"], p["bristle_r"]
            out.append(rod([-0.01, 0, z0], [p.get("wire_len", 0.03) + L + 0.01, 0, z0], 0.002, wl))
            prof = [[0, 0], [rb * 0.6, 0], [rb, 0.015], [rb, L - 0.01], [rb * 0.5, L], [0, L]]
            b = place(lathe(prof, [lab] * 5, 32), rot("y", 90), t=[p.get("wire_len", 0.03), 0, z0])
            out.append(warp(b, lambda v: v + 0.0012 * np.sin(v * 900)))
    elif head == "paintbrush":
        fer = P("ferrule", "body")
        lab = P("bristles", "working")
        fw, ft, fl = p["brush_w"], p["brush_t"], p.get("ferrule_len", 0.025)
        out.append(rounded_bar([-0.008, 0, z0], [fl, 0, z0], fw / 2, ft / 2, fer, p=4))
        L = p["bristle_len"]
        x = np.linspace(fl - 0.004, fl + L, 10)
        sc = np.c_[np.ones(10), np.linspace(0.95, 0.3, 10)]
        out.append(sweep(np.c_[x, np.zeros(10), np.full(10, z0)], superellipse(fw / 2 * 0.97, ft / 2 * 0.95, 4, 24), lab, scale=sc, up=[0, 0, 1]))
    elif head == "hammer":
        lab = P("head", "working")
        hl_, hr_ = p["head_len"], p["head_r"]
        x = hr_ * 0.8
        path = np.linspace([x, -hl_ * 0.45, z0], [x, hl_ * 0.55, z0], 10)
        sc = np.r_[np.linspace(0.75, 1, 3), np.ones(4), np.linspace(1, 0.7, 3)] if p.get("claw") else np.ones(10)
        shape = superellipse(hr_, hr_ * p.get("head_flat", 1.0), p.get("head_p", 4), 24)
        out.append(sweep(path, shape, lab, scale=sc, up=[0, 0, 1]))
    elif head == "shaft_tip":  # screwdriver
        sl = P("shaft", "body")
        tl = P("tip", "working")
        L, r = p["shaft_len"], p["shaft_r"]
        out.append(rod([-0.01, 0, z0], [L, 0, z0], r, sl))
        out.append(rounded_bar([L - 0.004, 0, z0], [L + 0.012, 0, z0], r * 1.3, r * 0.45, tl, p=4, n=5))
    elif head == "squeegee":
        bl = P("holder", "body")
        lab = P("blade", "working")
        W = p["head_w"]
        out.append(rounded_bar([0.012, -W / 2, z0], [0.012, W / 2, z0], 0.012, 0.01, bl, p=4, up=[0, 0, 1]))
        out.append(rounded_bar([0.028, -W / 2 + 0.003, z0], [0.028, W / 2 - 0.003, z0], 0.009, 0.0025, lab, p=4, up=[0, 0, 1]))
        out.append(rounded_bar([-0.02, 0, z0], [0.015, 0, z0], 0.008, 0.008, bl, p=2))
    elif head == "roller":  # paint roller: wire frame then a roller across
        fl = P("frame", "body")
        lab = P("roller", "working")
        W, rr = p["roller_w"], p["roller_r"]
        xr = p.get("frame_len", 0.06) + rr
        zr = rr
        pts = [[-0.02, 0, z0], [0.03, 0, z0], [0.03, -(W / 2 + 0.015), z0 * 0.5 + zr * 0.5], [xr, -(W / 2 + 0.015), zr], [xr, -(W / 2 - 0.02), zr]]
        out.append(sweep(smooth_path(pts, 40, 3), circle(0.003, 10), fl))
        prof = [[0, 0], [rr, 0], [rr, W], [0, W]]
        out.append(place(lathe(prof, [lab] * 3, 40), rot("x", -90), t=[xr, -W / 2, zr]))
    elif head == "dustpan":
        lab = P("pan", "working")
        lip = P("lip", "opening")
        L, W, wh = p["pan_len"], p["pan_w"], p["wall_h"]
        t = 0.003
        xb = 0.0
        out.append(_box([xb, -W / 2, 0], [xb + L, W / 2, t], lab))
        out.append(_box([xb + L - 0.02, -W / 2, 0.0005], [xb + L + 0.015, W / 2, t * 0.6], lip))
        for s in (1, -1):
            side = slab([[xb, 0], [xb + L * 0.98, 0], [xb + L * 0.98, 0.006], [xb, wh]], 0.0015, lab)
            out.append(place(side, rot("x", 90), t=[0, s * (W / 2 - 0.0015), 0]))
        out.append(_box([xb - t, -W / 2, 0], [xb + t, W / 2, wh], lab))
        out.append(_box([xb - t, -W / 2, wh - 0.004], [xb + 0.02, W / 2, wh], lab))
    elif head == "claw":  # back scratcher: a small cupped hand of short curled fingers
        lab = P("claw", "working")
        W, n = p["head_w"], 5
        out.append(slab([[-0.006, -0.006], [0.02, -W / 2], [0.03, -W / 2], [0.03, W / 2], [0.02, W / 2], [-0.006, 0.006]], 0.003, lab, z=z0))
        for k in range(n):
            y = -W / 2 + 0.004 + (W - 0.008) * k / (n - 1)
            path = smooth_path([[0.025, y, z0], [0.04, y, z0 + 0.002], [0.048, y, z0 + 0.012]], 12, 2)
            out.append(sweep(path, superellipse(0.0035, 0.0025, 2.5, 12), lab, up=None))
    elif head == "bulb_tube":  # baster: the handle is the bulb; a long tube with a tip
        tb = P("tube", "body")
        tip = P("tip", "opening")
        L, r = p["tube_len"], p["tube_r"]
        prof = [[0, 0], [r, 0], [r, L * 0.85], [r * 0.45, L], [0, L]]
        out.append(place(lathe(prof, [tb, tb, tip, tip], 32), rot("y", 90), t=[-0.01, 0, z0]))
    else:
        raise ValueError(f"unknown head {head!r}")
    return out


def masher(p, rng):
    """Potato masher standing on its head: plate or zigzag wire, two shank rods, a vertical handle."""
    P = Parts()
    lab = P("head", "working")
    W, H = p["head_w"], p["shank_h"]
    solids = []
    if p.get("style", "plate") == "plate":
        o = superellipse(W / 2, W * 0.36, 3, 32)
        solids.append(slab(o, 0.003, lab, z=0.003))
    else:
        n, Lh, wr = 4, W * 0.33, 0.0028  # serpentine: straight runs joined by half circles (separate solids)
        sp = W / (n - 1)
        for k in range(n):
            x = -W / 2 + k * sp
            solids.append(rounded_bar([x, -Lh - 0.001, 0.003], [x, Lh + 0.001, 0.003], wr, wr, lab, p=2.0, n=4))
            if k < n - 1:
                yc = Lh if k % 2 == 0 else -Lh
                t = np.linspace(np.pi, 0, 16)
                arc = np.c_[x + sp / 2 + sp / 2 * np.cos(t), yc + np.sign(yc) * sp / 2 * np.sin(t), np.full(16, 0.003)]
                solids.append(sweep(arc, circle(wr, 10), lab, up=[0, 0, 1]))
    sh = P("shank", "body")
    for s in (1, -1):
        solids.append(sweep(smooth_path([[s * W * 0.35, 0, 0.004], [s * W * 0.3, 0, H * 0.5], [s * 0.008, 0, H + 0.005]], 20, 2), circle(0.003, 10), sh))
    hl = P("handle", "handle")
    L, r = p["handle_len"], p["handle_r"]
    prof = [[0, 0], [r * 0.8, 0], [r, 0.02], [r, L - 0.01], [r * 0.7, L], [0, L]]
    solids.append(place(lathe(prof, [hl] * 5, 32), t=[0, 0, H]))
    return solids, P.items


def spray_gun(p, rng):
    """Hose nozzle: a pistol grip (handle), a barrel (body), a tip (opening), a trigger."""
    P = Parts()
    grip, barrel, tip = P("grip", "handle"), P("barrel", "body"), P("tip", "opening")
    L, r = p["barrel_len"], p["barrel_r"]
    gl = p["grip_len"]
    zb = r
    prof = [[0, 0], [r, 0], [r, L * 0.8], [r * 0.7, L], [0, L]]
    s = [place(lathe(prof, [barrel] * 4, 32), rot("y", 90), t=[0, 0, zb])]
    s.append(place(lathe([[0, 0], [r * 0.7, 0], [r * 0.55, 0.03], [0, 0.03]], [tip] * 3, 32), rot("y", 90), t=[L - 0.002, 0, zb]))
    ang = np.radians(p.get("grip_angle", 110))
    start = np.array([0.015, 0, zb])
    end = start + gl * np.array([np.cos(ang), 0, 0]) + np.array([0, 0, 0])
    # lying on its side: the grip goes along -x and down in y
    end = start + gl * np.array([np.cos(ang), -np.sin(ang), 0])
    s.append(rounded_bar(start, end, p["grip_w"], p["grip_w"] * 0.8, grip, p=3, up=[0, 0, 1]))
    trig = P("trigger", "body")
    s.append(rounded_bar(start + [0.03, -0.01, 0], start + [0.03 + 0.5 * gl * np.cos(ang), -0.01 - 0.6 * gl * np.sin(ang), 0], 0.006, 0.005, trig, p=3, up=[0, 0, 1]))
    return s, P.items


# -- two-limbed tools ---------------------------------------------------------------------------
def limbs(p, rng):
    """Two limbs on a pivot: tongs, scissors, spring clamp, garlic press, squeezer, can opener,
    hair straightener. Limbs lie in the xy plane (on their side), handles at -x."""
    P = Parts()
    style = p["style"]
    solids = []
    if style == "tongs":
        L, spread, w, t = p["length"], p["spread"], p["limb_w"], p["limb_t"]
        hinge, hl, gl = P("hinge", "body"), P("handles", "handle"), P("grips", "working")
        grip_frac = p.get("grip_frac", 0.3)
        for s in (1, -1):
            x = np.linspace(0, L, 24)
            y = s * (0.008 + spread / 2 * (x / L) ** 0.8)
            path = np.c_[x, y, np.full(24, w)]
            seg_x = 0.5 * (x[1:] + x[:-1])
            labs = np.where(seg_x > L * (1 - grip_frac), gl, hl)
            sc = np.c_[np.ones(24), np.where(x > L * (1 - grip_frac), 1.25, 1.0)]
            solids.append(sweep(path, superellipse(t / 2, w, 4, 20), labs, scale=sc, up=[0, 0, 1]))
            # scalloped pad at the tip, turned inwards
            pad = rounded_bar([L - 0.035, s * (0.008 + spread / 2) - s * 0.004, w], [L + 0.004, s * (0.008 + spread / 2) - s * 0.006, w], 0.004, w * 1.2, gl, p=3)
            solids.append(pad)
        solids.append(place(lathe([[0, 0], [0.012, 0], [0.012, 2 * w + 0.002], [0, 2 * w + 0.002]], [hinge] * 3, 32), t=[0.004, 0, -0.001]))
    elif style == "scissors":
        bl, hl, pv = P("blades", "working"), P("handles", "handle"), P("pivot", "body")
        L, W, ang = p["blade_len"], p["blade_w"], p.get("open_deg", 12)
        for k, s in enumerate((1, -1)):
            z = 0.0016 + k * 0.0032
            o = np.array([[-0.012, -W / 2], [L * 0.6, -W / 2], [L, -W * 0.05], [L, W * 0.05], [L * 0.5, W / 2], [-0.012, W / 2]])
            blade = place(slab(o, 0.0015, bl, z=z), rot("z", s * ang / 2))
            solids.append(blade)
            # finger loop behind the pivot
            lr = p["loop_r"] * (1.0 if k == 0 else 1.25)
            c = np.array([-p["shank_len"] - lr, 0, 0])
            a = np.linspace(0, 2 * np.pi, 36, endpoint=False)
            loop = np.c_[c[0] + lr * 1.3 * np.cos(a), lr * np.sin(a), np.full(36, 0.0045)]
            R = rot("z", s * ang / 2 + s * 4)
            solids.append(place(sweep(loop, superellipse(0.0035, 0.0045, 3, 12), hl, closed=True, up=[0, 0, 1]), R))
            shank = rounded_bar([-0.014, 0, 0.0045], [c[0] + lr * 1.2, s * 0.0, 0.0045], 0.005, 0.0042, hl, p=3)
            solids.append(place(shank, R))
        solids.append(place(lathe([[0, 0], [0.005, 0], [0.005, 0.009], [0, 0.009]], [pv] * 3, 20), t=[0, 0, -0.0001]))
    elif style == "straightener":  # hinge at x = 0, arms along +x, heated plates at the far half
        hn, hl, pl = P("hinge", "body"), P("arms", "handle"), P("plates", "working")
        L, w, t = p["length"], p["arm_h"], p["arm_t"]
        frac = p.get("plate_frac", 0.5)
        for s in (1, -1):
            y0, y1 = s * (t + 0.002), s * (t + 0.002 + p.get("gap", 0.006))
            solids.append(rounded_bar([0.0, y0, w], [L * (1 - frac) + 0.005, (y0 + y1) / 2, w], t, w, hl, p=4))
            solids.append(rounded_bar([L * (1 - frac), (y0 + y1) / 2, w], [L, y1, w], t, w, pl, p=4))
        solids.append(place(lathe([[0, 0], [t * 2.2, 0], [t * 2.2, 2 * w], [0, 2 * w]], [hn] * 3, 24), t=[0.0, 0, 0.0]))
        cord = P("cord", "body")
        solids.append(sweep(smooth_path([[0, 0, w], [-0.04, 0.0, 0.004], [-0.08, 0.02, 0.003]], 20, 2), circle(0.003, 10), cord))
    else:  # pliers-like: pivot at the origin, handles diverge along -x, head at +x
        hl, pv = P("handles", "handle"), P("pivot", "body")
        L, w, th = p["handle_len"], p["handle_w"], p["handle_t"]
        ang = p.get("open_deg", 12)
        zc = th
        for s in (1, -1):
            path = smooth_path([[0.01, s * 0.004, zc], [-L * 0.3, s * 0.012, zc], [-L, s * (0.012 + L * np.tan(np.radians(ang / 2))), zc]], 16, 2)
            solids.append(sweep(path, superellipse(w / 2, th, 3, 20), hl, up=[0, 0, 1]))
        solids.append(place(lathe([[0, 0], [0.009, 0], [0.009, 2 * th + 0.004], [0, 2 * th + 0.004]], [pv] * 3, 24), t=[0, 0, -0.001]))
        if style == "clamp":
            jl = P("jaws", "working")
            J = p["jaw_len"]
            for s in (1, -1):
                solids.append(rounded_bar([0.0, s * 0.006, zc], [J, s * 0.003, zc], 0.004, th * 1.1, jl, p=3))
                solids.append(rounded_bar([J - 0.012, s * 0.002, zc], [J, s * 0.002, zc], 0.003, th * 1.4, jl, p=3))
            sp = P("spring", "body")
            a = np.linspace(0, 2 * np.pi * 3, 60)
            coil = np.c_[-0.004 + 0.008 * a / a[-1], 0.012 * np.cos(a), zc + 0.012 * np.sin(a)]
            solids.append(sweep(coil, circle(0.0012, 8), sp))
        elif style == "press":
            cl = P("chamber", "working")
            C = p["chamber_len"]
            solids.append(_box([-C - 0.01, -0.018, 0], [-0.01, 0.018, zc * 2 + 0.01], cl))
        elif style == "squeezer":
            cl = P("cups", "working")
            r = p["cup_r"]
            cup = shell(r, r * 0.8, 0.0025, cl, cl, cl, flat=0.2, segments=32)
            solids.append(place(cup, rot("x", 90), t=[-r - 0.01, -0.004, zc + 0.0]))
            solids.append(place(cup, rot("x", -90), t=[-r - 0.01, 0.004, zc]))
        elif style == "can_opener":
            hd, wl, kl = P("head", "body"), P("wheel", "working"), P("key", "body")
            solids.append(_box([-0.005, -0.015, 0], [0.04, 0.015, 2 * th], hd))
            solids.append(place(lathe([[0, 0], [0.011, 0], [0.011, 0.003], [0, 0.003]], [wl] * 3, 32), rot("x", 90), t=[0.028, -0.015, 0.011]))
            solids.append(rod([0.02, 0, 2 * th - 0.002], [0.02, 0, 2 * th + 0.018], 0.004, kl))
            solids.append(rounded_bar([0.02, -0.03, 2 * th + 0.018], [0.02, 0.03, 2 * th + 0.018], 0.008, 0.004, kl, p=3, up=[1, 0, 0]))
        else:
            raise ValueError(f"unknown limbs style {style!r}")
    return solids, P.items


# -- bottles and sprayers -----------------------------------------------------------------------
def bottle(p, rng):
    """Closed bottle of revolution: body, shoulder/neck, mouth or cap; sprayer head, keg tap."""
    P = Parts()
    style = p.get("style", "bottle")
    R, H = p["radius"], p["height"]
    solids = []
    if style == "keg":
        body, rim, tap = P("body", "body"), P("rim", "handle"), P("tap", "opening")
        z = np.linspace(0, H, 16)
        r = R * (0.85 + 0.15 * np.sin(np.pi * z / H))
        prof = np.concatenate([[[0, 0]], np.c_[r, z], [[0, H]]])
        solids.append(lathe(prof, [body] * (len(prof) - 1), 48))
        for zz in (0.0, H - 0.025):
            solids.append(lathe([[R * 0.8, zz], [R * 0.88, zz], [R * 0.88, zz + 0.025], [R * 0.8, zz + 0.025]], [rim] * 4, 48, ring=True))
        solids.append(rounded_bar([R * 0.8, 0, H * 0.15], [R + 0.035, 0, H * 0.15], 0.008, 0.008, tap, p=2))
        solids.append(rounded_bar([R + 0.03, 0, H * 0.15 - 0.02], [R + 0.03, 0, H * 0.15 + 0.03], 0.006, 0.006, tap, p=2))
        return solids, P.items
    body = P("body", "handle" if style == "mill" else "body")
    neck_r, neck_h, shoulder = p.get("neck_r", R * 0.35), p.get("neck_h", 0.0), p.get("shoulder", 0.03)
    zb = H - neck_h - shoulder
    prof = [[0, 0], [R * 0.95, 0], [R, 0.006]]
    if style == "mill":
        z = np.linspace(0.006, zb, 12)
        w = 1 - p.get("waist", 0.2) * np.sin(np.pi * (z / zb)) ** 2
        prof += list(np.c_[R * w, z][1:])
    else:
        prof += [[R, zb]]
    t = np.linspace(0, 1, 6)[1:]
    prof += list(np.c_[neck_r + (R - neck_r) * np.cos(t * np.pi / 2) ** 1.5, zb + shoulder * t])
    if neck_h > 0:
        prof += [[neck_r, zb + shoulder + neck_h]]
    n_body = len(prof) - 1
    labs = [body] * n_body
    if neck_h > 0 and style == "bottle":
        neck = P("neck", "handle")
        labs = [body] * (n_body - 1) + [neck]
    prof += [[0, prof[-1][1]]]
    labs += [labs[-1]]
    solids.append(lathe(prof, labs, 48))
    ztop = prof[-1][1]
    if style == "bottle":
        cap = P("mouth", "opening")
        ch = p.get("cap_h", 0.015)
        solids.append(lathe([[0, ztop - 0.004], [neck_r * 1.15, ztop - 0.004], [neck_r * 1.15, ztop + ch], [0, ztop + ch]], [cap] * 3, 32))
    elif style in ("atomizer", "aerosol"):
        col = P("collar", "body")
        head = P("sprayer", "working")
        noz = P("nozzle", "opening")
        cr, chh = neck_r * 1.25, p.get("cap_h", 0.012)
        solids.append(lathe([[0, ztop - 0.003], [cr, ztop - 0.003], [cr, ztop + chh], [0, ztop + chh]], [col] * 3, 32))
        hr, hh = p.get("head_r", neck_r * 0.9), p.get("head_h", 0.018)
        solids.append(lathe([[0, ztop + chh - 0.002], [hr, ztop + chh - 0.002], [hr, ztop + chh + hh * 0.8], [hr * 0.7, ztop + chh + hh], [0, ztop + chh + hh]], [head] * 4, 32))
        zn = ztop + chh + hh * 0.55
        solids.append(rod([hr * 0.5, 0, zn], [hr + p.get("nozzle_len", 0.006), 0, zn], 0.0025, noz))
        if p.get("trigger"):  # trigger sprayer: a long nozzle arm and a trigger below it
            solids.append(rounded_bar([0, 0, zn], [hr + 0.035, 0, zn], 0.009, 0.007, head, p=3))
            solids.append(rounded_bar([hr + 0.01, 0, zn - 0.005], [hr + 0.018, 0, zn - 0.04], 0.006, 0.003, head, p=3, up=[1, 0, 0]))
    elif style == "shaker":
        cap = P("cap", "opening")
        ch = p.get("cap_h", 0.02)
        t = np.linspace(0, 1, 6)
        cp = [[0, ztop - 0.004], [neck_r * 1.12, ztop - 0.004]] + list(np.c_[neck_r * 1.12 * np.cos(t * np.pi / 2) ** 0.6, ztop + ch * np.sin(t * np.pi / 2)][:-1]) + [[0, ztop + ch]]
        cap_s = lathe(cp, [cap] * (len(cp) - 1), 32)
        solids.append(warp(cap_s, lambda v: v - np.c_[0 * v[:, :2], 0.0004 * (np.cos(v[:, 0] * 900) * np.cos(v[:, 1] * 900) > 0.7) * (v[:, 2] > ztop)]))
    elif style == "mill":
        crown, base = P("crown", "working"), P("base", "opening")
        ch = p.get("cap_h", 0.03)
        solids.append(lathe([[0, ztop - 0.004], [neck_r * 1.1, ztop - 0.004], [neck_r * 1.1, ztop + ch * 0.6], [neck_r * 0.4, ztop + ch * 0.9], [neck_r * 0.4, ztop + ch], [0, ztop + ch]], [crown] * 5, 32))
        solids.append(lathe([[R * 0.55, -0.0], [R * 1.02, 0.0], [R * 1.02, 0.012], [R * 0.55, 0.012]], [base] * 4, 48, ring=True))
    return solids, P.items


# -- flat or soft objects -----------------------------------------------------------------------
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
    return _outward(np.concatenate([vt, vb]), np.array(tris, int), np.array(labs, int))


def flat(p, rng):
    """Book, sponge, dust cloth, coat hanger, charger, remote control, flashlight, cookie cutter."""
    P = Parts()
    style = p["style"]
    s = []
    if style == "book":
        cover, pages, spine = P("cover", "body"), P("pages", "opening"), P("spine", "handle")
        L, W, T, c = p["length"], p["width"], p["thick"], 0.0025
        s.append(_box([-L / 2, -W / 2, 0], [L / 2, W / 2, c], cover))
        s.append(_box([-L / 2, -W / 2, T - c], [L / 2, W / 2, T], cover))
        s.append(_box([-L / 2 + 0.002, -W / 2 + 0.004, c * 0.5], [L / 2 - 0.003, W / 2 - 0.003, T - c * 0.5], pages))
        path = np.linspace([-L / 2, -W / 2 + 0.006, T / 2], [L / 2, -W / 2 + 0.006, T / 2], 6)
        s.append(sweep(path, superellipse(0.0075, T / 2, 2.2, 24), spine, up=[0, 0, 1]))
    elif style == "sponge":
        foam, pad = P("sponge", "handle"), P("scourer", "working")
        L, W, T, tp = p["length"], p["width"], p["thick"], p.get("pad_t", 0.006)
        wob = lambda v: v + 0.0006 * np.sin(v * 700) * (v[:, 2:3] > 0.001)  # noqa: E731
        s.append(warp(_box([-L / 2, -W / 2, 0], [L / 2, W / 2, T], foam), wob))
        s.append(_box([-L / 2 + 0.0005, -W / 2 + 0.0005, T - 0.001], [L / 2 - 0.0005, W / 2 - 0.0005, T + tp], pad))
    elif style == "cloth":
        gathered, flat_ = P("gathered", "handle"), P("cloth", "working")
        L, W, T = p["length"], p["width"], p["thick"]
        k1, k2, ph = rng.uniform(20, 40), rng.uniform(15, 35), rng.uniform(0, 6)
        gx = p.get("gather", 0.35)

        def top(X, Y):
            u = (X + L / 2) / L
            hump = p.get("hump", 0.03) * np.exp(-((u - 0.12) / 0.14) ** 2)
            return T + hump + 0.003 * (1 + np.sin(k1 * X + ph) * np.cos(k2 * Y)) + 0.004 * np.exp(-((u - 0.12) / 0.14) ** 2) * np.sin(60 * Y) ** 2

        s.append(heightfield(L, W, top, lambda x, y: gathered if (x + L / 2) / L < gx else flat_, nx=32, ny=24))
    elif style == "hanger":
        hook, frame = P("hook", "handle"), P("frame", "working")
        W, H, r = p["width"], p["height"], p["wire_r"]
        tri = np.array([[-W / 2, 0, 0], [0, H, 0], [W / 2, 0, 0]])
        loop = smooth_path(tri, 90, 4, closed=True) + [0, 0, r * 1.4]
        sec = superellipse(r * p.get("flatness", 1.0), r, 2.5, 12)
        s.append(sweep(loop, sec, frame, closed=True, up=[0, 0, 1]))
        hr = p.get("hook_r", 0.02)
        th = np.linspace(np.pi, -np.pi * 0.6, 40)
        stem = np.linspace([0, H - 0.01, 0], [0, H + 0.03, 0], 6)[:-1]
        arc = np.c_[hr + hr * np.cos(th), H + 0.03 + hr * np.sin(th), np.zeros(40)]
        hookp = smooth_path(np.concatenate([stem, arc]), 50, 1) + [0, 0, r * 1.4]
        s.append(sweep(hookp, circle(r * 0.9, 12), hook, up=[0, 0, 1]))
    elif style == "charger":
        case, prong = P("case", "body"), P("prongs", "working")
        L, W, T = p["length"], p["width"], p["thick"]
        s.append(rounded_bar([-L / 2, 0, T / 2], [L / 2, 0, T / 2], W / 2, T / 2, case, p=5))
        for y in (-0.006, 0.006):
            s.append(_box([L / 2 - 0.002, y - 0.0008, T / 2 - 0.003], [L / 2 + 0.018, y + 0.0008, T / 2 + 0.003], prong))
        if p.get("cord"):
            cord = P("cord", "handle")
            path = smooth_path([[-L / 2 + 0.002, 0, T / 2], [-L / 2 - 0.04, 0.01, 0.003], [-L / 2 - 0.09, -0.03, 0.003], [-L / 2 - 0.12, 0.02, 0.003]], 40, 2)
            s.append(sweep(path, circle(0.0025, 10), cord))
    elif style == "remote":
        case, buttons = P("case", "handle"), P("buttons", "working")
        L, W, T = p["length"], p["width"], p["thick"]
        s.append(rounded_bar([-L / 2, 0, T / 2], [L / 2, 0, T / 2], W / 2, T / 2, case, p=5))
        nb = p.get("rows", 6)
        for i in range(nb):
            for j in (-1, 0, 1):
                x = L / 2 - 0.025 - i * (L * 0.6 / nb)
                s.append(place(lathe([[0, 0], [0.0045, 0], [0.004, 0.003], [0, 0.003]], [buttons] * 3, 12), t=[x, j * W * 0.27, T - 0.001]))
    elif style == "flashlight":
        barrel, head, tail = P("barrel", "handle"), P("head", "working"), P("tail", "body")
        L, r, hr = p["length"], p["radius"], p["head_r"]
        hl = p.get("head_len", 0.04)
        prof = [[0, 0], [r * 0.95, 0], [r, 0.01], [r, L - hl], [hr, L - hl * 0.4], [hr, L], [0, L]]
        labs = [tail, tail, barrel, head, head, head]
        fl = place(lathe(prof, labs, 40), rot("y", 90), t=[-L / 2, 0, hr])
        s.append(fl)
        s.append(rounded_bar([-L * 0.05, 0, hr + r - 0.002], [L * 0.05, 0, hr + r - 0.002], 0.005, 0.004, tail, p=3))
    elif style == "cookie_cutter":
        edge, rim = P("edge", "working"), P("rim", "handle")
        R, H, shape = p["radius"], p["height"], p.get("shape", "star")
        a = np.linspace(0, 2 * np.pi, 120, endpoint=False)
        if shape == "star":
            rr = R * (0.8 + 0.2 * np.cos(5 * a))
        elif shape == "oval":
            rr = R / np.sqrt((np.cos(a) / 1.0) ** 2 + (np.sin(a) / 0.65) ** 2)
        elif shape == "flower":
            rr = R * (0.82 + 0.18 * np.cos(6 * a))
        else:
            rr = np.full_like(a, R)
        if rr is not None:
            outline = np.c_[rr * np.cos(a), rr * np.sin(a)]
        path = np.c_[outline, np.full(len(outline), 0.0)]
        wall = p.get("wall", 0.0012)
        s.append(sweep(path + [0, 0, H * 0.5], superellipse(wall, H * 0.5, 6, 12), edge, closed=True, up=[0, 0, 1]))
        s.append(sweep(path + [0, 0, H - 0.002], superellipse(0.0028, 0.0025, 2.5, 12), rim, closed=True, up=[0, 0, 1]))
    else:
        raise ValueError(f"unknown flat style {style!r}")
    return s, P.items


# -- cylinders ----------------------------------------------------------------------------------
def cylinder(p, rng):
    """Rolling pin (with handles or tapered French pin) and a hand roller, lying along x."""
    P = Parts()
    style = p["style"]
    s = []
    if style == "pin":
        barrel, handle = P("barrel", "working"), P("handles", "handle")
        L, R = p["length"], p["radius"]
        prof = [[0, 0], [R * 0.9, 0], [R, 0.006], [R, L - 0.006], [R * 0.9, L], [0, L]]
        s.append(place(lathe(prof, [barrel] * 5, 48), rot("y", 90), t=[-L / 2, 0, R]))
        hl, hr = p["handle_len"], p["handle_r"]
        prof = [[0, 0], [hr * 0.6, 0], [hr, hl * 0.3], [hr, hl * 0.8], [hr * 0.7, hl], [0, hl]]
        hs = lathe(prof, [handle] * 5, 32)
        s.append(place(hs, rot("y", 90), t=[L / 2 - 0.005, 0, R]))
        s.append(place(hs, rot("y", -90), t=[-L / 2 + 0.005, 0, R]))
    elif style == "french":
        barrel, handle = P("barrel", "working"), P("ends", "handle")
        L, R = p["length"], p["radius"]
        z = np.linspace(0, L, 21)
        u = z / L
        r = R * (0.45 + 0.55 * np.sin(np.pi * u) ** 0.5)
        r[0] = r[-1] = R * 0.3
        prof = np.concatenate([[[0, 0]], np.c_[r, z], [[0, L]]])
        mid = 0.5 * (z[1:] + z[:-1]) / L
        labs = [handle] + [handle if (m < 0.18 or m > 0.82) else barrel for m in mid] + [handle]
        s.append(place(lathe(prof, labs, 48), rot("y", 90), t=[-L / 2, 0, R]))
    elif style == "roller":  # lint roller: roller on a frame with a handle
        roller, frame, handle = P("roller", "working"), P("frame", "body"), P("handle", "handle")
        W, R = p["length"], p["radius"]
        s.append(place(lathe([[0, 0], [R, 0], [R, W], [0, W]], [roller] * 3, 48), rot("x", -90), t=[0, -W / 2, R]))
        path = smooth_path([[0, -W / 2 - 0.003, R], [0, -W / 2 - 0.012, R], [-R - 0.02, -W / 2 - 0.012, R], [-R - 0.03, 0, R]], 30, 2)
        s.append(sweep(path, superellipse(0.004, 0.004, 2.5, 12), frame))
        s.append(sweep(path * [1, -1, 1], superellipse(0.004, 0.004, 2.5, 12), frame))
        hl, hr = p["handle_len"], p["handle_r"]
        prof = [[0, 0], [hr * 0.8, 0], [hr, 0.01], [hr, hl - 0.01], [hr * 0.7, hl], [0, hl]]
        s.append(place(lathe(prof, [handle] * 5, 32), rot("y", -90), t=[-R - 0.025, 0, R]))
    else:
        raise ValueError(f"unknown cylinder style {style!r}")
    return s, P.items


def scrub_brush(p, rng):
    """Scrub brush: a block standing on its bristles, or a dish brush (handle and round tuft)."""
    if p.get("style", "block") == "handled":
        return tool({**p, "head": "bristle_tuft"}, rng)
    P = Parts()
    blk, br = P("block", "handle"), P("bristles", "working")
    L, W, T, bh = p["block_len"], p["block_w"], p["block_t"], p["bristle_h"]
    s = [rounded_bar([-L / 2, 0, bh + T / 2], [L / 2, 0, bh + T / 2], W / 2, T / 2, blk, p=p.get("block_p", 4))]
    o = superellipse(L / 2 - 0.006, W / 2 - 0.005, p.get("block_p", 4), 32)
    bristles = slab(o, bh / 2 + 0.002, br, z=bh / 2 + 0.002)
    s.append(warp(bristles, lambda v: v + np.c_[0.0007 * np.sin(v[:, 2:3] * 3000 + v[:, :2] * 900), 0 * v[:, 2:3]]))
    if p.get("grip"):
        gl = P("grip", "handle")
        s.append(rounded_bar([-L * 0.3, 0, bh + T + 0.01], [L * 0.3, 0, bh + T + 0.01], 0.01, 0.012, gl, p=2.5))
    return s, P.items


def grater(p, rng):
    """Box grater: four grating walls leaning in (working), a top frame (body), a handle arc."""
    P = Parts()
    wl, top, hl = P("grating", "working"), P("top", "body"), P("handle", "handle")
    H, A, B, k = p["height"], p["base_x"], p["base_y"], p.get("top_frac", 0.75)
    t = 0.0015
    s = []
    for axis, half, other in (("x", A / 2, B / 2), ("y", B / 2, A / 2)):
        for sg in (1, -1):
            lean = np.degrees(np.arctan((1 - k) * half / H))
            outline = [[-other, 0], [other, 0], [other * k, H], [-other * k, H]]
            w = slab(outline, t, wl)  # in the xy plane: x across, y up
            w = place(w, rot("x", 90))  # now x across, z up, thin along y
            w = place(w, rot("x", (-sg if axis == "x" else sg) * lean))
            if axis == "x":
                w = place(w, rot("z", 90))
                w = place(w, t=[sg * half, 0, 0])
            else:
                w = place(w, t=[0, sg * half, 0])
            s.append(w)
    s.append(_box([-A / 2 * k - 0.004, -B / 2 * k - 0.004, H - 0.008], [A / 2 * k + 0.004, B / 2 * k + 0.004, H], top))
    th = np.linspace(0, np.pi, 30)
    a = A / 2 * k * 0.8
    path = np.c_[-a * np.cos(th), np.zeros(30), H - 0.004 + p.get("handle_h", 0.04) * np.sin(th)]
    s.append(sweep(path, superellipse(0.012, 0.005, 3, 16), hl, up=[0, 1, 0]))
    return s, P.items


BUILDERS = {
    "scrub_brush": scrub_brush,
    "grater": grater,
    "vessel": vessel,
    "tool": tool,
    "masher": masher,
    "spray_gun": spray_gun,
    "limbs": limbs,
    "bottle": bottle,
    "flat": flat,
    "cylinder": cylinder,
}
