"""Compiled per-hand loops (numba) for the collision stage's three hottest reductions; the numpy
code beside each call is the reference and the fallback.

The sampler keeps the points each hand sees flat, hand after hand (:mod:`grasp.sampler.ragged`).
In numpy every step of the collision stage is a pass over all of them (``T``, about half a
million per batch of seeds) that writes a temporary array: a lateral histogram per hand, the
lanes of a placement, the closing region of each variant, its contact bands. Here each is one
loop per hand that keeps its partial results in registers:

- :func:`window_minima`: the nearest point (smallest approach coordinate ``X``) in each lateral
  bin of each hand, then its minimum over every placement's closing-lane and finger windows;
- :func:`lane_minima`: for one lateral offset per hand, the coordinates relative to the jaws'
  centre and the nearest point in the closing lane and in the finger lanes;
- :func:`closing_bands`: per variant (a hand at one depth), the points its closing region holds
  between the fingers (support), their lateral extent, and the points near each jaw's extreme
  (the contact bands the antipodal test reads).

The results are *identical* to the numpy code's (the same float32 operations in the same order,
minima and counts being exact; tests/sampler/test_kernels.py compares both on random hands and
whole sampler runs). The loops are compiled on first use (cached on disk by numba, about a second
the first time) and used when numba is installed; ``TOG_NO_JIT=1`` in the environment, or
:func:`use`, selects the numpy code.
"""
from __future__ import annotations

import os
from contextlib import contextmanager

import numpy as np

__all__ = ["enabled", "use", "window_minima", "lane_minima", "closing_bands"]

_state = {"on": os.environ.get("TOG_NO_JIT", "").strip() in ("", "0"), "compiled": None}


def enabled() -> bool:
    """Whether the compiled loops are used: numba importable and not switched off."""
    if not _state["on"]:
        return False
    if _state["compiled"] is None:
        try:
            import numba  # noqa: F401
        except ImportError:
            _state["compiled"] = False
        else:
            _state["compiled"] = True
    return bool(_state["compiled"])


@contextmanager
def use(on: bool):
    """Within the block, use the compiled loops (``on``, where numba is installed) or the numpy code."""
    before = _state["on"]
    _state["on"] = bool(on)
    try:
        yield
    finally:
        _state["on"] = before


_jitted: dict = {}


def _jit(fn):
    """``fn`` compiled by numba (lazily, once; cached on disk)."""

    def call(*args):
        f = _jitted.get(fn.__name__)
        if f is None:
            import numba

            f = _jitted[fn.__name__] = numba.njit(cache=True, nogil=True, boundscheck=False)(fn)
        return f(*args)

    call.__name__, call.__doc__, call.py_func = fn.__name__, fn.__doc__, fn
    return call


@_jit
def window_minima(X, Y, starts, shift, inv_bin, n_bins, big, win_c, win_f0, win_f1):
    """Per hand and lateral placement ``l``: the smallest ``X`` over the bins of the closing-lane
    window ``win_c[:, l]`` and over the two finger windows ``win_f0, win_f1`` (``(2, L)`` first and
    last bin, inclusive).

    X, Y: ``(T,) float32`` approach and lateral coordinates, hand after hand (``starts (H,)``);
    a point falls in bin ``clip((Y + shift) * inv_bin, 0, n_bins + 1)`` (``float32``), bins 0 and
    ``n_bins + 1`` collect what lies beyond the search range and take part in no window; empty
    bins hold ``big``. Returns ``min_c, min_f`` ``(H, L) float32``.
    """
    H, T, L = len(starts), len(X), win_c.shape[1]
    min_c = np.empty((H, L), np.float32)
    min_f = np.empty((H, L), np.float32)
    hist = np.empty(n_bins + 2, np.float32)
    top = np.float32(n_bins + 1)
    zero = np.float32(0.0)
    for h in range(H):
        s, e = starts[h], (starts[h + 1] if h + 1 < H else T)
        x, y = X[s:e], Y[s:e]  # views: indices from 0, no negative-index checks in the loop
        hist[:] = big
        for i in range(len(x)):
            v = (y[i] + shift) * inv_bin
            v = zero if v < zero else v
            u = int(top if v > top else v)
            hist[u] = x[i] if x[i] < hist[u] else hist[u]
        for lane in range(L):
            m = big
            for j in range(win_c[0, lane] + 1, win_c[1, lane] + 2):
                m = hist[j] if hist[j] < m else m
            min_c[h, lane] = m
            m = big
            for j in range(win_f0[0, lane] + 1, win_f0[1, lane] + 2):
                m = hist[j] if hist[j] < m else m
            for j in range(win_f1[0, lane] + 1, win_f1[1, lane] + 2):
                m = hist[j] if hist[j] < m else m
            min_f[h, lane] = m
    return min_c, min_f


