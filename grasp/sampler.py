"""Antipodal 6-DOF grasp sampling on object point clouds (GPD / agile_grasp style).

For each seed point on the surface (seeds spread out by farthest point sampling):

1. **frame**: the normals of its neighbours give a local frame: the surface normal ``n`` (largest
   eigenvector of ``sum n_i n_i^T``) and the curvature axis ``a`` (smallest: the direction the
   normals vary least, e.g. along a handle); flat patches get a random tangent axis;
2. **orientations**: hands with height axis ``a`` and approach directions rotated about ``a``
   all around the seed (normal signs from a cloud are unreliable, so both sides are tried);
3. **collision**: in the 2-D slab of points the fingers sweep, every lateral finger placement is
   pushed along the approach as deep as fingers and palm stay free of points (the approach
   corridor behind the hand must be free too), the deepest placement that still has the seed
   between the jaws is kept and then re-centred on the points it holds;
4. **antipodal**: the points that each jaw touches first (a band next to its extreme) must have
   normals within the friction cone of the closing direction, enough of them on both jaws, and
   the line between the two contact patches must lie inside the cone.

Poses follow :mod:`grasp.geometry` (approach +x, closing y). Everything is deterministic for a
given ``seed``. Quality in [0, 1] measures how well the contact normals align with the closing
direction (1: perfectly antipodal).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from grasp.errors import CloudError, NoGraspsError
from grasp.geometry import DEFAULT_HAND, HandGeometry, positions
from grasp.scene import check_object_extent, validate_cloud

__all__ = ["SamplerConfig", "GraspSamples", "sample_grasps", "select", "farthest_point_order", "estimate_normals", "STAGES"]

STAGES = ("normals", "frames", "collision", "antipodal")


@dataclass(frozen=True)
class SamplerConfig:
    """Tuning of :func:`sample_grasps` (lengths in metres, angles in degrees)."""

    n_orientations: int = 16  # approach directions about the curvature axis (full circle)
    offset_step: float = 0.006  # step of the lateral finger placements
    normal_neighbours: int = 20  # k of the k-NN normal estimation (local frames)
    contact_neighbours: int = 8  # k of the normals used in the antipodal test (0: the same)
    frame_radius: float = 0.015  # neighbourhood of the local frame
    frame_neighbours: int = 32
    friction_deg: float = 15.0  # half angle of the friction cone (the mesh check uses 20)
    contact_band: float = 0.003  # points this close to a jaw's extreme are its contacts
    min_contacts: int = 3  # contacts inside the friction cone, per jaw
    min_support: int = 10  # points between the jaws
    margin: float = 0.002  # the hand is grown by this in the collision check
    bin_size: float = 0.002  # resolution of the lateral placement search
    corridor: float = 0.25  # points farther than this from the seed are ignored
    max_seed_factor: float = 2.0  # at most this many seeds per requested grasp
    edge_agreement: float = 0.0  # normals of a contact's neighbours must agree this much (0: off)
    min_cone_fraction: float = 0.0  # of each jaw's trustworthy contacts inside the cone
    align_jaws: bool = True  # turn the closing axis onto the contact normals and re-test

    def __post_init__(self) -> None:
        if self.n_orientations < 1 or self.min_contacts < 1 or self.min_support < 1:
            raise ValueError("n_orientations, min_contacts and min_support must be positive")
        if not 0 < self.friction_deg < 90:
            raise ValueError(f"friction_deg must be in (0, 90), got {self.friction_deg}")


@dataclass
class GraspSamples:
    """Result of :func:`sample_grasps`; unpacks as ``poses, quality = result``.

    poses:   ``(K, 4, 4) float`` grasp poses in the cloud's frame (K <= n).
    quality: ``(K,) float`` in [0, 1], alignment of the contact normals with the closing axis.
    seeds:   ``(K,) int`` index of the cloud point each grasp was grown from.
    timings: seconds per stage (``STAGES``) plus ``"total"``.
    n_seeds: seed points tried; ``n_hypotheses``: hands evaluated.
    """

    poses: np.ndarray
    quality: np.ndarray
    seeds: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    n_seeds: int = 0
    n_hypotheses: int = 0

    def __iter__(self):
        return iter((self.poses, self.quality))

    def __len__(self) -> int:
        return len(self.poses)


# -- helpers ------------------------------------------------------------------------------------
def estimate_normals(points: np.ndarray, k: int = 20) -> np.ndarray:
    """``(N, 3) float`` unit normals of ``points`` ``(N, 3)`` by open3d k-NN PCA (sign arbitrary)."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(points, dtype=np.float64)))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(knn=int(k)))
    return np.asarray(pcd.normals).copy()


