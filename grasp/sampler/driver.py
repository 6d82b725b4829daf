"""The sampler's driver: :func:`sample_grasps` schedules seeds in batches, runs the stages on all
their hands at once, re-tests the kept candidates after turning their jaws onto the contact
normals, and assembles the poses (see :mod:`grasp.sampler` for the method)."""
from __future__ import annotations

import time

import numpy as np

from grasp.errors import CloudError, NoGraspsError
from grasp.geometry import DEFAULT_HAND, HandGeometry
from grasp.sampler.collision import Hands, Placer, PreparedCloud
from grasp.sampler.config import STAGES, GraspSamples, SamplerConfig
from grasp.sampler.evaluate import evaluate
from grasp.sampler.normals import estimate_normals, family_frames, local_frames, normal_reliability, refine_normals
from grasp.sampler.ragged import segments
from grasp.sampler.seeds import SeedSchedule
from grasp.scene import check_object_extent, validate_cloud

__all__ = ["sample_grasps", "align_closing"]


def align_closing(axes: np.ndarray, target: np.ndarray) -> np.ndarray:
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


class _Clock:
    """Charges the time since the last lap to a stage, so that the stages add up to the total."""

    def __init__(self, timings: dict):
        self.timings = timings
        self.t = time.perf_counter()

    def lap(self, stage: str) -> None:
        t = time.perf_counter()
        self.timings[stage] += t - self.t
        self.t = t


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
    timings = dict.fromkeys(STAGES, 0.0)
    t_start = time.perf_counter()
    clock = _Clock(timings)
    pts = validate_cloud(cloud)[:, :3]
    check_object_extent(pts)

    if normals is None:
        normals = estimate_normals(pts, cfg.normal_neighbours)
    else:
        normals = np.asarray(normals, float)
        if normals.shape != pts.shape or not np.all(np.isfinite(normals)):
            raise CloudError(f"normals must be a finite ({len(pts)}, 3) array, got shape {normals.shape}")
        normals = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    tree = cKDTree(pts)
    if cfg.refine_normals:
        normals = refine_normals(pts, normals, tree, k=cfg.refine_neighbours, tol=cfg.layer_tolerance)
    frame_normals = normals
    if cfg.contact_neighbours and cfg.contact_neighbours != cfg.normal_neighbours and not cfg.refine_normals:
        normals = estimate_normals(pts, cfg.contact_neighbours)
    trusted = normal_reliability(pts, normals, tree, min_agreement=cfg.edge_agreement)
    placer = Placer(hand, cfg)
    reach = (hand.tip_x + hand.finger_depth + 2 * cfg.margin, placer.y_max + cfg.bin_size)
    cloud_ = PreparedCloud(pts, normals, trusted, hand, cfg, reach)
    clock.lap("normals")

    rng = np.random.default_rng(seed)
    budget = min(len(pts), max(16, int(np.ceil(cfg.max_seed_factor * n))))
    seeds = SeedSchedule(pts, max(16, int(np.ceil(cfg.spread_fraction * n))), budget, rng)
    n_fam, n_or = len(cfg.hand_axes), cfg.n_orientations
    theta = np.linspace(0.0, 2 * np.pi, n_or, endpoint=False)
    cos_t, sin_t = np.cos(theta)[:, None], np.sin(theta)[:, None]
    cap = cfg.max_per_seed or n_fam * n_or
    clock.lap("frames")

    poses, quality, seed_ids = [], [], []
    n_found = n_hyp = 0
    pending = None  # candidates (seed ids, origins, axes, targets) not re-tested yet
    pass_rate = 1.0  # of re-tested candidates
    per_seed, n_cand = float(cap), 0  # candidates per seed so far
    while n_found < n:
        if pending is None or len(pending[0]) == 0:
            need = n - n_found
            batch = int(np.clip(np.ceil(need / max(per_seed * pass_rate, 0.05) * 1.15), 4, cfg.batch_seeds))
            idx = seeds.next(batch)
            clock.lap("frames")
            if len(idx) == 0:
                break
            pending = _first_pass(cloud_, frame_normals, tree, idx, cfg, placer, hand, cos_t, sin_t, rng, seeds, clock)
            n_hyp += len(idx) * n_fam * n_or
            n_cand += len(pending[0])
            per_seed = n_cand / seeds.n_tried
            clock.lap("poses")
            if len(pending[0]) == 0:
                continue
        # re-test only as many candidates as should be needed
        sid, origin, axes, target, md = pending
        take = int(min(len(sid), np.ceil((n - n_found) / max(pass_rate, 0.2) * 1.1) + 4))
        pending = tuple(x[take:] for x in pending)
        sid, origin, axes, target, md = sid[:take], origin[:take], axes[:take], target[:take], md[:take]
        if cfg.align_jaws:
            axes = align_closing(axes, target)
        clock.lap("poses")
        owner, ok, depth, yc, q, _, _ = evaluate(cloud_.hands(origin, axes), placer, cfg, hand, clock, recentre=True, max_depth=md)
        n_hyp += take
        pass_rate = max(0.5 * pass_rate + 0.5 * float(ok.sum()) / take, 0.05)
        keep = owner[ok]
        axes, depth, yc, q = axes[keep], depth[ok], yc[ok], q[ok]
        pose = np.zeros((len(axes), 4, 4))
        pose[:, :3, :3] = np.swapaxes(axes, 1, 2)
        pose[:, :3, 3] = origin[keep] + depth[:, None] * axes[:, 0] + yc[:, None] * axes[:, 1]
        pose[:, 3, 3] = 1.0
        k = min(len(pose), n - n_found)
        poses.append(pose[:k])
        quality.append(q[:k])
        seed_ids.append(sid[keep][:k])
        n_found += k
        clock.lap("poses")

    timings["total"] = time.perf_counter() - t_start
    if n_found == 0:
        raise NoGraspsError(
            f"no collision-free antipodal grasp found on the cloud ({len(pts)} points, {seeds.n_tried} seeds): "
            "is it one object, in metres, smaller than the hand opening somewhere?"
        )
    return GraspSamples(
        poses=np.concatenate(poses),
        quality=np.concatenate(quality),
        seeds=np.concatenate(seed_ids),
        timings=timings,
        n_seeds=seeds.n_tried,
        n_hypotheses=n_hyp,
    )


