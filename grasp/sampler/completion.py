"""Completing a single-view cloud of an object on a table by mirror symmetry (after Bohg et al.,
"Mind the gap - robotic grasping under incomplete observation", ICRA 2011).

One depth camera sees an object's near side; the far side of a knife handle lying on the table,
the back of a cup or the outer face of a bowl's far wall are hidden, so no grasp across them can
be confirmed from the cloud (one jaw would touch nothing seen) and hands may sweep through them.
Most household objects are mirror symmetric about a plane perpendicular to the table. The plane
is searched among vertical planes (orientations every few degrees, offsets across the object)
by what the camera saw: mirrored points that land on observed surfaces support it, mirrored
points that the camera would have seen in front of the observed surface (or of the table)
contradict it. The mirrored points that stay hidden from every camera complete the cloud.

The camera is only known by its centre: observed ranges are binned on a grid of directions from
it (a z-buffer, ``pixel`` metres wide at the object, holes closed by a 3x3 minimum), the table's
range along any ray is computed from the plane.

    added = complete_by_symmetry(points, viewpoints, table_normal, table_offset)   # (M, 3) float
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["complete_by_symmetry", "Completion", "DepthView"]


class DepthView:
    """What one camera at ``centre`` ``(3,)`` saw: observed ranges per direction bin, and the table.

    ``seen``: optional ``(M, 3)``, every return of the capture (the table and anything else too);
    then the table's range along a ray is that of the first return there, and infinite where the
    ray returned nothing (a wall seen at a grazing angle), instead of the plane's."""

    def __init__(self, centre: np.ndarray, points: np.ndarray, up: np.ndarray, table_offset: float,
                 pixel: float = 0.0025, pad: int = 40, close_holes: bool = True, seen: np.ndarray | None = None):
        from scipy.ndimage import minimum_filter

        self.c = np.asarray(centre, float)
        self.up, self.off = up, float(table_offset)
        f = points.mean(0) - self.c
        dist = np.linalg.norm(f)
        self.f = f / dist
        r = np.cross(self.f, up)
        if np.linalg.norm(r) < 1e-6:
            r = np.cross(self.f, np.eye(3)[np.argmin(np.abs(self.f))])
        self.r = r / np.linalg.norm(r)
        self.d = np.cross(self.f, self.r)
        self.scale = dist / pixel  # grid cells per unit of tangent-plane coordinate
        uv, rng = self._project(points)
        self.lo = np.floor(uv.min(0)).astype(int) - pad
        ij = np.floor(uv).astype(int) - self.lo
        self.shape = tuple(ij.max(0) + pad + 1)
        z = np.full(self.shape, np.inf)
        np.minimum.at(z, (ij[:, 0], ij[:, 1]), rng)
        self.zbuf = minimum_filter(z, size=3, mode="constant", cval=np.inf) if close_holes else z
        self.zall = None  # first returns of everything seen (``seen``), or None: the table plane
        if seen is not None:
            uv_s, rng_s = self._project(np.asarray(seen, float)[:, :3])
            ij_s = np.floor(uv_s).astype(int) - self.lo
            ins = np.all((ij_s >= 0) & (ij_s < np.array(self.shape)), axis=1)
            za = z.copy()
            np.minimum.at(za, (ij_s[ins, 0], ij_s[ins, 1]), rng_s[ins])
            self.zall = minimum_filter(za, size=3, mode="constant", cval=np.inf) if close_holes else za

    def _project(self, p):
        d = p - self.c
        depth = d @ self.f
        uv = np.stack([d @ self.r, d @ self.d], 1) / np.maximum(depth, 1e-6)[:, None] * self.scale
        return uv, np.linalg.norm(d, axis=1)

    def behind(self, p: np.ndarray, margin: float) -> np.ndarray:
        """``(K,) bool``: points ``p`` more than ``margin`` behind the observed surface along their ray."""
        d = p - self.c
        depth = np.maximum(d @ self.f, 1e-6)
        k = self.scale / depth
        i = np.floor((d @ self.r) * k).astype(np.int64) - self.lo[0]
        j = np.floor((d @ self.d) * k).astype(np.int64) - self.lo[1]
        inside = (i >= 0) & (i < self.shape[0]) & (j >= 0) & (j < self.shape[1])
        out = np.zeros(len(p), bool)
        if inside.any():
            r2 = np.einsum("ij,ij->i", d[inside], d[inside])
            z = self.zbuf[i[inside], j[inside]] + margin
            out[inside] = r2 > z * z
        return out

    def observed(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For points ``p`` ``(K, 3)``: their range, the observed object range along their direction
        (inf where none) and the table's range along their ray (inf when the ray misses it)."""
        uv, rng = self._project(p)
        ij = np.floor(uv).astype(int) - self.lo
        inside = np.all((ij >= 0) & (ij < np.array(self.shape)), axis=1)
        obs = np.full(len(p), np.inf)
        obs[inside] = self.zbuf[ij[inside, 0], ij[inside, 1]]
        if self.zall is not None:  # the first return along the ray, whatever it was
            table = np.full(len(p), np.inf)
            table[inside] = self.zall[ij[inside, 0], ij[inside, 1]]
            return rng, obs, table
        ray = (p - self.c) / np.maximum(rng, 1e-12)[:, None]
        den = ray @ self.up
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -(self.c @ self.up + self.off) / den
        table = np.where((den < 0) & (t > 0), t, np.inf)
        return rng, obs, table


@dataclass
class Completion:
    """The mirror plane found (``normal . p = offset``, normal horizontal), its support and
    contradiction counts on the search sample, and the added points ``(M, 3)``."""

    normal: np.ndarray
    offset: float
    support: int
    contradictions: int
    added: np.ndarray
    source: np.ndarray  # (M,) int: the point each added one mirrors
    planes: list = field(default_factory=list)  # [(normal (3,), offset)]: every plane accepted, the best first
    plane_of: np.ndarray | None = None  # (M,) int: the plane (index into planes) each added point comes from

    def mirror_vectors(self, v: np.ndarray) -> np.ndarray:
        """``(M, 3)``: directions ``v`` ``(N, 3)`` of the source points mirrored like the points."""
        w = v[self.source]
        if not self.planes or self.plane_of is None:
            return w - 2.0 * (w @ self.normal)[:, None] * self.normal
        m = np.stack([pl[0] for pl in self.planes])[self.plane_of]
        return w - 2.0 * np.einsum("ij,ij->i", w, m)[:, None] * m


def complete_by_symmetry(points: np.ndarray, viewpoints: np.ndarray, table_normal: np.ndarray, table_offset: float,
                         seed: int = 0, search_points: int = 800, angles: int = 24, offsets: int = 25,
                         tolerance: float = 0.003, hidden_margin: float = 0.002, pixel: float = 0.0025,
                         max_contradiction: float = 0.15, contradiction_weight: int = 6,
                         second_plane: bool = False, second_contradiction: float = 0.01,
                         second_support: float = 0.25, second_angle: float = 30.0, seen: np.ndarray | None = None) -> Completion:
    """Mirror ``points`` ``(N, 3)`` (one object, above the table ``table_normal . p + table_offset
    = 0``, ``table_normal`` unit and towards the object) about the vertical plane that agrees best
    with what the cameras at ``viewpoints`` ``(V, 3)`` saw; returns a :class:`Completion` whose
    ``added`` points are the mirrored ones hidden from every camera (``hidden_margin`` behind what
    each saw). Score of a plane: mirrored sample points within ``tolerance`` of an observed range,
    minus ``contradiction_weight`` times those seen in front of it; no completion (no points) when the best plane's
    contradictions exceed ``max_contradiction`` of the sample. Deterministic for ``seed``.

    With ``second_plane``, an object with more than one symmetry (a bowl, a cup: every vertical plane
    through the axis) is mirrored about a second plane too: the best plane agrees best with what the
    camera saw because it maps the seen side onto itself (it contains the line of sight), which adds
    little; the second is the plane most across the line of sight (mapping the near side onto the
    far side) among those at least ``second_angle`` degrees from the best that are contradicted
    hardly more than it (``second_contradiction`` of the sample) and supported by at least
    ``second_support`` of its support. ``seen``: optional ``(M, 3+)``, everything the cameras saw
    (the table included): where no plane of the search passes as the second, the planes are judged
    again with the table seen only along rays that returned something (:class:`DepthView`; a
    tapered cup's near wall at a grazing angle returns nothing, and the table plane behind it would
    contradict every plane across the line of sight)."""
    pts = np.asarray(points, float)
    up = np.asarray(table_normal, float)
    views = [DepthView(c, pts, up, table_offset, pixel=pixel) for c in np.atleast_2d(viewpoints)]
    rng = np.random.default_rng(seed)
    sample = pts[rng.choice(len(pts), size=min(search_points, len(pts)), replace=False)]
    e1 = np.cross(up, np.eye(3)[np.argmin(np.abs(up))])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    # orientations: a regular fan plus the horizontal principal axes of the cloud
    h = (pts - pts.mean(0)) @ np.stack([e1, e2], 1)
    _, vecs = np.linalg.eigh(h.T @ h)
    phis = np.concatenate([np.linspace(0, np.pi, angles, endpoint=False), np.arctan2(vecs[1], vecs[0]) % np.pi])

    def scores(m, rhos, p, vs=views):  # (score, support, contradictions) of the planes m . x = rho for each of rhos
        d = p @ m
        q = (p[None] - (2.0 * (d[None] - np.asarray(rhos, float)[:, None]))[..., None] * m).reshape(-1, 3)
        sup = np.zeros(len(q), bool)
        bad = np.zeros(len(q), bool)
        for v in vs:
            r, obs, table = v.observed(q)
            front = np.minimum(obs, table)
            bad |= r < front - tolerance
            sup |= np.abs(r - obs) <= tolerance
        sup &= ~bad
        su, ba = sup.reshape(len(rhos), -1).sum(1), bad.reshape(len(rhos), -1).sum(1)
        return [(int(a) - contradiction_weight * int(b), int(a), int(b)) for a, b in zip(su, ba)]

    def search(vs=views, skip=lambda m: False):  # every plane of the search: (score, normal, offset, support, contradictions)
        out = []
        for phi in phis:
            m = np.cos(phi) * e1 + np.sin(phi) * e2
            if skip(m):
                continue
            w = sample @ m
            rhos = np.linspace(np.quantile(w, 0.1), np.quantile(w, 0.9), offsets)
            out += [(s, m, rho, su, ba) for rho, (s, su, ba) in zip(rhos, scores(m, rhos, sample, vs))]
        return out

    grid = search()
    best = (-np.inf, None, None, 0, 0)
    for g in grid:  # the first of the highest scores
        if g[0] > best[0]:
            best = g

    def refine(best, accept=lambda su, ba: True, vs=views):  # finer offsets and angles about a plane
        _, m, rho, _, _ = best
        phi0 = np.arctan2(m @ e2, m @ e1)
        w = sample @ m
        step = (np.quantile(w, 0.9) - np.quantile(w, 0.1)) / max(offsets - 1, 1)
        for dphi in np.radians(np.linspace(-6, 6, 7)):
            mm = np.cos(phi0 + dphi) * e1 + np.sin(phi0 + dphi) * e2
            rrs = rho + np.linspace(-step, step, 9)
            for rr, (s, su, ba) in zip(rrs, scores(mm, rrs, sample, vs)):
                if s > best[0] and accept(su, ba):
                    best = (s, mm, rr, su, ba)
        return best

    best = refine(best)
    _, m, rho, sup, bad = best
    if bad > max_contradiction * len(sample):
        return Completion(m, float(rho), sup, bad, np.zeros((0, 3)), np.zeros(0, np.int64))
    planes = [(m, float(rho))]
    if second_plane:
        limit = bad + second_contradiction * len(sample)
        f = np.mean([v.f - (v.f @ up) * up for v in views], axis=0)
        f /= max(np.linalg.norm(f), 1e-12)
        cos_apart = np.cos(np.radians(second_angle))

        def ok2(su, ba):
            return ba <= limit and su >= second_support * sup

        cands = [g for g in grid if ok2(g[3], g[4]) and abs(g[1] @ m) <= cos_apart]
        accept, vs = ok2, views
        if not cands and seen is not None:  # judged again by what returned (see above)
            vs = [DepthView(v.c, pts, up, table_offset, pixel=pixel, seen=seen) for v in views]
            _, sup_s, bad_s = scores(m, [rho], sample, vs)[0]

            def accept(su, ba):
                return ba <= bad_s + second_contradiction * len(sample) and su >= second_support * sup_s

            cands = [g for g in search(vs, lambda mm: abs(mm @ m) > cos_apart) if accept(g[3], g[4])]
        if cands:
            across = max(abs(g[1] @ f) for g in cands)
            sec = max((g for g in cands if abs(g[1] @ f) >= across - 1e-9), key=lambda g: g[0])
            sec = refine(sec, accept, vs)
            planes.append((sec[1], float(sec[2])))
    added, source, plane_of = [], [], []
    for i, (mm, rr) in enumerate(planes):
        q = pts - 2.0 * (pts @ mm - rr)[:, None] * mm
        hidden = np.ones(len(q), bool)
        for v in views:
            r, obs, _ = v.observed(q)
            hidden &= r > obs + hidden_margin
        added.append(q[hidden])
        source.append(np.flatnonzero(hidden))
        plane_of.append(np.full(int(hidden.sum()), i, np.int64))
    return Completion(m, float(rho), sup, bad, np.concatenate(added), np.concatenate(source), planes,
                      np.concatenate(plane_of))


def support_walls(points: np.ndarray, table_normal: np.ndarray, table_offset: float, normals: np.ndarray | None = None,
                  cell: float = 0.002, max_height: float = 0.025, bottom: float = 0.002, spacing: float = 0.002,
                  max_slope_cos: float = 0.87, skirt: float = 0.01, min_rise: float = 0.003,
                  rise_radius_cells: int = 3, plate_edges: float = 0.0, return_skirt: bool = False):
    """Vertical walls under the outline of the low parts of an object on a table: points
    ``(M, 3) float`` and their level, outward normals ``(M, 3) float``.

    No camera above a table sees the underside of what lies on it: below the widest outline of a
    knife handle or a spoon handle the surface turns under, out of sight, and the points near the
    outline carry normals tilted far from horizontal, so no jaw closing level across the part finds
    a contact it can trust. Such parts are taken to continue straight down to the table beneath
    their outline seen from above (the object is inside this 2.5-D hull: conservative for
    collisions, and a level jaw first touches the real part at its widest, where its normal is
    level). The outline is that of the points' footprint on a ``cell`` grid (holes included);
    a wall stands where the lowest point of an outline cell is at most ``max_height`` above the
    table (higher ones get a ``skirt`` that deep: below the widest outline of a rim's lip or of a
    handle's top the jaws meet the widest part first, whatever lies lower) and, with ``normals`` ``(N, 3)``, where
    the surface there turns under (its lowest points' normals at least ``acos(max_slope_cos)``
    from vertical, and the surface rises ``min_rise`` within ``rise_radius_cells`` cells inward:
    the edge of a blade held above the table by its handle, of a plate or of a spoon's bowl does
    not), from
    ``bottom`` up to that point, one point every ``spacing`` metres, at the cell's outermost point.

    With ``plate_edges`` > 0, only the other low outline cells instead: the edges of plates and
    shells lying low (a spatula's head, the blades of scissors, a knife's blade held up by its
    handle), a band that deep under their outline (a plate's edge has a thickness the camera above
    does not see; the sampler tries it last, see ``SamplerConfig.edge_grasps``).

    With ``return_skirt``, also ``(M,) float``: how deep each point of a skirt (under an outline
    higher than ``max_height``) lies below its outline, NaN for the points of a wall down to the table."""
    from scipy.ndimage import binary_closing, gaussian_filter, maximum_filter

    up = np.asarray(table_normal, float)
    e1 = np.cross(up, np.eye(3)[np.argmin(np.abs(up))])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    h = points @ up + table_offset
    xy = np.stack([points @ e1, points @ e2], 1)
    lo = xy.min(0) - 3 * cell
    ij = np.floor((xy - lo) / cell).astype(int)
    shape = tuple(ij.max(0) + 4)
    occ = np.zeros(shape, bool)
    occ[ij[:, 0], ij[:, 1]] = True
    occ = binary_closing(occ, structure=np.ones((3, 3), bool)) | occ
    pad = np.pad(occ, 1)
    edge = occ & ~(pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:])
    gy, gx = np.gradient(gaussian_filter(occ.astype(float), 1.5))
    # the lowest point of each outline cell, and its outermost point along the outward direction
    key = ij[:, 0] * shape[1] + ij[:, 1]
    on_edge = edge.ravel()[key]
    none = (np.zeros((0, 3)), np.zeros((0, 3))) + ((np.zeros(0),) if return_skirt else ())
    if not on_edge.any():
        return none
    on_edge &= h >= bottom + spacing  # a stray return just above the table does not hide the underside
    if not on_edge.any():
        return none
    k, idx = key[on_edge], np.flatnonzero(on_edge)
    cells, inv = np.unique(k, return_inverse=True)
    low = np.full(len(cells), np.inf)
    np.minimum.at(low, inv, h[idx])
    steep = np.ones(len(cells), bool)
    if normals is not None:  # mean |n . up| of each cell's points within 3 mm of its lowest
        near = h[idx] <= low[inv] + 0.003
        num = np.bincount(inv[near], weights=np.abs(normals[idx[near]] @ up), minlength=len(cells))
        steep = num / np.maximum(np.bincount(inv[near], minlength=len(cells)), 1) <= max_slope_cos
    ci, cj = np.divmod(cells, shape[1])
    # a rounded part rises inward from its outline (a handle); a plate's or a shell's edge does not
    # (a blade, the rim of a spoon's bowl), and its edge is not level: no wall there
    top = np.full(shape, -np.inf)
    np.maximum.at(top, (ij[:, 0], ij[:, 1]), h)
    disk = np.hypot(*np.mgrid[-rise_radius_cells:rise_radius_cells + 1, -rise_radius_cells:rise_radius_cells + 1]) <= rise_radius_cells
    steep &= maximum_filter(top, footprint=disk, mode="constant", cval=-np.inf)[ci, cj] >= low + min_rise
    out = -np.stack([gy[ci, cj], gx[ci, cj]], 1)
    out /= np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-12)
    proj = np.einsum("ij,ij->i", xy[idx], out[inv])
    far = np.full(len(cells), -np.inf)
    np.maximum.at(far, inv, proj)
    # position: the cell's points' mean, pushed out to the outermost one
    mean = np.zeros((len(cells), 2))
    np.add.at(mean, inv, xy[idx])
    mean /= np.bincount(inv, minlength=len(cells))[:, None]
    pos = mean + (far - np.einsum("ij,ij->i", mean, out))[:, None] * out
    if plate_edges > 0:
        keep = ~steep & (low <= max_height) & (low - plate_edges >= bottom)
        base = low - plate_edges
    else:
        keep = steep
        base = np.where(low <= max_height, bottom, np.maximum(low - skirt, bottom))
    pos, low, out, base = pos[keep], low[keep], out[keep], base[keep]
    if not len(pos):
        return none
    n_up = np.floor((low - base) / spacing).astype(int)
    rep = np.repeat(np.arange(len(pos)), n_up)
    z = np.repeat(base, n_up) + spacing * (np.arange(len(rep)) - np.repeat(np.cumsum(n_up) - n_up, n_up))
    p2, o2 = pos[rep], out[rep]
    res = p2[:, :1] * e1 + p2[:, 1:] * e2 + (z - table_offset)[:, None] * up, o2[:, :1] * e1 + o2[:, 1:] * e2
    return res + ((np.where(low[rep] > max_height, low[rep] - z, np.nan),) if return_skirt else ())


