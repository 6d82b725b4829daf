"""Stage 3: collision-free hands. The cloud as every stage sees it (:class:`PreparedCloud`), the
points each hand sees (:class:`Hands`) and the lateral finger placement and depth search in the
hand's slab (:class:`Placer`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.geometry import HandGeometry
from grasp.sampler import kernels
from grasp.sampler.config import SamplerConfig
from grasp.sampler.ragged import BIG, project, seg_min, segments, take_rows
from grasp.sampler.table import TableTerms

__all__ = ["Hands", "Placer", "PreparedCloud"]

_F = np.float32


@dataclass
class Hands:
    """The points seen by ``H`` hands, flat, hand after hand (every hand sees at least one).

    X, Y: ``(T,) float32`` approach and closing coordinates relative to the hand's seed; starts
    ``(H,)``, hid ``(T,)``. What only the antipodal test needs (height z, normals in the hand frame,
    trust) is gathered for the few elements that need it: ``take_z(el) -> (k,)`` and
    ``take(el) -> (N (3, k), trusted (k,))``, or with a third ``(k,)`` the outline shift of skirt points
    (:meth:`PreparedCloud.outline_shift`, None without skirts). ``table``: the support plane's terms per hand
    (:class:`~grasp.sampler.table.TableTerms`), None without a table. ``z_source``: where the
    heights come from, for the compiled loops (:func:`~grasp.sampler.kernels.closing_bands`):
    ``(z (M,) float32, map (T,) int or None, mod)``, the height of element ``i`` being
    ``z[map[i]]``, ``z[i % mod]`` (``mod > 0``) or ``z[i]``; None: ``take_z`` of all elements.
    """

    X: np.ndarray
    Y: np.ndarray
    starts: np.ndarray
    hid: np.ndarray
    gather: object
    take_z: object
    table: TableTerms | None = None
    z_source: tuple | None = None

    @property
    def n_hands(self) -> int:
        return len(self.starts)

    def heights(self) -> tuple[np.ndarray, np.ndarray, int]:
        """``(z, map, mod)`` of :attr:`z_source` (an empty map for none)."""
        z, zmap, mod = self.z_source if self.z_source is not None else (self.take_z(np.arange(len(self.X))), None, 0)
        return z, (np.zeros(0, np.int64) if zmap is None else zmap), int(mod)

    def take(self, el: np.ndarray):
        return self.gather(el)


class Placer:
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
        self._windows = tuple(np.stack(w).astype(np.int64) for w in (self.win_c, *self.win_f))  # (2, L) each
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

    def best_offsets(self, hands: Hands) -> np.ndarray:
        """``(H,) float``: for each hand the lateral offset allowing the deepest hand (NaN when
        none keeps the seed between the jaws)."""
        H, nb, cfg = hands.n_hands, self.n_bins, self.cfg
        # bins 1..nb are real; 0 and nb + 1 collect the points beyond the search range
        shift, inv_bin = _F(self.y_max + cfg.bin_size), _F(1.0 / cfg.bin_size)
        if kernels.enabled():
            min_c, min_f = kernels.window_minima(hands.X, hands.Y, hands.starts, shift, inv_bin, nb, BIG, *self._windows)
        else:
            u = np.clip((hands.Y + shift) * inv_bin, 0, nb + 1).astype(np.int32)
            u += hands.hid.astype(np.int32) * np.int32(nb + 2)
            hist = np.full(H * (nb + 2), BIG, np.float32)
            np.minimum.at(hist, u, hands.X)
            table = [hist.reshape(H, nb + 2)[:, 1 : nb + 1]]
            for lev in range(1, self.levels + 1):
                s = 1 << (lev - 1)
                table.append(np.minimum(table[-1][:, :-s], table[-1][:, s:]))
            min_c = self._window_min(table, self.win_c)
            min_f = np.minimum(self._window_min(table, self.win_f[0]), self._window_min(table, self.win_f[1]))
        depth = self.depth(min_c, min_f)
        feasible = depth >= _F(-self.hand.tip_x)
        if hands.table is not None:  # the support plane bounds the depth of every placement
            lo, hi = hands.table.limits(self.offsets.astype(np.float32)[None])
            depth = np.minimum(depth, hi)
            feasible = (depth >= _F(-self.hand.tip_x)) & (depth >= lo)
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

    def place(self, hands: Hands, yc: np.ndarray):
        """Exact placement for one lateral offset per hand ``yc`` ``(H,)``: returns the hand depth
        ``(H,) float``, lateral coordinates relative to the jaws' centre ``(T,) float32`` and
        ``(T,) bool`` outside the closing lane (the closing region, grown by the margin, is the
        rest up to ``depth + tip_x + margin``)."""
        if kernels.enabled():
            rel, out_c, min_c, min_f = kernels.lane_minima(hands.X, hands.Y, hands.starts, yc.astype(np.float32),
                                                           _F(self.inner), _F(self.outer), BIG)
        else:
            rel = hands.Y - yc.astype(np.float32)[hands.hid]
            ar = np.abs(rel)
            out_c = ar >= _F(self.inner)
            min_c = seg_min(np.where(out_c, BIG, hands.X), hands.starts)
            min_f = seg_min(np.where(out_c & (ar <= _F(self.outer)), hands.X, BIG), hands.starts)
        depth = self.depth(min_c, min_f)
        if hands.table is not None:  # deepest free of the table too; none: -BIG
            lo, hi = hands.table.limits(yc)
            depth = np.minimum(depth, hi)
            depth = np.where(depth >= lo, depth, -BIG)
        return depth.astype(float), rel, out_c


class PreparedCloud:
    """The cloud with what every stage needs (points, normals, trust), float32 copies."""

    def __init__(self, pts, normals, trusted, hand: HandGeometry, cfg: SamplerConfig, reach: tuple[float, float],
                 skirt_depth: np.ndarray | None = None, up: np.ndarray | None = None):
        self.pts, self.normals, self.trusted = pts, normals, trusted
        # skirt points (SamplerConfig.skirt_span): depth below their outline (NaN: not a skirt's), the table normal
        self.skirt_depth, self.up = skirt_depth, up
        self.pts32 = pts.astype(np.float32)
        self.pts32T = np.ascontiguousarray(self.pts32.T)  # (3, N)
        self.nrm32 = normals.astype(np.float32)
        self.slab_half = hand.hand_height / 2.0 + max(cfg.margin, cfg.height_margin)
        self.half_h = hand.hand_height / 2.0
        self.corridor2 = cfg.corridor**2
        self.x_reach, self.y_reach = reach  # no placement can involve points beyond these
        # ... nor, whatever the orientation about the height axis, points farther than this (squared)
        self.reach2 = min(self.corridor2, self.x_reach**2 + self.y_reach**2 + self.slab_half**2)

    def outline_shift(self, p: np.ndarray, height_axis: np.ndarray):
        """``(k,) float32`` for points ``p`` ``(k,)`` seen by hands whose height axes are ``height_axis``
        ``(k, 3)``: how much higher (hand-frame height) the outline of each skirt point lies than the
        point, NaN for other points; None without skirt points."""
        if self.skirt_depth is None:
            return None
        return (self.skirt_depth[p] * (height_axis @ self.up)).astype(np.float32)

    def slab_pairs(self, origin: np.ndarray, height: np.ndarray, U: np.ndarray, V: np.ndarray, reach: bool = False,
                   points: np.ndarray | None = None):
        """Points within the grown finger height of each frame and within the corridor of its
        ``origin`` ``(G, 3)`` (with ``reach``: within the reach of any hand about the frame's height
        axis, a smaller ball); ``height, U, V`` ``(G, 3)`` are the frames' axes; ``points``: only
        these point ids ``(Q,)`` (ascending; default all). Returns ``(group ids (M,), point ids
        (M,), u (M,), v (M,), z (M,))``, float32 coordinates, group-major; the values of a pair do
        not depend on which groups or points were asked for."""
        if kernels.enabled():
            shift = np.einsum("gi,gi->g", height, origin).astype(np.float32)
            ids = np.zeros(0, np.int64) if points is None else np.asarray(points, np.int64)
            return kernels.slab_points(self.pts32T, ids, origin.astype(np.float32), height.astype(np.float32), shift,
                                       U.astype(np.float32), V.astype(np.float32), _F(self.slab_half),
                                       _F(self.reach2 if reach else self.corridor2))
        P, o32 = self.pts32, origin.astype(np.float32)
        PT = self.pts32T if points is None else self.pts32T[:, points]
        z = project(height.astype(np.float32), PT)
        z -= np.einsum("gi,gi->g", height, origin).astype(np.float32)[:, None]
        g, p = np.nonzero(np.abs(z) <= _F(self.slab_half))
        z = z[g, p]
        if points is not None:
            p = points[p]
        d = take_rows(P, p) - take_rows(o32, g)
        keep = np.einsum("mi,mi->m", d, d) <= _F(self.reach2 if reach else self.corridor2)
        if not keep.all():
            g, p, d, z = g[keep], p[keep], d[keep], z[keep]
        u = np.einsum("mi,mi->m", d, take_rows(U.astype(np.float32), g))
        v = np.einsum("mi,mi->m", d, take_rows(V.astype(np.float32), g))
        return g, p, u, v, z

    def hands(self, origin: np.ndarray, axes: np.ndarray, chunk: int = 256, table=None) -> Hands:
        """Hands with their own frames ``axes`` ``(K, 3, 3)`` (rows x, y, z) at ``origin`` ``(K, 3)``
        (float32 height of the whole cloud in chunks of hands, then x and y of the slab only);
        ``table``: the support plane (:class:`~grasp.sampler.table.Table`) or None."""
        A = axes.astype(np.float32)
        o32 = origin.astype(np.float32)
        if kernels.enabled():
            off = np.einsum("kji,ki->kj", A, o32)  # (K, 3) origin in each frame
            g, p, X, Y, Z = kernels.frame_points(self.pts32T, np.ascontiguousarray(A), off, _F(self.slab_half),
                                                 _F(self.x_reach), _F(self.y_reach), _F(self.corridor2))
        else:
            g, p, X, Y, Z = self._seen(A, o32, chunk)
        starts, _ = segments(np.bincount(g, minlength=len(origin)))
        nrm, tr = self.nrm32, self.trusted

        def gather(el):
            return (np.einsum("ei,eji->je", take_rows(nrm, p[el]), take_rows(A, g[el])), tr[p[el]],
                    self.outline_shift(p[el], A[g[el], 2]))

        terms = None if table is None else table.terms(origin, axes[:, 0], axes[:, 1], axes[:, 2])
        return Hands(X, Y, starts, g, gather, Z.__getitem__, terms, (Z, None, 0))

    def _seen(self, A: np.ndarray, o32: np.ndarray, chunk: int):
        """numpy reference of :func:`~grasp.sampler.kernels.frame_points`: ``(hand, point, X, Y, Z)``."""
        P = self.pts32
        ks, ps, Xs, Ys, Zs = [], [], [], [], []
        for s in range(0, len(o32), chunk):
            a, o = A[s : s + chunk], o32[s : s + chunk]
            off = np.einsum("kji,ki->kj", a, o)  # (k, 3) origin in each frame
            Zk = project(a[:, 2], self.pts32T)
            Zk -= off[:, 2:3]
            k, p = np.nonzero(np.abs(Zk) <= _F(self.slab_half))  # the slab first, then x and y there
            z = Zk[k, p]
            q = take_rows(P, p)
            X = np.einsum("mi,mi->m", q, take_rows(a[:, 0], k)) - off[k, 0]
            Y = np.einsum("mi,mi->m", q, take_rows(a[:, 1], k)) - off[k, 1]
            keep = (X <= _F(self.x_reach)) & (np.abs(Y) <= _F(self.y_reach)) & (X * X + Y * Y + z * z <= _F(self.corridor2))
            ks.append(k[keep] + s), ps.append(p[keep]), Xs.append(X[keep]), Ys.append(Y[keep]), Zs.append(z[keep])
        return tuple(np.concatenate(x) for x in (ks, ps, Xs, Ys, Zs))