@_jit
def lane_minima(X, Y, starts, yc, inner, outer, big):
    """For the lateral offset ``yc (H,) float32`` of each hand: ``rel = Y - yc`` ``(T,) float32``,
    ``out (T,) bool`` (``|rel| >= inner``: outside the closing lane), and per hand the smallest
    ``X`` in the closing lane and in the finger lanes (``inner <= |rel| <= outer``), ``big`` where
    none: ``min_c, min_f (H,) float32``."""
    H, T = len(starts), len(X)
    rel = np.empty(T, np.float32)
    out = np.empty(T, np.bool_)
    min_c = np.empty(H, np.float32)
    min_f = np.empty(H, np.float32)
    for h in range(H):
        s, e = starts[h], (starts[h + 1] if h + 1 < H else T)
        x, y, r, o = X[s:e], Y[s:e], rel[s:e], out[s:e]
        c, f, y0 = big, big, yc[h]
        for i in range(len(x)):
            r[i] = y[i] - y0
            a = abs(r[i])
            o[i] = a >= inner
            if not o[i]:
                c = x[i] if x[i] < c else c
            elif a <= outer:
                f = x[i] if x[i] < f else f
        min_c[h], min_f[h] = c, f
    return rel, out, min_c, min_f


@_jit
def closing_bands(X, rel, out, z_src, z_map, z_mod, starts, reach, owner, limit, inside, half_height, min_support, band):
    """The closing regions of ``V`` variants (a hand ``owner[v]`` at one depth) and their contact bands.

    A variant's closing region: its hand's points inside the closing lane (``~out``) with ``X <=
    reach[owner]`` and ``X <= limit[v]`` (float32); its support: those with ``|z| <= half_height``
    and ``X <= inside[v]``. A variant is good with at least ``min_support`` of them. For each good
    one: the extent ``lo, hi`` (min and max ``rel`` over its closing region) and its band points,
    ``rel <= lo + band`` or ``rel >= hi - band``, in variant order then point order.

    Heights: ``z_src[z_map[i]]`` (``z_map`` non-empty), ``z_src[i % z_mod]`` (``z_mod > 0``) or
    ``z_src[i]``. Returns ``good (V,) bool``, ``lo, hi (V,) float32`` (NaN where not good) and,
    per band point, ``element (B,) int64``, ``variant (B,) int64`` (the rank of its variant among
    the good ones), ``x, r, z (B,) float32``.
    """
    H, T, V = len(starts), len(X), len(owner)
    far = np.float32(1e3)  # added to the lateral coordinate of points outside a region (|rel| < 1)
    # per point: in the closing region of its hand's deepest variant; within the fingers' height
    held = np.empty(T, np.bool_)
    low = np.empty(T, np.bool_)
    z = np.empty(T, np.float32)
    for i in range(T):
        z[i] = z_src[z_map[i]] if len(z_map) > 0 else (z_src[i % z_mod] if z_mod > 0 else z_src[i])
        low[i] = abs(z[i]) <= half_height
    for h in range(H):
        s, e = starts[h], (starts[h + 1] if h + 1 < H else T)
        x, o, hd, r0 = X[s:e], out[s:e], held[s:e], reach[h]
        for i in range(len(x)):
            hd[i] = (x[i] <= r0) > o[i]
    good = np.zeros(V, np.bool_)
    lo = np.full(V, np.nan, np.float32)
    hi = np.full(V, np.nan, np.float32)
    edge_lo = np.empty(V, np.float32)  # the bands' inner borders (the same for counting and filling)
    edge_hi = np.empty(V, np.float32)
    n_band = np.zeros(V, np.int64)
    for v in range(V):  # extent and support: branch-free sums and minima
        h = owner[v]
        s, e = starts[h], (starts[h + 1] if h + 1 < H else T)
        x, r, hd, lw = X[s:e], rel[s:e], held[s:e], low[s:e]
        lim, ins = limit[v], inside[v]
        a, b, n = far, -far, 0
        for i in range(len(x)):
            m = hd[i] & (x[i] <= lim)
            off = far * np.float32(not m)
            ra, rb = r[i] + off, r[i] - off
            a = ra if ra < a else a
            b = rb if rb > b else b
            n += m & (x[i] <= ins) & lw[i]
        if n >= min_support:
            good[v] = True
            lo[v], hi[v] = a, b
            la, hb = edge_lo[v], edge_hi[v] = a + band, b - band
            k = 0
            for i in range(len(x)):
                k += hd[i] & (x[i] <= lim) & ((r[i] <= la) | (r[i] >= hb))
            n_band[v] = k
    B = 0
    for v in range(V):
        B += n_band[v]
    element = np.empty(B, np.int64)
    variant = np.empty(B, np.int64)
    bx = np.empty(B, np.float32)
    br = np.empty(B, np.float32)
    bz = np.empty(B, np.float32)
    j, g = 0, 0
    for v in range(V):  # the band points, variant after variant
        if not good[v]:
            continue
        h = owner[v]
        s, e = starts[h], (starts[h + 1] if h + 1 < H else T)
        x, r, hd = X[s:e], rel[s:e], held[s:e]
        lim, la, hb = limit[v], edge_lo[v], edge_hi[v]
        for i in range(len(x)):
            if hd[i] & (x[i] <= lim) & ((r[i] <= la) | (r[i] >= hb)):
                element[j], variant[j], bx[j], br[j], bz[j] = s + i, g, x[i], r[i], z[s + i]
                j += 1
        g += 1
    return good, lo, hi, element, variant, bx, br, bz