class Visibility:
    """Where a hand may go in a capture: the space the cameras saw to be free, or unseen but not
    under the object. Behind an observed surface lies the unknown; what stands on a table is
    supported, so the unknown *beneath* the object's footprint (seen from above, the completion
    included) may hold more of it (the lower part of a mug's handle turned away from the camera,
    the underside of a bowl's lip), while the unknown beside it (the narrow shadow behind a knife
    handle lying on the table) is taken to be free."""

    def __init__(self, points: np.ndarray, viewpoints: np.ndarray, table_normal: np.ndarray, table_offset: float,
                 object_points: np.ndarray | None = None, pixel: float = 0.0025, margin: float = 0.004, cell: float = 0.003):
        """``points`` ``(N, 3)``: everything the cameras at ``viewpoints`` ``(V, 3)`` saw;
        ``object_points``: the object's (its footprint, see :meth:`footprint`; default ``points``)."""
        self.up, self.off = np.asarray(table_normal, float), float(table_offset)
        self.views = [DepthView(c, points, self.up, self.off, pixel=pixel, close_holes=False)
                      for c in np.atleast_2d(viewpoints)]
        self.margin, self.cell = float(margin), float(cell)
        self.mirror = None  # [(normal (3,), offset)]: the symmetry planes of the completion, see set_mirror
        self.turns = 0  # with two planes: turns about their common axis that may free the unseen space (set_mirror)
        self.round_gap = margin  # ... if no azimuth's outline radius strays farther than this from the median (m)
        self.axis, self._is_round = None, None
        self.footprint_margin = 0.012  # the second plane frees the unseen space over the footprint grown by this
        e1 = np.cross(self.up, np.eye(3)[np.argmin(np.abs(self.up))])
        self.e = np.stack([e1 / np.linalg.norm(e1), np.cross(self.up, e1 / np.linalg.norm(e1))], 1)  # (3, 2)
        self.footprint(points if object_points is None else object_points)

    def footprint(self, points: np.ndarray) -> None:
        """Set the object's footprint: the highest of ``points`` ``(N, 3)`` per ``cell`` of the table
        (holes of one cell closed)."""
        from scipy.ndimage import binary_closing

        xy = points @ self.e
        self.lo = xy.min(0) - 2 * self.cell
        ij = np.floor((xy - self.lo) / self.cell).astype(int)
        top = np.full(tuple(ij.max(0) + 3), -np.inf)
        np.maximum.at(top, (ij[:, 0], ij[:, 1]), points @ self.up + self.off)
        hole = binary_closing(np.isfinite(top), structure=np.ones((3, 3), bool)) & ~np.isfinite(top)
        if hole.any():  # a cell the sampling missed inside the footprint: its neighbours' lowest top
            from scipy.ndimage import minimum_filter

            fill = minimum_filter(np.where(np.isfinite(top), top, np.inf), size=3, mode="constant", cval=np.inf)
            top[hole] = fill[hole]
        self.top = top
        self._grown = None  # the footprint grown by footprint_margin (over_footprint), made when needed

    def set_mirror(self, planes, turns: int = 0) -> None:
        """Take the object to be mirror symmetric about each plane ``normal . p = offset`` of
        ``planes`` ``[(normal (3,), offset)]`` (those :func:`complete_by_symmetry` accepted): the
        unseen space is then free where a mirror image of it was seen free (the inside behind a
        bowl's near rim mirrors the inside in front of its far wall); about the second and later
        planes only over the object's footprint (a mug's handle turned away is beside it, unseen).

        ``turns``: with two planes or more and a round footprint (no azimuth's outline radius
        farther from the median than ``round_gap``, the margin by which the seen surface is trusted,
        4 mm; see :meth:`roundness`), the object is taken to be a solid of revolution: a point of
        the unseen space over the footprint is also free where one of its ``turns - 1`` turns by
        multiples of 360 / ``turns`` degrees about the planes' common vertical axis was seen free
        (the space beside a bowl's wall under its bulge, which neither camera nor mirror image
        shows, is seen at other azimuths). A turn moves what it frees by as much as the axis is
        off, which the outline's gap bounds: on the development set the bowl's gaps are 1-3 mm, a
        mug's whose handle shows 19-23 mm, cups lying on their side 13-15 mm, and a standing cup
        whose axis came out 6 mm off (065-i, pose 6) got 187 colliding grasps with a limit of a
        quarter of the radius. 0: no turns."""
        self.mirror = [(np.asarray(m, float), float(r)) for m, r in planes] or None
        self.turns = int(turns) if self.mirror and len(self.mirror) >= 2 else 0
        self.axis, self._is_round = None, None
        if self.turns:  # a point on the vertical line where the first two planes meet
            (m1, r1), (m2, r2) = self.mirror[:2]
            a = np.array([m1 @ self.e, m2 @ self.e])  # (2, 2): the planes' normals in table coordinates
            if abs(np.linalg.det(a)) < 0.1:  # nearly parallel planes: no common axis
                self.turns = 0
            else:
                self.axis = self.e @ np.linalg.solve(a, np.array([r1, r2]))  # (3,)

    def _round(self) -> bool:
        """Whether the footprint is round enough for turns (see :meth:`set_mirror`); decided once."""
        if self._is_round is None:
            gap, radius = self.roundness()
            self._is_round = bool(gap <= self.round_gap)
        return self._is_round

    def roundness(self, bins: int = 24) -> tuple[float, float]:
        """How far the footprint's outline strays from a circle about the planes' axis: ``(the
        largest gap between the outline's radius at one of ``bins`` azimuths and its median, that
        median)``, in metres (inf without an axis, or where an azimuth has no footprint)."""
        if self.axis is None:
            return np.inf, np.inf
        ci, cj = np.nonzero(np.isfinite(self.top))
        xy = (np.stack([ci, cj], 1) + 0.5) * self.cell + self.lo - self.axis @ self.e  # (k, 2) cell centres
        r = np.hypot(xy[:, 0], xy[:, 1])
        b = np.floor((np.arctan2(xy[:, 1], xy[:, 0]) + np.pi) / (2 * np.pi) * bins).astype(int) % bins
        outline = np.full(bins, -np.inf)
        np.maximum.at(outline, b, r)
        if not np.all(np.isfinite(outline)):
            return np.inf, np.inf
        return float(np.max(np.abs(outline - np.median(outline)))), float(np.median(outline))

    def under(self, p: np.ndarray) -> np.ndarray:
        """``(K,) bool``: points below the object's footprint (under its top surface)."""
        ij = np.floor((p @ self.e - self.lo) / self.cell).astype(int)
        inside = np.all((ij >= 0) & (ij < np.array(self.top.shape)), axis=1)
        out = np.zeros(len(p), bool)
        out[inside] = (p[inside] @ self.up + self.off) < self.top[ij[inside, 0], ij[inside, 1]]
        return out

    def hidden(self, p: np.ndarray) -> np.ndarray:
        """``(K,) bool``: points more than ``margin`` behind what every camera observed along their ray
        (with a mirror plane: their mirror images too)."""
        out = np.ones(len(p), bool)
        for v in self.views:
            out &= v.behind(p, self.margin)
        for i, (m, rho) in enumerate(self.mirror or ()):  # ... and so are its mirror images (set_mirror)
            if not out.any():
                break
            q = p[out]
            q = q - 2.0 * (q @ m - rho)[:, None] * m
            still = np.ones(len(q), bool)
            for v in self.views:
                still &= v.behind(q, self.margin)
            if i > 0:  # a second symmetry frees only what lies over the footprint (not a hidden handle beside it)
                still |= ~self.over_footprint(p[out])
            out[out] = still
        if self.turns and out.any() and self._round():  # a round object: turns about the axis, over the footprint too
            idx = np.flatnonzero(out)
            idx = idx[self.over_footprint(p[idx])]
            if len(idx):
                d = p[idx] - self.axis  # (k, 3)
                h = d @ self.e  # (k, 2): horizontal part, table coordinates
                v = d - h @ self.e.T  # (k, 3): vertical part
                still = np.ones(len(idx), bool)
                for t in 2.0 * np.pi * np.arange(1, self.turns) / self.turns:
                    c, s = np.cos(t), np.sin(t)
                    q = self.axis + v + np.stack([c * h[:, 0] - s * h[:, 1], s * h[:, 0] + c * h[:, 1]], 1) @ self.e.T
                    for view in self.views:
                        still[still] = view.behind(q[still], self.margin)
                    if not still.any():
                        break
                out[idx] = still
        return out

    def over_footprint(self, p: np.ndarray) -> np.ndarray:
        """``(K,) bool``: points over (or under) the object's footprint grown by ``footprint_margin``."""
        if self._grown is None:
            from scipy.ndimage import binary_dilation

            r = int(np.ceil(self.footprint_margin / self.cell))
            disk = np.hypot(*np.mgrid[-r:r + 1, -r:r + 1]) <= r
            self._grown = binary_dilation(np.pad(np.isfinite(self.top), r), structure=disk)
        r = int(np.ceil(self.footprint_margin / self.cell))
        ij = np.floor((p @ self.e - self.lo) / self.cell).astype(int) + r
        inside = np.all((ij >= 0) & (ij < np.array(self._grown.shape)), axis=1)
        out = np.zeros(len(p), bool)
        out[inside] = self._grown[ij[inside, 0], ij[inside, 1]]
        return out

    def blocked(self, p: np.ndarray) -> np.ndarray:
        """``(K,) bool``: points in the unknown beneath the object (see the class)."""
        out = self.under(p)
        if out.any():
            out[out] = self.hidden(p[out])
        return out

    def hands_hidden(self, poses: np.ndarray, grid: np.ndarray, extents: np.ndarray | None = None, hand=None,
                     chunk: int = 512, step: float = 0.015, gap: float = 0.006) -> np.ndarray:
        """``(K,) bool``: hands ``poses`` ``(K, 4, 4)`` with a point of ``grid`` ``(G, 3)`` (their
        fingers and palm, gripper frame) in the unseen space; with ``extents`` ``(K, 2)`` (the
        lateral extent of what each holds, gripper frame) and the ``hand``, also those whose jaws
        sweep the unseen space beneath the object on their way to it (the underside of a rim, the
        hidden side of a handle that a jaw would touch first)."""
        out = np.zeros(len(poses), bool)
        sweep = None
        if extents is not None:  # closing-region grid in x and z; y is scaled per hand below
            xs = np.linspace(hand.palm_x, hand.tip_x, int(np.ceil(hand.finger_depth / step)) + 1)
            zs = np.linspace(-hand.hand_height / 2, hand.hand_height / 2, 3)
            ts = np.linspace(0.0, 1.0, int(np.ceil(hand.half_opening / step)) + 1)
            X, Z, T = (a.ravel() for a in np.meshgrid(xs, zs, ts, indexing="ij"))
            sweep = (X, Z, T)
        for s in range(0, len(poses), chunk):
            P = poses[s : s + chunk]
            q = np.matmul(P[:, :3, :3], grid.T).transpose(0, 2, 1) + P[:, None, :3, 3]
            body = self.hidden(q.reshape(-1, 3)).reshape(len(P), -1).any(1)  # fingers and palm: seen space only
            q = None
            if sweep is not None:  # from each jaw (y = -+o) to ``gap`` short of the extent's border
                X, Z, T = sweep
                o = hand.half_opening
                lo = np.clip(extents[s : s + chunk, 0].astype(float) - gap, -o, o)
                hi = np.clip(extents[s : s + chunk, 1].astype(float) + gap, -o, o)
                yl = -o + T[None] * (lo[:, None] + o)
                yr = o - T[None] * (o - hi[:, None])
                loc = np.concatenate([np.stack([np.broadcast_to(X, yl.shape), yl, np.broadcast_to(Z, yl.shape)], -1),
                                      np.stack([np.broadcast_to(X, yr.shape), yr, np.broadcast_to(Z, yr.shape)], -1)], 1)
                loc = np.where(np.isnan(loc), 0.0, loc)
                q = np.matmul(loc, P[:, :3, :3].transpose(0, 2, 1)) + P[:, None, :3, 3]
                body |= self.blocked(q.reshape(-1, 3)).reshape(len(P), -1).any(1)
            out[s : s + chunk] = body
        return out


def hand_grid(hand, step: float = 0.01, palm_step: float = 0.02) -> np.ndarray:
    """``(G, 3) float``: points filling the fingers (about ``step`` apart, the faces that meet the
    object included) and the palm (``palm_step``) of ``hand``, gripper frame."""
    out = []
    for b in hand.boxes():
        st = palm_step if b.name == "palm" else step
        axes = [np.linspace(lo, hi, max(2, int(np.ceil((hi - lo) / st)) + 1)) for lo, hi in zip(b.lo, b.hi)]
        out.append(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3))
    return np.concatenate(out)
