"""Antipodal 6-DOF grasp sampling on object point clouds (GPD / agile_grasp style), vectorised.

Seeds are surface points, the first ones spread out by farthest point sampling, the later ones
drawn preferably next to seeds that gave grasps, the least crowded by successful seeds first
(adaptive: a pan's wide body stops eating the seed budget once its handle and rim are known to
work, and a small handle is not drowned by the body's many successes). Seeds are processed in batches; every
numpy call works on all hands of a batch at once (flat, hand-after-hand arrays of the points
each hand sees, reduced per hand with ``ufunc.reduceat``):

1. **frame**: the normals of a seed's neighbours give a local frame: the surface normal ``n``
   (largest eigenvector of ``sum n_i n_i^T``), the curvature axis ``a`` (smallest: the direction
   the normals vary least, e.g. along a handle) and the binormal ``b = a x n``; flat patches get
   a random tangent axis;
2. **orientations**: for each hand axis of ``SamplerConfig.hand_axes`` (default the curvature
   axis *and* the binormal, as GPD 2's ``hand_axes``; the second one finds the grasps that
   straddle a rim or a wall from above) hands with that height axis and ``n_orientations``
   approach directions all around it (normal signs from a cloud are unreliable);
3. **collision**: in the slab of points the fingers sweep, every lateral finger placement is
   pushed along the approach as deep as fingers and palm stay free of points (the approach
   corridor behind the hand must be free too), via a per-hand histogram of the nearest point
   per 2 mm lateral bin and sliding-window minima; the deepest placement that still has the
   seed between the jaws is kept, and also shallower copies with the finger tips
   ``SamplerConfig.shallow_tips`` past the seed (collision-free too): where the deepest hand
   closes on a body behind a thin part (a mug handle, a rim), these hold the thin part alone;
   only the closing-region points near each jaw's extreme are gathered for the next step (the
   deepest hand's closing region is scanned once, the shallower copies' are subsets of it). The
   palm face and the fingers' height are checked with wider margins (``palm_margin``,
   ``height_margin``) than the finger faces: the gaps of a random cloud are widest under them;
4. **antipodal** (on the contact *patch*, not single points): the closing region grown by the
   collision margin (a surface clipped by the jaw's edge counts) gives each jaw's first-touch
   points; normals are re-fitted on each point's own surface layer (thin walls and blades);
   each jaw needs ``min_contacts`` contacts inside the friction cone, at least
   ``first_touch_fraction`` of the points within ``first_touch`` of its extreme inside the
   ``first_touch_deg`` cone (a tilted box face or a protruding corner fails here), and the line
   between the two contact patches must lie in the cone (optional, off by default: distrust
   normals whose neighbours disagree, ``edge_agreement``, and require ``min_cone_fraction`` of
   each band inside the cone);
5. **poses**: at most ``max_per_seed`` hands per seed are kept (best quality first); only those
   get their closing axis turned onto the mean contact normal, then are placed (re-centred on
   what they hold) and tested again from scratch; sampling stops once ``n`` grasps are found.

Poses follow :mod:`grasp.geometry` (approach +x, closing y). Everything is deterministic for a
given ``seed``. Quality in [0, 1] measures how well the contact normals align with the closing
direction (1: perfectly antipodal). ``GraspSamples.timings`` accounts for all the time spent,
split over ``STAGES`` (their sum is ``"total"`` up to microseconds).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from grasp.errors import CloudError, NoGraspsError
from grasp.geometry import DEFAULT_HAND, HandGeometry, positions
from grasp.scene import check_object_extent, validate_cloud

__all__ = [
    "SamplerConfig",
    "GraspSamples",
    "sample_grasps",
    "select",
    "farthest_point_order",
    "estimate_normals",
    "normal_reliability",
    "refine_normals",
    "STAGES",
]

#: Stages of :attr:`GraspSamples.timings`: normal estimation (and edge detection), seed
#: scheduling and local frames, collision-free placement, antipodal tests, and the rest
#: (per-seed selection, jaw alignment, pose assembly).
STAGES = ("normals", "frames", "collision", "antipodal", "poses")
HAND_AXES = ("curvature", "binormal", "normal")

_BIG = np.float32(1e3)  # added to masked-out coordinates (metres) before a min / max reduction
_F = np.float32


@dataclass(frozen=True)
class SamplerConfig:
    """Tuning of :func:`sample_grasps` (lengths in metres, angles in degrees)."""

    n_orientations: int = 12  # approach directions about each hand axis (full circle)
    hand_axes: tuple[str, ...] = ("curvature", "binormal")  # height axes tried (see HAND_AXES)
    offset_step: float = 0.006  # step of the lateral finger placements
    normal_neighbours: int = 20  # k of the k-NN normal estimation (local frames)
    contact_neighbours: int = 8  # k of the normals used in the antipodal test (0: the same; unused when refined)
    refine_normals: bool = True  # re-fit normals on each point's own surface layer (thin walls)
    refine_neighbours: int = 12
    layer_tolerance: float = 0.0015  # neighbours this far from the tangent plane are another layer
    frame_radius: float = 0.015  # neighbourhood of the local frame
    frame_neighbours: int = 32
    friction_deg: float = 15.0  # half angle of the friction cone (the mesh check uses 20)
    contact_band: float = 0.003  # points this close to a jaw's extreme are its contact patch
    first_touch: float = 0.0015  # points this close to a jaw's extreme touch it first
    first_touch_fraction: float = 0.5  # of the first-touch points: trusted and inside their cone
    first_touch_deg: float = 20.0  # cone of the first-touch points (the mesh check's friction cone)
    min_contacts: int = 3  # trusted contacts inside the friction cone, per jaw
    min_support: int = 10  # points between the jaws
    margin: float = 0.002  # the hand (and its closing region) is grown by this in the checks
    # the palm face and the fingers' height (z) are grown more: a random cloud leaves gaps of a few
    # millimetres between its points, which the wide palm face and the finger edges find (rims,
    # the wall-bottom corner of a pan); also makes the antipodal test see the surface just beyond
    # the jaws' edges (a tilted wall there is the first touch on the real object)
    palm_margin: float = 0.004  # (the larger of this and margin is used)
    height_margin: float = 0.003  # (likewise)
    bin_size: float = 0.002  # resolution of the lateral placement search
    corridor: float = 0.25  # points farther than this from the seed are ignored
    max_seed_factor: float = 3.0  # at most this many seeds per requested grasp
    spread_fraction: float = 0.25  # seeds spread by farthest point sampling, per requested grasp
    max_per_seed: int = 4  # grasps kept per seed (0: all that pass)
    batch_seeds: int = 48  # largest batch of seeds per vectorised step
    edge_agreement: float = 0.0  # neighbour normals must agree this much to be trusted (0: off)
    min_cone_fraction: float = 0.0  # of each jaw's trusted band points inside the cone
    align_jaws: bool = True  # turn the closing axis onto the contact normals before the final test
    shallow_tips: tuple[float, ...] = (0.015, 0.03)  # also test hands with the tips this far past the seed

    def __post_init__(self) -> None:
        if self.n_orientations < 1 or self.min_contacts < 1 or self.min_support < 1:
            raise ValueError("n_orientations, min_contacts and min_support must be positive")
        if not 0 < self.friction_deg < 90:
            raise ValueError(f"friction_deg must be in (0, 90), got {self.friction_deg}")
        if not self.hand_axes or any(a not in HAND_AXES for a in self.hand_axes):
            raise ValueError(f"hand_axes must be a non-empty subset of {HAND_AXES}, got {self.hand_axes!r}")
        if min(self.margin, self.palm_margin, self.height_margin) < 0:
            raise ValueError("margin, palm_margin and height_margin must be non-negative")
        if self.batch_seeds < 1 or self.max_per_seed < 0 or self.max_seed_factor <= 0:
            raise ValueError("batch_seeds must be positive, max_per_seed and max_seed_factor non-negative")


@dataclass
class GraspSamples:
    """Result of :func:`sample_grasps`; unpacks as ``poses, quality = result``.

    poses:   ``(K, 4, 4) float`` grasp poses in the cloud's frame (K <= n).
    quality: ``(K,) float`` in [0, 1], alignment of the contact normals with the closing axis.
    seeds:   ``(K,) int`` index of the cloud point each grasp was grown from.
    timings: seconds per stage (``STAGES``) plus ``"total"`` (wall clock of the whole call).
    n_seeds: seed points tried; ``n_hypotheses``: hands evaluated (first tests and re-tests).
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