def farthest_point_order(points: np.ndarray, k: int, start: int = 0) -> np.ndarray:
    """``(min(k, N),) int``: greedy farthest point sampling of ``points`` ``(N, D)`` from ``start``."""
    pts = np.asarray(points, float)
    k = min(int(k), len(pts))
    order = np.empty(k, dtype=np.int64)
    if k == 0:
        return order
    dist = np.full(len(pts), np.inf)
    cur = int(start)
    for i in range(k):
        order[i] = cur
        dist = np.minimum(dist, np.sum((pts - pts[cur]) ** 2, axis=1))
        cur = int(np.argmax(dist))
    return order


def select(poses: np.ndarray, k: int, seed: int | None = None) -> np.ndarray:
    """Indices ``(min(k, K),) int`` of a spread-out subset of ``poses`` ``(K, 4, 4)``: farthest point
    sampling on the grasp positions, starting from the grasp nearest their centroid (or from a
    random one when ``seed`` is given). Use as ``poses[select(poses, 25)]``."""
    if k < 0:
        raise ValueError(f"k must be non-negative, got {k}")
    pos = positions(poses)
    if len(pos) == 0:
        return np.empty(0, dtype=np.int64)
    if seed is None:
        start = int(np.argmin(np.sum((pos - pos.mean(0)) ** 2, axis=1)))
    else:
        start = int(np.random.default_rng(seed).integers(len(pos)))
    return farthest_point_order(pos, k, start)


def _seed_order(points: np.ndarray, n_spread: int, rng: np.random.Generator) -> np.ndarray:
    """All point indices: ``n_spread`` by farthest point sampling first, the rest shuffled."""
    start = int(rng.integers(len(points)))
    spread = farthest_point_order(points, n_spread, start)
    rest = np.setdiff1d(np.arange(len(points)), spread)
    return np.concatenate([spread, rng.permutation(rest)])


def _local_frames(points, normals, tree, seeds, cfg: SamplerConfig, rng):
    """Normal ``n``, binormal ``b`` and curvature axis ``a`` per seed, each ``(S, 3) float``."""
    k = min(cfg.frame_neighbours, len(points))
    dist, idx = tree.query(points[seeds], k=k, distance_upper_bound=cfg.frame_radius)
    padded = np.vstack([normals, np.zeros((1, 3))])  # missing neighbours index len(points)
    nb = padded[np.minimum(idx, len(points))]
    cov = np.einsum("ski,skj->sij", nb, nb)
    w, v = np.linalg.eigh(cov)
    n = v[:, :, 2]
    a = v[:, :, 0]
    flat = (w[:, 1] - w[:, 0]) < 0.02 * np.maximum(w[:, 2], 1e-12)
    if flat.any():  # no preferred axis: a random tangent direction
        r = rng.normal(size=(int(flat.sum()), 3))
        r -= np.sum(r * n[flat], axis=1, keepdims=True) * n[flat]
        a[flat] = r / np.linalg.norm(r, axis=1, keepdims=True)
    b = np.cross(a, n)
    return n, b, a