@_jit
def slab_points(PT, ids, origin, height, shift, U, V, slab_half, reach2):
    """The points ``PT[:, ids]`` (``(3, N) float32``; ``ids`` empty: all) within ``slab_half`` of
    each frame's plane (``height (G, 3)``, the plane through ``origin (G, 3)``, ``shift (G,)`` =
    height . origin) and within ``sqrt(reach2)`` of its origin, frame after frame, point order
    within each: ``group (M,)``, ``point (M,)`` (ids into ``PT``), ``u, v, z (M,) float32`` (the
    offset's coordinates along ``U``, ``V`` (``(G, 3)``) and the height). The same float32
    operations as :meth:`~grasp.sampler.collision.PreparedCloud.slab_pairs`."""
    G = len(origin)
    subset = len(ids) > 0
    N = len(ids) if subset else PT.shape[1]
    x, y, w = PT[0], PT[1], PT[2]
    count = np.zeros(G, np.int64)
    for rep in range(2):  # count, then fill
        if rep == 1:
            M = 0
            for g in range(G):
                M += count[g]
            group = np.empty(M, np.int64)
            point = np.empty(M, np.int64)
            u = np.empty(M, np.float32)
            v = np.empty(M, np.float32)
            zz = np.empty(M, np.float32)
        i = 0
        for g in range(G):
            a0, a1, a2, c = height[g, 0], height[g, 1], height[g, 2], shift[g]
            o0, o1, o2 = origin[g, 0], origin[g, 1], origin[g, 2]
            n = 0
            for k in range(N):
                j = ids[k] if subset else k
                z = a0 * x[j]
                z += a1 * y[j]
                z += a2 * w[j]
                z -= c
                if abs(z) > slab_half:
                    continue
                d0, d1, d2 = x[j] - o0, y[j] - o1, w[j] - o2
                if d0 * d0 + d1 * d1 + d2 * d2 <= reach2:
                    if rep == 0:
                        n += 1
                    else:
                        group[i], point[i], zz[i] = g, j, z
                        u[i] = d0 * U[g, 0] + d1 * U[g, 1] + d2 * U[g, 2]
                        v[i] = d0 * V[g, 0] + d1 * V[g, 1] + d2 * V[g, 2]
                        i += 1
            count[g] = n if rep == 0 else count[g]
    return group, point, u, v, zz