def _first_pass(cloud: PreparedCloud, frame_normals, tree, idx, cfg, placer, hand, cos_t, sin_t, rng, seeds: SeedSchedule, clock):
    """Test all hands (hand axes x orientations, each at its deepest collision-free depth and at
    the shallower ``shallow_tips`` depths) of the seeds ``idx`` at once; returns the kept
    candidates ``(seed ids (K,), origins (K, 3), axes (K, 3, 3), targets (K, 3), max depths (K,))``
    in seed order, at most ``max_per_seed`` per seed (best quality first)."""
    pts = cloud.pts
    S, F, O = len(idx), len(cfg.hand_axes), len(cos_t)
    n, b, a = local_frames(frame_normals, tree, pts[idx], cfg, rng)
    U, V, Hx = family_frames(n, b, a, cfg.hand_axes)
    P = np.repeat(pts[idx], F, axis=0)  # (G, 3), G = S * F, group g = seed * F + family
    clock.lap("frames")
    g, p, du, dv, z = cloud.slab_pairs(P, Hx, U, V)
    G, M = len(P), len(g)
    starts_g, _ = segments(np.bincount(g, minlength=G))
    c, s = cos_t.astype(np.float32), sin_t.astype(np.float32)  # (O, 1)
    X = (-c * du - s * dv).ravel()  # hand h = o * G + g sees the (o, m) block
    Y = (-c * dv + s * du).ravel()
    starts = (np.arange(O)[:, None] * M + starts_g[None]).ravel()
    hid = (np.arange(O)[:, None] * G + g[None]).ravel()
    W32 = [W.astype(np.float32) for W in (U, V, Hx)]
    cf, sf = c[:, 0], s[:, 0]
    small = O * M < 2**31  # int32 division is much faster than int64

    def split(el):
        return np.divmod(el.astype(np.int32), np.int32(M)) if small else np.divmod(el, M)

    def gather(el):  # normals of the few elements that need them, in the hand frame
        o, mm = split(el)
        nr, gm = cloud.nrm32[p[mm]], g[mm]
        a, b, nh = (np.einsum("mi,mi->m", nr, W[gm]) for W in W32)
        co, so = cf[o], sf[o]
        return np.stack([-co * a - so * b, -co * b + so * a, nh]), cloud.trusted[p[mm]]

    def take_z(el):
        return z[split(el)[1]]

    hands = Hands(X, Y, starts, hid, gather, take_z)
    owner, ok, dv_, _, q, target, shallow = evaluate(hands, placer, cfg, hand, clock, recentre=False, tips=cfg.shallow_tips)
    # variant -> (orientation o, group g, seed); order candidates by seed, then quality
    o_v, g_v = np.divmod(owner, G)
    s_v = g_v // F
    seeds.report(idx, np.bincount(s_v[ok], minlength=S) > 0)
    cap = cfg.max_per_seed or len(owner)
    k = np.flatnonzero(ok)
    order = k[np.lexsort((-q[k], s_v[k]))]  # by seed, best quality first (stable on ties)
    sv = s_v[order]
    first = np.searchsorted(sv, sv, side="left")
    order = order[np.arange(len(order)) - first < cap]
    gi, oi = g_v[order], o_v[order]
    ct, st = cos_t[oi, 0][:, None], sin_t[oi, 0][:, None]
    axes = np.stack([-ct * U[gi] - st * V[gi], -ct * V[gi] + st * U[gi], Hx[gi]], axis=1)
    max_depth = np.where(shallow[order], dv_[order], np.inf)
    return idx[s_v[order]], P[gi], axes, target[order], max_depth