class _Placer:
    """Lateral finger placement and depth search in the hand's 2-D slab, for one hand geometry."""

    def __init__(self, hand: HandGeometry, cfg: SamplerConfig):
        self.hand, self.cfg = hand, cfg
        m, o, fw = cfg.margin, hand.half_opening, hand.finger_width
        self.inner = o - m  # closing lane half width
        self.outer = o + fw + m  # finger lane outer edge
        n_off = int(np.floor((self.inner - 0.004) / cfg.offset_step))
        self.offsets = cfg.offset_step * np.arange(-n_off, n_off + 1)  # seed stays between jaws
        self.y_max = self.offsets.max() + self.outer + cfg.bin_size
        self.n_bins = int(np.ceil(2 * self.y_max / cfg.bin_size))
        lo = -self.y_max + cfg.bin_size * np.arange(self.n_bins)
        hi = lo + cfg.bin_size
        c = self.offsets[:, None]
        # a bin touching a lane counts for that lane (conservative at the lane borders)
        def touches(a, b):
            return (hi >= a) & (lo <= b)

        self.lane_c = touches(c - self.inner, c + self.inner)  # (L, B)
        self.lane_f = touches(c - self.outer, c - self.inner) | touches(c + self.inner, c + self.outer)

    def best_offsets(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """``(O,) float``: for each orientation the lateral offset allowing the deepest hand
        (NaN when none keeps the seed between the jaws). ``X``, ``Y``: ``(O, P) float``."""
        O = X.shape[0]
        bins = np.floor((Y + self.y_max) / self.cfg.bin_size).astype(np.int64)
        ok = (bins >= 0) & (bins < self.n_bins)
        key = (bins + self.n_bins * np.arange(O)[:, None])[ok]
        min_x = np.full(O * self.n_bins, np.inf)
        np.minimum.at(min_x, key, X[ok])
        min_x = min_x.reshape(O, 1, self.n_bins)
        min_c = np.where(self.lane_c, min_x, np.inf).min(-1)  # (O, L)
        min_f = np.where(self.lane_f, min_x, np.inf).min(-1)
        depth = self.depth(min_c, min_f)
        feasible = depth >= -self.hand.tip_x
        # deepest placement; among equally deep ones the most central
        score = np.where(feasible, depth - 1e-4 * np.abs(self.offsets), -np.inf)
        best = np.argmax(score, axis=1)
        out = self.offsets[best].astype(float)
        out[~feasible[np.arange(O), best]] = np.nan
        return out

    def depth(self, min_c: np.ndarray, min_f: np.ndarray) -> np.ndarray:
        """Deepest hand-origin x such that palm face and finger tips stay before the points."""
        m = self.cfg.margin
        return np.minimum(min_c - self.hand.palm_x - m, min_f - self.hand.tip_x - m)

    def place(self, X: np.ndarray, Y: np.ndarray, yc: np.ndarray):
        """Exact placement for one offset per orientation ``yc`` ``(O,)``: returns hand depth
        ``(O,)``, relative lateral coordinates ``(O, P)`` and the mask of points held ``(O, P)``."""
        rel = Y - yc[:, None]
        ar = np.abs(rel)
        in_c = ar < self.inner
        in_f = (ar >= self.inner) & (ar <= self.outer)
        min_c = np.where(in_c, X, np.inf).min(1)
        min_f = np.where(in_f, X, np.inf).min(1)
        depth = self.depth(min_c, min_f)
        held = in_c & (X <= depth[:, None] + self.hand.tip_x)
        return depth, rel, held


def _antipodal(rel, held, N, X, Z, reliable, cfg: SamplerConfig):
    """Antipodal test of ``k`` placements.

    rel, X, Z: ``(k, P) float`` point coordinates (lateral relative to the jaws' centre); held:
    ``(k, P) bool`` points between the jaws; N: ``(3, k, P) float`` normals in the hand frame;
    reliable: ``(P,) bool`` points whose normal is trustworthy (not on a sharp edge).
    Returns ``ok (k,) bool``, ``quality (k,) float`` and ``target (k, 3) float``, the mean contact
    normal (hand frame, signed towards +y) that the closing axis should be aligned with.
    """
    cos_mu = np.cos(np.radians(cfg.friction_deg))
    lo = np.where(held, rel, np.inf).min(1, keepdims=True)
    hi = np.where(held, rel, -np.inf).max(1, keepdims=True)
    left = held & (rel <= lo + cfg.contact_band)
    right = held & (rel >= hi - cfg.contact_band)
    align = np.abs(N[1])
    cone = (align >= cos_mu) & reliable
    gl, gr = left & cone, right & cone
    n_l, n_r = gl.sum(1), gr.sum(1)
    # enough contacts in the cone, and most trustworthy band points in it
    r_l, r_r = (left & reliable).sum(1), (right & reliable).sum(1)
    ok = (n_l >= cfg.min_contacts) & (n_r >= cfg.min_contacts)
    ok &= (n_l >= cfg.min_cone_fraction * r_l) & (n_r >= cfg.min_cone_fraction * r_r)
    with np.errstate(invalid="ignore", divide="ignore"):
        c_l = np.stack([(w * gl).sum(1) / n_l for w in (X, rel, Z)], axis=1)
        c_r = np.stack([(w * gr).sum(1) / n_r for w in (X, rel, Z)], axis=1)
        v = c_r - c_l
        width = v[:, 1]
        line_ok = (width <= 2 * cfg.contact_band) | (width / np.linalg.norm(v, axis=1) >= cos_mu)
        ok &= line_ok
        score = np.clip((align - cos_mu) / (1.0 - cos_mu), 0.0, 1.0) * reliable
        q_l = (score * left).sum(1) / np.maximum(r_l, 1)
        q_r = (score * right).sum(1) / np.maximum(r_r, 1)
        sign = np.sign(N[1]) * (gl | gr)
        target = np.stack([(N[i] * sign).sum(1) for i in range(3)], axis=1)
        target /= np.maximum(np.linalg.norm(target, axis=1, keepdims=True), 1e-12)
    return ok, np.nan_to_num(np.minimum(q_l, q_r)), target


def _evaluate(X, Y, Z, N, reliable, placer: "_Placer", cfg: SamplerConfig, hand: HandGeometry):
    """Place and test ``k`` hands whose frames give point coordinates ``X, Y, Z`` ``(k, P)`` and
    normals ``N`` ``(3, k, P)``. Points with ``|Z|`` beyond the (grown) finger height are ignored.

    Returns ``ok (k,) bool``, ``depth (k,)``, ``yc (k,)`` (hand origin = seed + depth x + yc y),
    ``quality (k,)`` and ``target (k, 3)`` (see :func:`_antipodal`); plus the time split
    ``(collision seconds, antipodal seconds)``.
    """
    t0 = time.perf_counter()
    k = len(X)
    fail = (np.zeros(k, bool), np.zeros(k), np.zeros(k), np.zeros(k), np.zeros((k, 3)))
    Xs = np.where(np.abs(Z) <= hand.hand_height / 2.0 + cfg.margin, X, np.inf)  # outside the slab: never hit
    yc = placer.best_offsets(Xs, Y)
    live = ~np.isnan(yc)
    yc = np.nan_to_num(yc)
    depth, rel, held = placer.place(Xs, Y, yc)
    # re-centre the jaws on what they hold; keep it if still free and holding as much
    with np.errstate(invalid="ignore"):
        mid = yc + 0.5 * (np.where(held, rel, np.inf).min(1) + np.where(held, rel, -np.inf).max(1))
    lim = placer.inner - 0.004
    mid = np.clip(np.nan_to_num(mid, nan=0.0, posinf=0.0, neginf=0.0), -lim, lim)
    depth2, rel2, held2 = placer.place(Xs, Y, mid)
    better = (depth2 >= -hand.tip_x) & (held2.sum(1) >= held.sum(1))
    yc = np.where(better, mid, yc)
    depth = np.where(better, depth2, depth)
    rel = np.where(better[:, None], rel2, rel)
    held = np.where(better[:, None], held2, held) & (np.abs(Z) <= hand.hand_height / 2.0)
    good = live & (depth >= -hand.tip_x) & (held.sum(1) >= cfg.min_support)
    t1 = time.perf_counter()
    if not good.any():
        return (*fail, (t1 - t0, 0.0))
    g = np.flatnonzero(good)
    ok_g, q_g, target_g = _antipodal(rel[g], held[g], N[:, g], X[g], Z[g], reliable, cfg)
    ok = np.zeros(k, bool)
    quality, target = np.zeros(k), np.zeros((k, 3))
    ok[g], quality[g], target[g] = ok_g, q_g, target_g
    return ok, depth, yc, quality, target, (t1 - t0, time.perf_counter() - t1)


def _align(axes: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Rotate hand frames ``axes`` ``(k, 3, 3)`` (rows x, y, z in world coordinates) so that the
    closing axis y becomes ``target`` ``(k, 3)`` (hand-frame coordinates), by the smallest
    rotation. Returns ``(k, 3, 3)``."""
    y_new = np.einsum("ki,kij->kj", target, axes)  # world coordinates
    y_old = axes[:, 1]
    axis = np.cross(y_old, y_new)
    s = np.linalg.norm(axis, axis=1)
    c = np.sum(y_old * y_new, axis=1)
    u = axis / np.maximum(s, 1e-12)[:, None]

    def rot(v):  # Rodrigues
        return v * c[:, None] + np.cross(u, v) * s[:, None] + u * np.sum(u * v, axis=1, keepdims=True) * (1 - c)[:, None]

    out = np.stack([rot(axes[:, 0]), y_new, rot(axes[:, 2])], axis=1)
    out[:, 0] -= np.sum(out[:, 0] * out[:, 1], axis=1, keepdims=True) * out[:, 1]
    out[:, 0] /= np.linalg.norm(out[:, 0], axis=1, keepdims=True)
    out[:, 2] = np.cross(out[:, 0], out[:, 1])
    return out


def normal_reliability(points: np.ndarray, normals: np.ndarray, tree, k: int = 8, min_agreement: float = 0.97) -> np.ndarray:
    """``(N,) bool``: points whose ``k`` nearest neighbours have consistent normals (not on a
    sharp edge or corner, where estimated normals are blends of the faces)."""
    _, idx = tree.query(points, k=min(k, len(points)))
    nb = normals[idx]
    cov = np.einsum("nki,nkj->nij", nb, nb) / nb.shape[1]
    return np.linalg.eigvalsh(cov)[:, 2] >= min_agreement


# -- main entry ---------------------------------------------------------------------------------
def sample_grasps(
    cloud: np.ndarray,
    n: int = 600,
    seed: int = 0,
    hand: HandGeometry = DEFAULT_HAND,
    config: SamplerConfig | None = None,
    normals: np.ndarray | None = None,
) -> GraspSamples:
    """Sample up to ``n`` collision-free antipodal grasps on an object cloud.

    cloud:   ``(N, 3)`` or ``(N, 6)`` float, metres, one object (remove the table first).
    normals: optional ``(N, 3) float`` surface normals (any sign); estimated with open3d if None.
    Returns :class:`GraspSamples` (``poses (K, 4, 4)``, ``quality (K,)``, K <= n); raises
    :class:`~grasp.errors.CloudError` on a bad cloud and :class:`~grasp.errors.NoGraspsError` when
    nothing graspable is found.
    """
    from scipy.spatial import cKDTree

    cfg = config or SamplerConfig()
    if n < 1:
        raise ValueError(f"n must be a positive number of grasps, got {n}")
    pts = validate_cloud(cloud)[:, :3]
    check_object_extent(pts)
    timings = dict.fromkeys(STAGES, 0.0)
    t_start = time.perf_counter()

    if normals is None:
        normals = estimate_normals(pts, cfg.normal_neighbours)
    else:
        normals = np.asarray(normals, float)
        if normals.shape != pts.shape or not np.all(np.isfinite(normals)):
            raise CloudError(f"normals must be a finite ({len(pts)}, 3) array, got shape {normals.shape}")
        normals = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    t = time.perf_counter()
    tree = cKDTree(pts)
    frame_normals = normals
    if cfg.contact_neighbours and cfg.contact_neighbours != cfg.normal_neighbours:
        normals = estimate_normals(pts, cfg.contact_neighbours)
    reliable = normal_reliability(pts, normals, tree, min_agreement=cfg.edge_agreement)
    t = time.perf_counter()
    timings["normals"] = t - t_start

    rng = np.random.default_rng(seed)
    max_seeds = min(len(pts), max(16, int(np.ceil(cfg.max_seed_factor * n))))
    order = _seed_order(pts, min(max_seeds, max(n, 64)), rng)[:max_seeds]
    placer = _Placer(hand, cfg)
    theta = np.linspace(0.0, 2 * np.pi, cfg.n_orientations, endpoint=False)
    cos_t, sin_t = np.cos(theta)[:, None], np.sin(theta)[:, None]
    slab_half = hand.hand_height / 2.0 + cfg.margin
    timings["frames"] += time.perf_counter() - t

    poses, quality, seeds = [], [], []
    n_found = n_seeds = 0
    batch = 32
    for start in range(0, len(order), batch):
        if n_found >= n:
            break
        t = time.perf_counter()
        idx = order[start : start + batch]
        fn, fb, fa = _local_frames(pts, frame_normals, tree, idx, cfg, rng)
        timings["frames"] += time.perf_counter() - t
        for j, s in enumerate(idx):
            if n_found >= n:
                break
            n_seeds += 1
            t = time.perf_counter()
            p = pts[s]
            d = pts - p
            z = d @ fa[j]
            near = np.einsum("ij,ij->i", d, d) <= cfg.corridor**2
            slab = near & (np.abs(z) <= slab_half)
            # orientations about the curvature axis: all share the slab, so work on it only
            ds, ns, rs = d[slab], normals[slab], reliable[slab]
            dn, db, nn_, nb_ = ds @ fn[j], ds @ fb[j], ns @ fn[j], ns @ fb[j]
            X = -cos_t * dn - sin_t * db  # (O, P) approach coordinate
            Y = -cos_t * db + sin_t * dn  # (O, P) closing coordinate
            Z = np.broadcast_to(z[slab], X.shape)
            N = np.stack([-cos_t * nn_ - sin_t * nb_, -cos_t * nb_ + sin_t * nn_, np.broadcast_to(ns @ fa[j], X.shape)])
            ok, depth, yc, q, target, (tc, ta) = _evaluate(X, Y, Z, N, rs, placer, cfg, hand)
            timings["collision"] += tc
            timings["antipodal"] += ta
            if not ok.any():
                continue
            k = np.flatnonzero(ok)
            axes = np.stack(
                [-cos_t[k] * fn[j] - sin_t[k] * fb[j], -cos_t[k] * fb[j] + sin_t[k] * fn[j], np.broadcast_to(fa[j], (len(k), 3))],
                axis=1,
            )
            depth, yc, q = depth[k], yc[k], q[k]
            ok = np.ones(len(k), bool)
            if cfg.align_jaws:
                # turn the closing axis onto the contact normals (jaws flush with the surface), re-test
                axes = _align(axes, target[k])
                dn_ = d[near]
                Z = dn_ @ axes[:, 2].T  # (M, k)
                keep = np.any(np.abs(Z) <= slab_half, axis=1)  # union of the new slabs
                dn_, Z = dn_[keep], Z[keep].T
                X, Y = np.einsum("pi,kai->akp", dn_, axes[:, :2])
                N = np.einsum("pi,kai->akp", normals[near][keep], axes)
                ok, depth, yc, q, _, (tc, ta) = _evaluate(X, Y, Z, N, reliable[near][keep], placer, cfg, hand)
                timings["collision"] += tc
                timings["antipodal"] += ta
                if not ok.any():
                    continue
            axes, depth, yc, q = axes[ok], depth[ok], yc[ok], q[ok]
            pose = np.zeros((len(axes), 4, 4))
            pose[:, :3, :3] = np.swapaxes(axes, 1, 2)
            pose[:, :3, 3] = p + depth[:, None] * axes[:, 0] + yc[:, None] * axes[:, 1]
            pose[:, 3, 3] = 1.0
            take = min(len(pose), n - n_found)
            poses.append(pose[:take])
            quality.append(q[:take])
            seeds.append(np.full(take, s))
            n_found += take

    timings["total"] = time.perf_counter() - t_start
    n_hyp = n_seeds * cfg.n_orientations
    if n_found == 0:
        raise NoGraspsError(
            f"no collision-free antipodal grasp found on the cloud ({len(pts)} points, {n_seeds} seeds): "
            "is it one object, in metres, smaller than the hand opening somewhere?"
        )
    return GraspSamples(
        poses=np.concatenate(poses),
        quality=np.concatenate(quality),
        seeds=np.concatenate(seeds),
        timings=timings,
        n_seeds=n_seeds,
        n_hypotheses=n_hyp,
    )