def refine_normals(points: np.ndarray, normals: np.ndarray, tree, k: int = 12, tol: float = 0.0015, iterations: int = 2) -> np.ndarray:
    """``(N, 3) float`` normals re-fitted on each point's own surface layer: k-NN PCA restricted
    to the neighbours within ``tol`` metres of the current tangent plane. On thin walls and
    blades (a few millimetres, about the cloud's spacing) plain k-NN normals mix the two faces
    and come out tilted by tens of degrees; this keeps the face the point lies on."""
    k = min(int(k), len(points))
    _, idx = tree.query(points, k=k)
    d = points[idx] - points[:, None]  # (N, k, 3)
    n = normals
    for _ in range(iterations):
        w = (np.abs(np.einsum("nki,ni->nk", d, n)) <= tol).astype(float)[..., None]
        m = (w * d).sum(1) / np.maximum(w.sum(1), 1.0)
        c = (d - m[:, None]) * w
        _, v = np.linalg.eigh(np.einsum("nki,nkj->nij", c, c))
        n_new = v[:, :, 0]
        few = w[:, :, 0].sum(1) < 4  # too few points on the layer: keep the previous normal
        n = np.where(few[:, None], n, n_new)
    return n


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


def normal_reliability(points: np.ndarray, normals: np.ndarray, tree, k: int = 8, min_agreement: float = 0.97) -> np.ndarray:
    """``(N,) bool``: points whose ``k`` nearest neighbours have consistent normals (not on a
    sharp edge or corner, where estimated normals are blends of the faces). The agreement is the
    largest eigenvalue of the mean ``n n^T`` (1: all parallel, sign ignored)."""
    if min_agreement <= 0:
        return np.ones(len(points), bool)
    _, idx = tree.query(points, k=min(k, len(points)))
    nb = normals[idx]
    cov = np.einsum("nki,nkj->nij", nb, nb) / nb.shape[1]
    return np.linalg.eigvalsh(cov)[:, 2] >= min_agreement


