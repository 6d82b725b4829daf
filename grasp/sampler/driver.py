"""The sampler's driver: :func:`sample_grasps` schedules seeds in batches, runs the stages on all
their hands at once, re-tests the kept candidates after turning their jaws onto the contact
normals, and assembles the poses (see :mod:`grasp.sampler` for the method)."""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from grasp.errors import CloudError, NoGraspsError
from grasp.geometry import DEFAULT_HAND, HandGeometry
from grasp.sampler import kernels, tabletop
from grasp.sampler.collision import Hands, Placer, PreparedCloud
from grasp.sampler.config import STAGES, GraspSamples, SamplerConfig
from grasp.sampler.evaluate import evaluate
from grasp.sampler.normals import (
    estimate_normals,
    family_frames,
    local_frames,
    normal_reliability,
    refine_normals,
)
from grasp.sampler.ragged import segments, take_rows
from grasp.sampler.seeds import SeedSchedule
from grasp.sampler.table import Table, TableTerms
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
    table: np.ndarray | None = None,
    viewpoint: np.ndarray | None = None,
    capture: np.ndarray | None = None,
) -> GraspSamples:
    """Sample up to ``n`` collision-free antipodal grasps on an object cloud.

    cloud:   ``(N, 3)`` or ``(N, 6)`` float, metres, one object (remove the table first).
    normals: optional ``(N, 3) float`` surface normals (any sign); estimated with open3d if None.
    table:   optional ``(4,) float`` support plane ``(a, b, c, d)`` the object stands on (e.g. the
             plane :func:`grasp.scene.remove_plane` removed): it stays an obstacle (hands keep
             ``config.table_clearance`` above it, and do not come up through it), seeds lie above
             the clearance, and the table's hand families (``config.table_hand_axes``: level
             fingers from the side, straight down onto low parts) are tried as well.
    viewpoint: optional ``(3,)`` or ``(V, 3) float`` centre(s) of the camera(s) that took a
             single-view (or few-view) ``cloud``, with ``table``: the hidden side is completed by
             mirror symmetry (:mod:`grasp.sampler.completion`) before sampling; grasps may then
             hold it (``GraspSamples.completed`` has the added points; ``seeds`` >= N index them),
             and hands must stay out of the unseen space beneath the object.
    capture: optional ``(M, 3+) float``, with ``viewpoint``: the whole capture the object was cut
             from (every return, the table's included): what the cameras saw, e.g. parts of the
             object the segmentation dropped; default the cloud itself.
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

    if normals is not None:
        normals = np.asarray(normals, float)
        if normals.shape != pts.shape or not np.all(np.isfinite(normals)):
            raise CloudError(f"normals must be a finite ({len(pts)}, 3) array, got shape {normals.shape}")
        normals = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    tab = completed = vis = vis_grid = wall = None
    allowed = None
    if table is not None:  # the support plane, the hidden side, the seen space (grasp.sampler.tabletop)
        top = tabletop.prepare(pts, normals, table, viewpoint, cfg, hand, seed, capture)
        pts, normals, tab, vis, vis_grid = top.pts, top.normals, top.table, top.visibility, top.grid
        completed = top.added if (top.kind != tabletop.OBSERVED).any() else None
        wall = top.kind == tabletop.WALL
        # seeds: observed points above the clearance (what the completion adds is only touched)
        allowed = (tab.heights >= cfg.table_clearance) & (top.kind == tabletop.OBSERVED)
        if not allowed.any():
            raise NoGraspsError(f"no point of the cloud lies {cfg.table_clearance * 1000:.0f} mm above the table: nothing to grasp")
    elif viewpoint is not None:
        raise ValueError("a viewpoint needs the table plane too (table=...): the completion mirrors about vertical planes")
    if normals is None:
        normals = estimate_normals(pts, cfg.normal_neighbours)
    tree = cKDTree(pts)
    if cfg.refine_normals:
        normals = refine_normals(pts, normals, tree, k=cfg.refine_neighbours, tol=cfg.layer_tolerance)
        if wall is not None and wall.any():  # walls keep their level normals
            normals[wall] = top.normals[wall]
    frame_normals = normals
    if cfg.contact_neighbours and cfg.contact_neighbours != cfg.normal_neighbours and not cfg.refine_normals:
        normals = estimate_normals(pts, cfg.contact_neighbours)
    trusted = normal_reliability(pts, normals, tree, min_agreement=cfg.edge_agreement)
    placer = Placer(hand, cfg)
    reach = (hand.tip_x + hand.finger_depth + 2 * cfg.margin, placer.y_max + cfg.bin_size)
    skirt = (top.skirt_depth, tab.normal) if tab is not None and top.skirt_depth is not None else (None, None)
    cloud_ = PreparedCloud(pts, normals, trusted, hand, cfg, reach, *skirt)
    clock.lap("normals")

    rng = np.random.default_rng(seed)
    budget = min(len(pts), max(16, int(np.ceil(cfg.max_seed_factor * n))))
    seeds = SeedSchedule(pts, max(16, int(np.ceil(cfg.spread_fraction * n))), budget, rng, allowed)
    families = cfg.hand_axes + (cfg.table_hand_axes if tab is not None else ())
    n_fam, n_or = len(families), cfg.n_orientations
    theta = np.linspace(0.0, 2 * np.pi, n_or, endpoint=False)
    cos_t, sin_t = np.cos(theta)[:, None], np.sin(theta)[:, None]
    cap = cfg.max_per_seed or n_fam * n_or
    clock.lap("frames")

    poses, quality, seed_ids = [], [], []
    state = {"found": 0, "hyp": 0}
    n_total = n

    def run_stage(cfg, cos_t, sin_t, seeds, where=None, limit=None):  # sample until n (limit) are found or the seeds run out
        cloud_s, frame_s, tree_s, index = where or (cloud_, frame_normals, tree, None)
        n = n_total if limit is None else min(limit, n_total)
        n_found, n_hyp = state["found"], state["hyp"]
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
                pending = _first_pass(cloud_s, frame_s, tree_s, idx, cfg, placer, hand, cos_t, sin_t, rng, seeds, clock,
                                      families, tab, None if vis is None else (vis, vis_grid))
                n_hyp += len(idx) * n_fam * len(cos_t)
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
            owner, ok, depth, yc, q, _, _, ext = evaluate(cloud_s.hands(origin, axes, table=tab), placer, cfg, hand, clock,
                                                          recentre=True, max_depth=md, extents=True)
            n_hyp += take
            keep = owner[ok]
            axes, depth, yc, q = axes[keep], depth[ok], yc[ok], q[ok]
            pose = np.zeros((len(axes), 4, 4))
            pose[:, :3, :3] = np.swapaxes(axes, 1, 2)
            pose[:, :3, 3] = origin[keep] + depth[:, None] * axes[:, 0] + yc[:, None] * axes[:, 1]
            pose[:, 3, 3] = 1.0
            if vis is not None:  # hands in the space no camera saw may hit what it hides
                seen = ~vis.hands_hidden(pose, vis_grid, ext[ok], hand)
                pose, q, keep = pose[seen], q[seen], keep[seen]
            pass_rate = max(0.5 * pass_rate + 0.5 * float(len(pose)) / take, 0.05)
            k = min(len(pose), n - n_found)
            poses.append(pose[:k])
            quality.append(q[:k])
            seed_ids.append(sid[keep][:k] if index is None else index[sid[keep][:k]])
            n_found += k
            clock.lap("poses")
        state["found"], state["hyp"] = n_found, n_hyp

    run_stage(cfg, cos_t, sin_t, seeds)
    if tab is not None and state["found"] < min(n, cfg.widen_below) and cfg.widen_seed_factor > 0:
        # few found (a bowl's slanted walls, thin parts): widen the search once, on the sparse parts
        # of the object first: the orientations between the first ones, more shallow depths (the
        # fingertips), a fresh seed budget spread over the parts with the fewest grasps so far
        half = np.pi / n_or
        theta2 = np.linspace(0.0, 2 * np.pi, n_or * cfg.widen_orientations, endpoint=False) + half / cfg.widen_orientations
        wide = replace(cfg, shallow_tips=tuple(sorted(set(cfg.shallow_tips) | set(cfg.widen_tips))))
        sparse = allowed
        if poses and sum(len(p) for p in poses):
            near = cKDTree(np.concatenate(poses)[:, :3, 3]).query(pts, distance_upper_bound=cfg.widen_crowd)[0]
            sparse = allowed & ~np.isfinite(near)
            if sparse.sum() < 16:
                sparse = allowed
        budget2 = min(int(sparse.sum()), max(16, int(np.ceil(cfg.widen_seed_factor * n))))
        seeds2 = SeedSchedule(pts, max(16, int(np.ceil(cfg.spread_fraction * n))), budget2, rng, sparse)
        clock.lap("frames")
        run_stage(wide, np.cos(theta2)[:, None], np.sin(theta2)[:, None], seeds2)
        seeds.n_tried += seeds2.n_tried
        mirrored = top.kind == tabletop.MIRRORED
        if state["found"] < cfg.widen_below // 4 and mirrored.any():
            # still almost nothing: the symmetry may be wrong (its phantom points block the hands);
            # once more on what was seen (and the walls, and the skirts as contacts whatever the
            # fingers span: skirt_span refuses some good hands too), in the space the cameras saw free
            real = np.flatnonzero(~mirrored)
            pts3, nrm3, frm3 = pts[real], normals[real], frame_normals[real]
            cloud3 = PreparedCloud(pts3, nrm3, trusted[real], hand, cfg, reach)
            if vis is not None:
                vis.set_mirror([])
            seeds3 = SeedSchedule(pts3, max(16, int(np.ceil(cfg.spread_fraction * n))), budget2, rng, allowed[real])
            clock.lap("frames")
            run_stage(wide, np.cos(theta2)[:, None], np.sin(theta2)[:, None], seeds3, (cloud3, frm3, cKDTree(pts3), real))
            seeds.n_tried += seeds3.n_tried
    n_before_edges = state["found"]
    if tab is not None and top.edges is not None and len(top.edges) and state["found"] < n:
        # last: the edges of low plates (their unseen thickness), seeded where no grasp holds yet
        sparse = allowed
        if seed_ids and sum(len(s) for s in seed_ids):
            near = cKDTree(pts[np.concatenate(seed_ids)]).query(pts, distance_upper_bound=cfg.widen_crowd)[0]
            sparse = allowed & ~np.isfinite(near)
        if sparse.any():
            E = len(top.edges)
            pts4 = np.concatenate([pts, top.edges])
            nrm4 = np.concatenate([normals, top.edge_normals])
            frm4 = np.concatenate([frame_normals, top.edge_normals])
            cloud4 = PreparedCloud(pts4, nrm4, np.concatenate([trusted, np.ones(E, bool)]), hand, cfg, reach,
                                   None if skirt[0] is None else np.concatenate([skirt[0], np.full(E, np.nan)]), skirt[1])
            budget4 = min(int(sparse.sum()), max(16, int(np.ceil(cfg.widen_seed_factor * n))))
            seeds4 = SeedSchedule(pts4, max(16, int(np.ceil(cfg.spread_fraction * n))), budget4, rng,
                                  np.concatenate([sparse, np.zeros(E, bool)]))
            clock.lap("frames")
            # seeds are cloud points (index < len(pts)): their ids need no mapping
            # up to edge_grasps more, or up to a quarter of widen_below in all where the others found fewer
            limit = max(state["found"] + cfg.edge_grasps, cfg.widen_below // 4)
            run_stage(cfg, cos_t, sin_t, seeds4, (cloud4, frm4, cKDTree(pts4), None), limit=limit)
            seeds.n_tried += seeds4.n_tried
    n_found, n_hyp = state["found"], state["hyp"]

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
        completed=completed,
        from_edges=np.arange(n_found) >= n_before_edges,
    )


def _first_pass(cloud: PreparedCloud, frame_normals, tree, idx, cfg, placer, hand, cos_t, sin_t, rng, seeds: SeedSchedule, clock,
                families, table: Table | None = None, visibility=None):
    """Test all hands (hand axes x orientations, each at its deepest collision-free depth and at
    the shallower ``shallow_tips`` depths) of the seeds ``idx`` at once; returns the kept
    candidates ``(seed ids (K,), origins (K, 3), axes (K, 3, 3), targets (K, 3), max depths (K,))``
    in seed order, at most ``max_per_seed`` per seed (best quality first). ``families``: the hand
    axes (``cfg.hand_axes``, then the table's ones when a ``table`` is given); ``visibility``:
    ``(Visibility, hand grid)`` to drop hands in the unseen space, or None."""
    pts = cloud.pts
    S, F, O = len(idx), len(families), len(cos_t)
    n, b, a = local_frames(frame_normals, tree, pts[idx], cfg, rng)
    U, V, Hx = family_frames(n, b, a, cfg.hand_axes)
    if table is not None and len(families) > len(cfg.hand_axes):
        F0 = len(cfg.hand_axes)
        tu, tv, th = table.family_frames(n, a, families[F0:], rng)
        U, V, Hx = (np.concatenate([W.reshape(S, F0, 3), T], axis=1).reshape(-1, 3) for W, T in ((U, tu), (V, tv), (Hx, th)))
    P = np.repeat(pts[idx], F, axis=0)  # (G, 3), G = S * F, group g = seed * F + family
    clock.lap("frames")
    G = len(P)
    c, s = cos_t.astype(np.float32), sin_t.astype(np.float32)  # (O, 1)
    W32 = [W.astype(np.float32) for W in (U, V, Hx)]
    cf, sf = c[:, 0], s[:, 0]
    terms, hh = None, None
    if table is None:
        g, p, du, dv, z = cloud.slab_pairs(P, Hx, U, V)
        M = len(g)
        counts_g = np.bincount(g, minlength=G)
        starts_g, _ = segments(counts_g)
        X = (-c * du - s * dv).ravel()  # hand h = o * G + g sees the (o, m) block
        Y = (-c * dv + s * du).ravel()
        starts = (np.arange(O)[:, None] * M + starts_g[None]).ravel()
        hid = (np.arange(O)[:, None] * G + g[None]).ravel()
        small = O * M < 2**31  # int32 division is much faster than int64

        def split(el):
            return np.divmod(el.astype(np.int32), np.int32(M)) if small else np.divmod(el, M)

        def take_z(el):
            return z[split(el)[1]]
    else:  # only the hands the table leaves room for (h = o * G + g: x = -c U - s V, y = -c V + s U, z = Hx)
        hh, terms = _table_room(table, P, U, V, Hx, cos_t, sin_t, placer, hand)
        if len(hh) and cfg.screen_stride > 1:  # hands a subset of the points blocks are blocked (exact)
            sub = np.union1d(np.arange(0, len(pts), cfg.screen_stride), idx)  # the seeds: every hand sees one
            groups = np.unique(hh % G)
            g, _, du, dv, _ = cloud.slab_pairs(P[groups], Hx[groups], U[groups], V[groups], reach=True, points=sub)
            X, Y, starts, hid, _, _ = _hand_coordinates(hh, groups[g], du, dv, G, cf, sf)
            alive = ~np.isnan(placer.best_offsets(Hands(X, Y, starts, hid, None, None, terms)))
            hh, terms = hh[alive], terms.take(alive)
        if len(hh) == 0:
            seeds.report(idx, np.zeros(S, bool))
            return np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros(0)
        groups = np.unique(hh % G)  # only the slabs of groups with a hand left
        g, p, du, dv, z = cloud.slab_pairs(P[groups], Hx[groups], U[groups], V[groups], reach=True)
        g = groups[g]
        X, Y, starts, hid, m_el, bounds = _hand_coordinates(hh, g, du, dv, G, cf, sf)
        du = dv = None

        def split(el):
            return np.searchsorted(bounds, el, side="right") - 1, m_el[el]

        def take_z(el):
            return z[m_el[el]]

    def gather(el):  # normals of the few elements that need them, in the hand frame
        o, mm = split(el)
        nr, gm = take_rows(cloud.nrm32, p[mm]), g[mm]
        a, b, nh = (np.einsum("mi,mi->m", nr, take_rows(W, gm)) for W in W32)
        co, so = cf[o], sf[o]
        return np.stack([-co * a - so * b, -co * b + so * a, nh]), cloud.trusted[p[mm]], cloud.outline_shift(p[mm], Hx[gm])

    z_source = (z, None, M) if table is None else (z, m_el, 0)  # take_z, for the compiled loops
    hands = Hands(X, Y, starts, hid, gather, take_z, terms, z_source)
    owner, ok, dv_, yc_, q, target, shallow, ext_ = evaluate(hands, placer, cfg, hand, clock, recentre=False,
                                                            tips=cfg.shallow_tips, extents=True)
    if hh is not None:
        owner = hh[owner]
    # variant -> (orientation o, group g, seed); order candidates by seed, then quality
    o_v, g_v = np.divmod(owner, G)
    s_v = g_v // F
    cap = cfg.max_per_seed or len(owner)

    def ranked(k, limit):  # ok variants by seed, best quality first (stable on ties), at most limit per seed
        order = k[np.lexsort((-q[k], s_v[k]))]
        sv = s_v[order]
        return order[np.arange(len(order)) - np.searchsorted(sv, sv, side="left") < limit]

    if visibility is None:
        seeds.report(idx, np.bincount(s_v[ok], minlength=S) > 0)
        order = ranked(np.flatnonzero(ok), cap)
    else:  # hands in the unseen space may hit what it hides: test the best few per seed
        k = ranked(np.flatnonzero(ok), 2 * cap)
        ck, sk = cos_t[o_v[k], 0][:, None], sin_t[o_v[k], 0][:, None]
        gk = g_v[k]
        x, y = -ck * U[gk] - sk * V[gk], -ck * V[gk] + sk * U[gk]
        pose = np.zeros((len(k), 4, 4))
        pose[:, :3, 0], pose[:, :3, 1], pose[:, :3, 2] = x, y, Hx[gk]
        pose[:, :3, 3] = P[gk] + dv_[k, None] * x + yc_[k, None] * y
        k = k[~visibility[0].hands_hidden(pose, visibility[1], ext_[k], hand)]
        seeds.report(idx, np.bincount(s_v[k], minlength=S) > 0)
        order = ranked(k, cap)
    gi, oi = g_v[order], o_v[order]
    ct, st = cos_t[oi, 0][:, None], sin_t[oi, 0][:, None]
    axes = np.stack([-ct * U[gi] - st * V[gi], -ct * V[gi] + st * U[gi], Hx[gi]], axis=1)
    max_depth = np.where(shallow[order], dv_[order], np.inf)
    return idx[s_v[order]], P[gi], axes, target[order], max_depth


def _table_room(table: Table, P, U, V, Hx, cos_t, sin_t, placer: Placer, hand: HandGeometry):
    """The hands (``h = o * G + g``: orientation ``o`` of ``cos_t, sin_t`` ``(O, 1)``, group ``g``
    at ``P`` ``(G, 3)`` with axes ``U, V, Hx``) for which the table leaves room to hold the seed
    between the jaws at some lateral offset: ``(ids (K,) ascending, their TableTerms)``."""
    O, G = len(cos_t), len(P)
    c64, s64 = cos_t[:, 0][:, None, None], sin_t[:, 0][:, None, None]
    hx = (-c64 * U[None] - s64 * V[None]).reshape(-1, 3)
    hy = (-c64 * V[None] + s64 * U[None]).reshape(-1, 3)
    terms = table.terms(np.tile(P, (O, 1)), hx, hy, np.tile(Hx, (O, 1)))
    reach = np.float32(-hand.palm_x)  # the seed stays between the jaws: depth within +-reach
    room = np.zeros(O * G, bool)
    for yc in (placer.offsets.min(), placer.offsets.max()):
        lo, hi = terms.limits(np.full(O * G, yc, np.float32))
        room |= (np.minimum(hi, reach) >= np.maximum(lo, -reach))
    hh = np.flatnonzero(room)
    return hh, terms.take(hh)


def _hand_coordinates(hh, g, du, dv, G: int, cf, sf):
    """Flat coordinates of the hands ``hh`` ``(H,)`` (ascending ``o * G + group``) from the slab
    elements of their groups (``g (M,)`` ascending group ids, ``du, dv (M,)`` in-plane
    coordinates; every hand's group has one): ``X, Y (T,) float32``, ``starts (H,)``, ``hid
    (T,)``, ``m_el (T,)`` (the slab element of each), ``bounds (O + 1,)`` (the element range of
    each orientation of ``cf, sf`` ``(O,)``)."""
    O = len(cf)
    if kernels.enabled():
        X, Y, starts, hid, m_el = kernels.hand_points(hh, G, g, du, dv, cf, sf)
        o_h = hh // G
        bounds = np.concatenate([starts, [len(hid)]])[np.searchsorted(o_h, np.arange(O + 1))]
        return X, Y, starts, hid, m_el, bounds
    counts_g = np.bincount(g, minlength=G)
    starts_g, _ = segments(counts_g)
    o_h, g_h = np.divmod(hh, G)
    cnt = counts_g[g_h]
    starts, hid = segments(cnt)
    m_el = np.repeat(starts_g[g_h] - starts, cnt) + np.arange(len(hid))
    dum, dvm = du[m_el], dv[m_el]
    # hands come orientation by orientation: one block of elements per orientation
    bounds = np.concatenate([starts, [len(hid)]])[np.searchsorted(o_h, np.arange(O + 1))]
    X, Y = np.empty_like(dum), np.empty_like(dum)
    for o in range(O):
        b0, b1 = bounds[o], bounds[o + 1]
        X[b0:b1] = -cf[o] * dum[b0:b1] - sf[o] * dvm[b0:b1]
        Y[b0:b1] = -cf[o] * dvm[b0:b1] + sf[o] * dum[b0:b1]
    return X, Y, starts, hid, m_el, bounds
