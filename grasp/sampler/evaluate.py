"""Placing and testing hands: each hand pushed as deep as it stays collision-free (optionally
re-centred on what it holds) and shallower variants, then the antipodal test on what the
closing regions hold."""
from __future__ import annotations

import numpy as np

from grasp.geometry import HandGeometry
from grasp.sampler import kernels
from grasp.sampler.antipodal import antipodal_test
from grasp.sampler.collision import Hands, Placer
from grasp.sampler.config import SamplerConfig
from grasp.sampler.ragged import BIG, seg_count, seg_max, seg_min, segments

__all__ = ["evaluate"]

_F = np.float32


def evaluate(hands: Hands, placer: Placer, cfg: SamplerConfig, hand: HandGeometry, clock, recentre: bool, max_depth=None, tips=(),
             extents: bool = False):
    """Place and test all hands; a hand is pushed as deep as it stays collision-free (at most
    ``max_depth`` ``(H,)`` when given), and, for each finger-tip position ``t`` of ``tips`` (metres
    past the seed along the approach) shallower than that, also tested at that depth: a
    shallower hand is collision-free too, and its closing region may hold only a thin part (a
    handle in front of a body, a rim) where the deepest one closes on what lies behind.

    Returns per tested variant ``V``: ``owner (V,) int`` (the hand), ``ok (V,) bool``, ``depth
    (V,)``, ``yc (V,)`` (hand origin = seed + depth x + yc y), ``quality (V,)``, ``target (V, 3)``
    (see :func:`antipodal_test`) and ``shallow (V,) bool`` (a tips variant); with ``extents`` also
    ``(V, 2) float32``: the lateral extent (relative to the jaws' centre) of what each variant's
    closing region holds (NaN where too little)."""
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
        off = np.where(cand, _F(0), BIG)
        mid = yc + 0.5 * (seg_min(rel + off, st) + seg_max(rel - off, st))
        lim = placer.inner - 0.004
        mid = np.clip(np.where(np.abs(mid - yc) < 1.0, mid, yc), -lim, lim)
        depth2, rel2, out_c2 = placer.place(hands, mid)
        if max_depth is not None:
            depth2 = np.minimum(depth2, max_depth)
        cand2 = ~out_c2 & (X <= (depth2 + tip + m).astype(np.float32)[hid])
        held = seg_count(cand & zin, st)
        better = (depth2 >= -tip) & (seg_count(cand2 & zin, st) >= held)
        yc, depth = np.where(better, mid, yc), np.where(better, depth2, depth)
        b = better[hid]
        rel, out_c = np.where(b, rel2, rel), np.where(b, out_c2, out_c)
    live &= depth >= -tip
    lo = None
    if hands.table is not None:  # clipped to max_depth or re-centred: still clear of the table?
        lo = hands.table.limits(yc.astype(np.float32))[0]
        live &= depth >= lo
    # variants: (owner hands, depth) sets; their closing-region elements, compacted
    sets = [(np.flatnonzero(live), depth[live])]
    for t in tips:
        d_s = t - tip
        ok_s = live & (depth > d_s + 0.004)
        if lo is not None:
            ok_s &= d_s >= lo
        own = np.flatnonzero(ok_s)
        sets.append((own, np.full(len(own), d_s)))
    owner = np.concatenate([s[0] for s in sets])
    dv = np.concatenate([s[1] for s in sets]).astype(float)
    shallow = np.arange(len(owner)) >= len(sets[0][0])
    V = len(owner)
    reach = np.full(H, -BIG, np.float32)  # the deepest hand's closing region holds its shallower copies'
    reach[sets[0][0]] = sets[0][1] + tip + m
    if kernels.enabled():
        limit = np.concatenate([reach[sets[0][0]]] + [np.full(len(own), _F(d[0] + tip + m) if len(d) else _F(-BIG), np.float32)
                                                     for own, d in sets[1:]])
        z, zmap, zmod = hands.heights()
        good, lo, hi, el, sub, x_b, r_b, z_b = kernels.closing_bands(
            X, rel, out_c, z, zmap, zmod, st, reach, owner, limit, (dv + tip).astype(np.float32), _F(hand.hand_height / 2.0),
            cfg.min_support, _F(max(cfg.contact_band, cfg.first_touch)))
        lo, hi = lo[good], hi[good]
    else:
        good, lo, hi, el, sub, x_b, r_b, z_b = _closing_bands(hands, rel, out_c, reach, sets, hand, cfg)
    clock.lap("collision")
    ok, quality, target = np.zeros(V, bool), np.zeros(V), np.zeros((V, 3))
    extent = np.full((V, 2), np.nan, np.float32) if extents else None
    if good.any():  # only the points near each jaw's extreme matter from here on
        if extents:
            extent[good] = np.stack([lo, hi], 1)
        starts, _ = segments(np.bincount(sub, minlength=int(good.sum())))
        got = hands.take(el)  # (N, trusted) or (N, trusted, outline shift)
        N, tr, shift = got[0], got[1], (got[2] if len(got) > 2 else None)
        contact = None  # a skirt's point is a contact only where the fingers' height spans its outline
        if shift is not None:
            contact = np.isnan(shift) | (np.abs(z_b + np.nan_to_num(shift)) <= _F(hand.hand_height / 2.0))
        ok_g, q_g, t_g = antipodal_test(x_b, r_b, z_b, N, tr, lo[sub], hi[sub], starts, sub, cfg, contact)
        ok[good], quality[good], target[good] = ok_g, q_g, t_g
    clock.lap("antipodal")
    if extents:
        return owner, ok, dv, yc[owner], quality, target, shallow, extent
    return owner, ok, dv, yc[owner], quality, target, shallow