def _local_frames(normals, tree, centres, cfg: SamplerConfig, rng):
    """Normal ``n``, binormal ``b`` and curvature axis ``a`` at ``centres`` ``(S, 3)``, each
    ``(S, 3) float``."""
    k = min(cfg.frame_neighbours, len(normals))
    _, idx = tree.query(centres, k=k, distance_upper_bound=cfg.frame_radius)
    padded = np.vstack([normals, np.zeros((1, 3))])  # missing neighbours index len(normals)
    nb = padded[np.minimum(idx, len(normals))].reshape(len(centres), k, 3)
    cov = np.einsum("ski,skj->sij", nb, nb)
    w, v = np.linalg.eigh(cov)
    n = v[:, :, 2]
    a = v[:, :, 0].copy()
    flat = (w[:, 1] - w[:, 0]) < 0.02 * np.maximum(w[:, 2], 1e-12)
    if flat.any():  # no preferred axis: a random tangent direction
        r = rng.normal(size=(int(flat.sum()), 3))
        r -= np.sum(r * n[flat], axis=1, keepdims=True) * n[flat]
        a[flat] = r / np.linalg.norm(r, axis=1, keepdims=True)
    b = np.cross(a, n)
    return n, b, a


def _project(axes: np.ndarray, PT: np.ndarray) -> np.ndarray:
    """``(K, N) float32`` coordinates ``axes (K, 3) . points`` of the points ``PT (3, N)``.

    Written out instead of ``axes @ PT``: with an inner dimension of 3 a BLAS call gains nothing,
    and a multi-threaded BLAS on a loaded machine spends more time waiting for its threads than
    computing (measured: half the sampler's time on 2 busy cores)."""
    out = axes[:, 0:1] * PT[0]
    out += axes[:, 1:2] * PT[1]
    out += axes[:, 2:3] * PT[2]
    return out