@_jit
def hand_points(hands, G, group, u, v, cos_o, sin_o):
    """The points of hands ``hands (H,)`` (ascending ids ``o * G + g``: orientation ``o`` of
    ``cos_o, sin_o (O,) float32`` about frame ``g``) from their frames' slab points (``group (M,)``
    ascending, in-plane ``u, v (M,) float32``): ``X = -c u - s v``, ``Y = -c v + s u`` ``(T,)
    float32``, ``starts (H,)``, ``hid (T,)`` and ``element (T,)`` (the slab point of each)."""
    H, M = len(hands), len(group)
    first = np.zeros(G + 1, np.int64)
    for m in range(M):
        first[group[m] + 1] += 1
    for g in range(G):
        first[g + 1] += first[g]
    starts = np.empty(H, np.int64)
    T = 0
    for h in range(H):
        g = hands[h] % G
        starts[h] = T
        T += first[g + 1] - first[g]
    X = np.empty(T, np.float32)
    Y = np.empty(T, np.float32)
    hid = np.empty(T, np.int64)
    element = np.empty(T, np.int64)
    for h in range(H):
        o, g = hands[h] // G, hands[h] % G
        c, s = -cos_o[o], sin_o[o]
        m0, n = first[g], first[g + 1] - first[g]
        t0 = starts[h]
        uu, vv = u[m0 : m0 + n], v[m0 : m0 + n]
        xx, yy, hh, ee = X[t0 : t0 + n], Y[t0 : t0 + n], hid[t0 : t0 + n], element[t0 : t0 + n]
        for k in range(n):
            xx[k] = c * uu[k] - s * vv[k]
            yy[k] = c * vv[k] + s * uu[k]
            hh[k] = h
            ee[k] = m0 + k
    return X, Y, starts, hid, element


@_jit
def frame_points(PT, axes, off, slab_half, x_reach, y_reach, reach2):
    """The points ``PT (3, N) float32`` each of ``K`` hands sees: hand frames ``axes (K, 3, 3)``
    (rows x, y, z) with the origin at ``off (K, 3)`` in frame coordinates; a point is seen within
    ``slab_half`` in z, ``X <= x_reach``, ``|Y| <= y_reach`` and ``X² + Y² + z² <= reach2``. Returns
    ``hand (T,)``, ``point (T,)``, ``X, Y, Z (T,) float32``, hand after hand, point order within
    each (the float32 operations of :meth:`~grasp.sampler.collision.PreparedCloud.hands`)."""
    K, N = axes.shape[0], PT.shape[1]
    px, py, pz = PT[0], PT[1], PT[2]
    count = np.zeros(K, np.int64)
    for rep in range(2):  # count, then fill
        if rep == 1:
            T = 0
            for k in range(K):
                T += count[k]
            hand = np.empty(T, np.int64)
            point = np.empty(T, np.int64)
            X = np.empty(T, np.float32)
            Y = np.empty(T, np.float32)
            Z = np.empty(T, np.float32)
        i = 0
        for k in range(K):
            a = axes[k]
            o0, o1, o2 = off[k, 0], off[k, 1], off[k, 2]
            n = 0
            for j in range(N):
                z = a[2, 0] * px[j]
                z += a[2, 1] * py[j]
                z += a[2, 2] * pz[j]
                z -= o2
                if abs(z) > slab_half:
                    continue
                x = a[0, 0] * px[j] + a[0, 1] * py[j] + a[0, 2] * pz[j] - o0
                y = a[1, 0] * px[j] + a[1, 1] * py[j] + a[1, 2] * pz[j] - o1
                if x <= x_reach and abs(y) <= y_reach and x * x + y * y + z * z <= reach2:
                    if rep == 0:
                        n += 1
                    else:
                        hand[i], point[i], X[i], Y[i], Z[i] = k, j, x, y, z
                        i += 1
            count[k] = n if rep == 0 else count[k]
    return hand, point, X, Y, Z