def _closing_bands(hands: Hands, rel, out_c, reach, sets, hand: HandGeometry, cfg: SamplerConfig):
    """numpy reference of :func:`grasp.sampler.kernels.closing_bands` for the variants ``sets``
    (``[(owner hands, depths)]``, the deepest hands first, ``reach (H,)`` their closing regions'
    depth): ``good (V,)``, the good variants' extents ``lo, hi``, and their band points (element
    ids, rank of their variant among the good ones, ``x, rel, z``)."""
    H, X, hid = hands.n_hands, hands.X, hands.hid
    tip, m = hand.tip_x, cfg.margin
    # the deepest hand's closing region is scanned once; a shallower variant's is a subset of it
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
            r_s = _F(d[0] + tip + m) if len(d) else _F(-BIG)
            sel = np.flatnonzero((vmap[h0] >= 0) & (x0 <= r_s))
            v = vmap[h0[sel]]
        sels.append(sel)
        vids.append(v)
        off_v += len(own)
    dv = np.concatenate([s[1] for s in sets]).astype(float)
    sel, vid = np.concatenate(sels), np.concatenate(vids)
    V = len(dv)
    inside = zin0[sel] & (x0[sel] <= (dv + tip).astype(np.float32)[vid])
    good = np.bincount(vid[inside], minlength=V) >= cfg.min_support
    if not good.any():
        e = np.zeros(0, np.int64)
        f = np.zeros(0, np.float32)
        return good, f, f, e, e, f, f, f
    k = good[vid]
    sel, vid = sel[k], vid[k]
    gid = np.cumsum(good) - 1
    sub = gid[vid]
    starts, _ = segments(np.bincount(sub, minlength=int(good.sum())))
    r = r0[sel]
    lo, hi = seg_min(r, starts), seg_max(r, starts)
    band = _F(max(cfg.contact_band, cfg.first_touch))
    k = np.flatnonzero((r <= (lo + band)[sub]) | (r >= (hi - band)[sub]))
    sel, sub, r = sel[k], sub[k], r[k]
    return good, lo, hi, el0[sel], sub, x0[sel], r, z0[sel]