def _segments(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts ``(H,)`` and owner ids ``(T,)`` of consecutive segments of ``counts`` ``(H,)`` (> 0)."""
    starts = np.cumsum(counts) - counts
    return starts, np.repeat(np.arange(len(counts)), counts)


def _seg_min(v, starts):
    return np.minimum.reduceat(v, starts)


def _seg_max(v, starts):
    return np.maximum.reduceat(v, starts)


def _seg_count(mask, starts):
    return np.add.reduceat(mask, starts, dtype=np.int64)


def _seg_sum(v, starts):
    return np.add.reduceat(v, starts, dtype=np.float64)


@dataclass
class _Hands:
    """The points seen by ``H`` hands, flat, hand after hand (every hand sees at least one).

    X, Y: ``(T,) float32`` approach and closing coordinates relative to the hand's seed; starts
    ``(H,)``, hid ``(T,)``. What only the antipodal test needs (height z, normals in the hand frame,
    trust) is gathered for the few elements that need it: ``take_z(el) -> (k,)`` and
    ``take(el) -> (N (3, k), trusted (k,))``.
    """

    X: np.ndarray
    Y: np.ndarray
    starts: np.ndarray
    hid: np.ndarray
    gather: object
    take_z: object

    @property
    def n_hands(self) -> int:
        return len(self.starts)

    def take(self, el: np.ndarray):
        return self.gather(el)


class _Placer:
    """Lateral finger placement and depth search in the hand's slab, for one hand geometry."""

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
        c = self.offsets

        def window(a, b):  # first and last bin touching [a, b] (conservative at the borders)
            t = (hi[None] >= a[:, None]) & (lo[None] <= b[:, None])
            return t.argmax(1), self.n_bins - 1 - t[:, ::-1].argmax(1)

        self.win_c = window(c - self.inner, c + self.inner)
        self.win_f = (window(c - self.outer, c - self.inner), window(c + self.inner, c + self.outer))
        widths = [w[1] - w[0] + 1 for w in (self.win_c, *self.win_f)]
        self.levels = int(np.floor(np.log2(max(int(np.max(x)) for x in widths))))

    def _window_min(self, table: list, win) -> np.ndarray:
        """``(H, L)`` minima of the histogram over each offset's bin window (sparse table)."""
        a, b = win
        k = np.floor(np.log2(b - a + 1)).astype(int)
        out = np.empty((table[0].shape[0], len(a)), table[0].dtype)
        for lev in np.unique(k):
            j = np.flatnonzero(k == lev)
            t = table[lev]
            out[:, j] = np.minimum(t[:, a[j]], t[:, b[j] - (1 << lev) + 1])
        return out

    def best_offsets(self, hands: _Hands) -> np.ndarray:
        """``(H,) float``: for each hand the lateral offset allowing the deepest hand (NaN when
        none keeps the seed between the jaws)."""
        H, nb, cfg = hands.n_hands, self.n_bins, self.cfg
        # bins 1..nb are real; 0 and nb + 1 collect the points beyond the search range
        u = np.clip((hands.Y + _F(self.y_max + cfg.bin_size)) * _F(1.0 / cfg.bin_size), 0, nb + 1).astype(np.int32)
        u += hands.hid.astype(np.int32) * np.int32(nb + 2)
        hist = np.full(H * (nb + 2), _BIG, np.float32)
        np.minimum.at(hist, u, hands.X)
        table = [hist.reshape(H, nb + 2)[:, 1 : nb + 1]]
        for lev in range(1, self.levels + 1):
            s = 1 << (lev - 1)
            table.append(np.minimum(table[-1][:, :-s], table[-1][:, s:]))
        min_c = self._window_min(table, self.win_c)
        min_f = np.minimum(self._window_min(table, self.win_f[0]), self._window_min(table, self.win_f[1]))
        depth = self.depth(min_c, min_f)
        feasible = depth >= _F(-self.hand.tip_x)
        # deepest placement; among equally deep ones the most central
        score = np.where(feasible, depth - _F(1e-4) * np.abs(self.offsets).astype(np.float32), -np.inf)
        best = np.argmax(score, axis=1)
        out = self.offsets[best].astype(float)
        out[~feasible[np.arange(H), best]] = np.nan
        return out

    def depth(self, min_c: np.ndarray, min_f: np.ndarray) -> np.ndarray:
        """Deepest hand-origin x such that palm face and finger tips stay before the points."""
        m = self.cfg.margin
        pm = max(m, self.cfg.palm_margin)
        return np.minimum(min_c - _F(self.hand.palm_x + pm), min_f - _F(self.hand.tip_x + m))

    def place(self, hands: _Hands, yc: np.ndarray):
        """Exact placement for one lateral offset per hand ``yc`` ``(H,)``: returns the hand depth
        ``(H,) float``, lateral coordinates relative to the jaws' centre ``(T,) float32`` and
        ``(T,) bool`` outside the closing lane (the closing region, grown by the margin, is the
        rest up to ``depth + tip_x + margin``)."""
        rel = hands.Y - yc.astype(np.float32)[hands.hid]
        ar = np.abs(rel)
        out_c = ar >= _F(self.inner)
        min_c = _seg_min(np.where(out_c, _BIG, hands.X), hands.starts)
        min_f = _seg_min(np.where(out_c & (ar <= _F(self.outer)), hands.X, _BIG), hands.starts)
        return self.depth(min_c, min_f).astype(float), rel, out_c


def _antipodal(X, rel, Z, N, trusted, lo, hi, starts, hid, cfg: SamplerConfig):
    """Antipodal test on the contact patches of hands whose closing-region points (grown by the
    collision margin) are given flat, hand after hand: ``X, rel, Z (T,) float32`` approach, lateral
    (relative to the jaws' centre) and height coordinates, ``N (3, T)`` normals in the hand frame,
    ``trusted (T,) bool``; segments ``starts (H,)``, ``hid (T,)``.
    Returns ``ok (H,) bool``, ``quality (H,) float`` and ``target (H, 3) float``, the mean contact
    normal (hand frame, signed towards +y) that the closing axis should be aligned with.
    """
    st = starts
    cos_mu = np.cos(np.radians(cfg.friction_deg))
    left = rel <= lo + _F(cfg.contact_band)
    right = rel >= hi - _F(cfg.contact_band)
    ny = N[1]
    align = np.abs(ny)
    cone = (align >= _F(cos_mu)) & trusted
    gl, gr = left & cone, right & cone
    n_l, n_r = _seg_count(gl, st), _seg_count(gr, st)
    r_l, r_r = _seg_count(left & trusted, st), _seg_count(right & trusted, st)
    ok = (n_l >= cfg.min_contacts) & (n_r >= cfg.min_contacts)
    ok &= (n_l >= cfg.min_cone_fraction * r_l) & (n_r >= cfg.min_cone_fraction * r_r)
    # first touch: the points right at each jaw's extreme must be trusted and inside the cone
    tl = rel <= lo + _F(cfg.first_touch)
    tr = rel >= hi - _F(cfg.first_touch)
    cone_t = (align >= _F(np.cos(np.radians(cfg.first_touch_deg)))) & trusted
    ok &= _seg_count(tl & cone_t, st) >= cfg.first_touch_fraction * _seg_count(tl, st)
    ok &= _seg_count(tr & cone_t, st) >= cfg.first_touch_fraction * _seg_count(tr, st)
    with np.errstate(invalid="ignore", divide="ignore"):
        c_l = np.stack([_seg_sum(w * gl, st) / n_l for w in (X, rel, Z)], axis=1)
        c_r = np.stack([_seg_sum(w * gr, st) / n_r for w in (X, rel, Z)], axis=1)
        v = c_r - c_l
        width = v[:, 1]
        line_ok = (width <= 2 * cfg.contact_band) | (width / np.linalg.norm(v, axis=1) >= cos_mu)
        ok &= line_ok
        score = np.clip((align - _F(cos_mu)) / _F(1.0 - cos_mu), 0.0, 1.0) * trusted
        q_l = _seg_sum(score * left, st) / np.maximum(r_l, 1)
        q_r = _seg_sum(score * right, st) / np.maximum(r_r, 1)
        sign = np.sign(ny) * (gl | gr)
        target = np.stack([_seg_sum(N[i] * sign, st) for i in range(3)], axis=1)
        target /= np.maximum(np.linalg.norm(target, axis=1, keepdims=True), 1e-12)
    return ok, np.nan_to_num(np.minimum(q_l, q_r)), target


def _evaluate(hands: _Hands, placer: _Placer, cfg: SamplerConfig, hand: HandGeometry, clock, recentre: bool, max_depth=None, tips=()):
    """Place and test all hands; a hand is pushed as deep as it stays collision-free (at most
    ``max_depth`` ``(H,)`` when given), and, for each finger-tip position ``t`` of ``tips`` (metres
    past the seed along the approach) shallower than that, also tested at that depth: a
    shallower hand is collision-free too, and its closing region may hold only a thin part (a
    handle in front of a body, a rim) where the deepest one closes on what lies behind.

    Returns per tested variant ``V``: ``owner (V,) int`` (the hand), ``ok (V,) bool``, ``depth
    (V,)``, ``yc (V,)`` (hand origin = seed + depth x + yc y), ``quality (V,)``, ``target (V, 3)``
    (see :func:`_antipodal`) and ``shallow (V,) bool`` (a tips variant)."""
    H, X, hid, st = hands.n_hands, hands.X, hands.hid, hands.starts
    tip, m = hand.tip_x, cfg.margin
    yc = placer.best_offsets(hands)
    live = ~np.isnan(yc)
    yc = np.nan_to_num(yc)
    depth, rel, out_c = placer.place(hands, yc)
    if max_depth is not None:
        depth = np.minimum(depth, max_depth)
    if recentre:  # centre the jaws on what they hold; keep it if still free and holding as much
        Z = hands.take_z(np.arange(len(X)))
        zin = np.abs(Z) <= _F(hand.hand_height / 2.0)
        cand = ~out_c & (X <= (depth + tip + m).astype(np.float32)[hid])
        off = np.where(cand, _F(0), _BIG)
        mid = yc + 0.5 * (_seg_min(rel + off, st) + _seg_max(rel - off, st))
        lim = placer.inner - 0.004
        mid = np.clip(np.where(np.abs(mid - yc) < 1.0, mid, yc), -lim, lim)
        depth2, rel2, out_c2 = placer.place(hands, mid)
        if max_depth is not None:
            depth2 = np.minimum(depth2, max_depth)
        cand2 = ~out_c2 & (X <= (depth2 + tip + m).astype(np.float32)[hid])
        held = _seg_count(cand & zin, st)
        better = (depth2 >= -tip) & (_seg_count(cand2 & zin, st) >= held)
        yc, depth = np.where(better, mid, yc), np.where(better, depth2, depth)
        b = better[hid]
        rel, out_c = np.where(b, rel2, rel), np.where(b, out_c2, out_c)
    live &= depth >= -tip
    # variants: (owner hands, depth) sets; their closing-region elements, compacted
    sets = [(np.flatnonzero(live), depth[live])]
    for t in tips:
        d_s = t - tip
        own = np.flatnonzero(live & (depth > d_s + 0.004))
        sets.append((own, np.full(len(own), d_s)))
    # the deepest hand's closing region is scanned once; a shallower variant's is a subset of it
    reach = np.full(H, -_BIG, np.float32)
    reach[sets[0][0]] = sets[0][1] + tip + m
    el0 = np.flatnonzero(~out_c & (X <= reach[hid]))
    h0, x0, r0, z0 = hid[el0], X[el0], rel[el0], hands.take_z(el0)
    zin0 = np.abs(z0) <= _F(hand.hand_height / 2.0)
    sels, vids, off_v = [], [], 0
    for i, (own, d) in enumerate(sets):
        vmap = np.full(H, -1, np.int64)
        vmap[own] = off_v + np.arange(len(own))
        if i == 0:
            sel, v = np.arange(len(el0)), vmap[h0]
        else:
            r_s = _F(d[0] + tip + m) if len(d) else _F(-_BIG)
            sel = np.flatnonzero((vmap[h0] >= 0) & (x0 <= r_s))
            v = vmap[h0[sel]]
        sels.append(sel)
        vids.append(v)
        off_v += len(own)
    owner = np.concatenate([s[0] for s in sets])
    dv = np.concatenate([s[1] for s in sets]).astype(float)
    shallow = np.arange(len(owner)) >= len(sets[0][0])
    sel, vid = np.concatenate(sels), np.concatenate(vids)
    V = len(owner)
    inside = zin0[sel] & (x0[sel] <= (dv + tip).astype(np.float32)[vid])
    good = np.bincount(vid[inside], minlength=V) >= cfg.min_support
    clock.lap("collision")
    ok, quality, target = np.zeros(V, bool), np.zeros(V), np.zeros((V, 3))
    if good.any():  # only the points near each jaw's extreme matter from here on
        k = good[vid]
        sel, vid = sel[k], vid[k]
        gid = np.cumsum(good) - 1
        sub = gid[vid]
        starts, _ = _segments(np.bincount(sub, minlength=int(good.sum())))
        r = r0[sel]
        lo, hi = _seg_min(r, starts), _seg_max(r, starts)
        band = _F(max(cfg.contact_band, cfg.first_touch))
        k = np.flatnonzero((r <= (lo + band)[sub]) | (r >= (hi - band)[sub]))
        sel, sub, r = sel[k], sub[k], r[k]
        lo, hi = lo[sub], hi[sub]
        starts, _ = _segments(np.bincount(sub, minlength=int(good.sum())))
        N, tr = hands.take(el0[sel])
        ok_g, q_g, t_g = _antipodal(x0[sel], r, z0[sel], N, tr, lo, hi, starts, sub, cfg)
        ok[good], quality[good], target[good] = ok_g, q_g, t_g
    clock.lap("antipodal")
    return owner, ok, dv, yc[owner], quality, target, shallow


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


class _Clock:
    """Charges the time since the last lap to a stage, so that the stages add up to the total."""

    def __init__(self, timings: dict):
        self.timings = timings
        self.t = time.perf_counter()

    def lap(self, stage: str) -> None:
        t = time.perf_counter()
        self.timings[stage] += t - self.t
        self.t = t


class _Cloud:
    """The cloud with what every stage needs (points, normals, trust), float32 copies."""

    def __init__(self, pts, normals, trusted, hand: HandGeometry, cfg: SamplerConfig, reach: tuple[float, float]):
        self.pts, self.normals, self.trusted = pts, normals, trusted
        self.pts32 = pts.astype(np.float32)
        self.pts32T = np.ascontiguousarray(self.pts32.T)  # (3, N)
        self.nrm32 = normals.astype(np.float32)
        self.slab_half = hand.hand_height / 2.0 + max(cfg.margin, cfg.height_margin)
        self.half_h = hand.hand_height / 2.0
        self.corridor2 = cfg.corridor**2
        self.x_reach, self.y_reach = reach  # no placement can involve points beyond these

    def slab_pairs(self, origin: np.ndarray, height: np.ndarray, U: np.ndarray, V: np.ndarray):
        """Points within the grown finger height of each frame and within the corridor of its
        ``origin`` ``(G, 3)``; ``height, U, V`` ``(G, 3)`` are the frames' axes. Returns ``(group
        ids (M,), point ids (M,), u (M,), v (M,), z (M,))``, float32 coordinates, group-major."""
        P, o32 = self.pts32, origin.astype(np.float32)
        z = _project(height.astype(np.float32), self.pts32T)
        z -= np.einsum("gi,gi->g", height, origin).astype(np.float32)[:, None]
        g, p = np.nonzero(np.abs(z) <= _F(self.slab_half))
        d = P[p] - o32[g]
        z = z[g, p]
        keep = np.einsum("mi,mi->m", d, d) <= _F(self.corridor2)
        if not keep.all():
            g, p, d, z = g[keep], p[keep], d[keep], z[keep]
        u = np.einsum("mi,mi->m", d, U.astype(np.float32)[g])
        v = np.einsum("mi,mi->m", d, V.astype(np.float32)[g])
        return g, p, u, v, z

    def hands(self, origin: np.ndarray, axes: np.ndarray, chunk: int = 256) -> _Hands:
        """Hands with their own frames ``axes`` ``(K, 3, 3)`` (rows x, y, z) at ``origin`` ``(K, 3)``
        (float32 height of the whole cloud in chunks of hands, then x and y of the slab only)."""
        P = self.pts32
        A = axes.astype(np.float32)
        o32 = origin.astype(np.float32)
        ks, ps, Xs, Ys, Zs = [], [], [], [], []
        for s in range(0, len(origin), chunk):
            a, o = A[s : s + chunk], o32[s : s + chunk]
            off = np.einsum("kji,ki->kj", a, o)  # (k, 3) origin in each frame
            Zk = _project(a[:, 2], self.pts32T)
            Zk -= off[:, 2:3]
            k, p = np.nonzero(np.abs(Zk) <= _F(self.slab_half))  # the slab first, then x and y there
            z = Zk[k, p]
            q = P[p]
            X = np.einsum("mi,mi->m", q, a[k, 0]) - off[k, 0]
            Y = np.einsum("mi,mi->m", q, a[k, 1]) - off[k, 1]
            keep = (X <= _F(self.x_reach)) & (np.abs(Y) <= _F(self.y_reach)) & (X * X + Y * Y + z * z <= _F(self.corridor2))
            ks.append(k[keep] + s), ps.append(p[keep]), Xs.append(X[keep]), Ys.append(Y[keep]), Zs.append(z[keep])
        g, p, X, Y, Z = (np.concatenate(x) for x in (ks, ps, Xs, Ys, Zs))
        starts, _ = _segments(np.bincount(g, minlength=len(origin)))
        nrm, tr = self.nrm32, self.trusted

        def gather(el):
            return np.einsum("ei,eji->je", nrm[p[el]], A[g[el]]), tr[p[el]]

        return _Hands(X, Y, starts, g, gather, Z.__getitem__)


def _family_frames(n, b, a, names):
    """Per seed and hand axis: in-plane basis ``u, v`` and height axis ``h`` (``u x v = h``),
    each ``(S * F, 3)``, seed-major."""
    fam = {"curvature": (n, b, a), "binormal": (n, -a, b), "normal": (b, a, n)}
    u, v, h = (np.stack([fam[k][i] for k in names], axis=1).reshape(-1, 3) for i in range(3))
    return u, v, h


class _Seeds:
    """Seed order: farthest point sampling first, then random points, preferably those whose
    nearest tried seed gave grasps (re-ranked after every batch)."""

    def __init__(self, pts: np.ndarray, n_spread: int, budget: int, rng: np.random.Generator):
        self.pts, self.budget = pts, budget
        self.crowd_radius = 0.02
        n_spread = min(n_spread, budget)
        self.spread = farthest_point_order(pts, n_spread, int(rng.integers(len(pts))))
        rest = np.ones(len(pts), bool)
        rest[self.spread] = False
        self.rest = rng.permutation(np.flatnonzero(rest))
        self.tried: list[np.ndarray] = []
        self.success: list[np.ndarray] = []
        self.n_tried = 0

    def next(self, k: int) -> np.ndarray:
        k = min(k, self.budget - self.n_tried)
        if k <= 0:
            return np.empty(0, np.int64)
        if self.n_tried < len(self.spread):
            out = self.spread[self.n_tried : self.n_tried + k]
        else:
            if self.tried:  # rank the untried points: next to a successful seed first
                from scipy.spatial import cKDTree

                tried = np.concatenate(self.tried)
                good = np.concatenate(self.success)
                _, j = cKDTree(self.pts[tried]).query(self.pts[self.rest], k=1)
                # next to a successful seed first, the least covered (thin parts, small handles) first
                ok_pts = self.pts[tried[good]]
                crowd = np.zeros(len(self.rest))
                if len(ok_pts):
                    crowd = cKDTree(ok_pts).query_ball_point(self.pts[self.rest], self.crowd_radius, return_length=True)
                self.rest = self.rest[np.lexsort((crowd, ~good[j]))]
            out, self.rest = self.rest[:k], self.rest[k:]
        self.n_tried += len(out)
        return out

    def report(self, seeds: np.ndarray, success: np.ndarray) -> None:
        self.tried.append(seeds)
        self.success.append(success)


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
    placer = _Placer(hand, cfg)
    reach = (hand.tip_x + hand.finger_depth + 2 * cfg.margin, placer.y_max + cfg.bin_size)
    cloud_ = _Cloud(pts, normals, trusted, hand, cfg, reach)
    clock.lap("normals")

    rng = np.random.default_rng(seed)
    budget = min(len(pts), max(16, int(np.ceil(cfg.max_seed_factor * n))))
    seeds = _Seeds(pts, max(16, int(np.ceil(cfg.spread_fraction * n))), budget, rng)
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
            axes = _align(axes, target)
        clock.lap("poses")
        owner, ok, depth, yc, q, _, _ = _evaluate(cloud_.hands(origin, axes), placer, cfg, hand, clock, recentre=True, max_depth=md)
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


def _first_pass(cloud: _Cloud, frame_normals, tree, idx, cfg, placer, hand, cos_t, sin_t, rng, seeds: _Seeds, clock):
    """Test all hands (hand axes x orientations, each at its deepest collision-free depth and at
    the shallower ``shallow_tips`` depths) of the seeds ``idx`` at once; returns the kept
    candidates ``(seed ids (K,), origins (K, 3), axes (K, 3, 3), targets (K, 3), max depths (K,))``
    in seed order, at most ``max_per_seed`` per seed (best quality first)."""
    pts = cloud.pts
    S, F, O = len(idx), len(cfg.hand_axes), len(cos_t)
    n, b, a = _local_frames(frame_normals, tree, pts[idx], cfg, rng)
    U, V, Hx = _family_frames(n, b, a, cfg.hand_axes)
    P = np.repeat(pts[idx], F, axis=0)  # (G, 3), G = S * F, group g = seed * F + family
    clock.lap("frames")
    g, p, du, dv, z = cloud.slab_pairs(P, Hx, U, V)
    G, M = len(P), len(g)
    starts_g, _ = _segments(np.bincount(g, minlength=G))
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

    hands = _Hands(X, Y, starts, hid, gather, take_z)
    owner, ok, dv_, _, q, target, shallow = _evaluate(hands, placer, cfg, hand, clock, recentre=False, tips=cfg.shallow_tips)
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
