"""Stage 4: the antipodal test on the contact patches of the jaws (friction cones, first touch,
the line between the patches) and the contact normal the closing axis is turned onto."""
from __future__ import annotations

import numpy as np

from grasp.sampler.config import SamplerConfig
from grasp.sampler.ragged import BIG, seg_count, seg_max, seg_min, seg_sum

__all__ = ["antipodal_test"]

_F = np.float32


def antipodal_test(X, rel, Z, N, trusted, lo, hi, starts, hid, cfg: SamplerConfig, contact=None):
    """Antipodal test on the contact patches of hands whose closing-region points (grown by the
    collision margin) are given flat, hand after hand: ``X, rel, Z (T,) float32`` approach, lateral
    (relative to the jaws' centre) and height coordinates, ``N (3, T)`` normals in the hand frame,
    ``trusted (T,) bool``; segments ``starts (H,)``, ``hid (T,)``.
    Returns ``ok (H,) bool``, ``quality (H,) float`` and ``target (H, 3) float``, the mean contact
    normal (hand frame, signed towards +y) that the closing axis should be aligned with.
    ``contact``: optional ``(T,) bool``, the points that may be contacts; the others (a skirt under
    an outline the fingers do not span) set the extremes but are left out of the test, and each jaw
    must first touch at least one contact.
    """
    st = starts
    cos_mu = np.cos(np.radians(cfg.friction_deg))
    left = rel <= lo + _F(cfg.contact_band)
    right = rel >= hi - _F(cfg.contact_band)
    if contact is not None:
        left, right = left & contact, right & contact
    ny = N[1]
    align = np.abs(ny)
    cone = (align >= _F(cos_mu)) & trusted
    gl, gr = left & cone, right & cone
    n_l, n_r = seg_count(gl, st), seg_count(gr, st)
    r_l, r_r = seg_count(left & trusted, st), seg_count(right & trusted, st)
    ok = (n_l >= cfg.min_contacts) & (n_r >= cfg.min_contacts)
    ok &= (n_l >= cfg.min_cone_fraction * r_l) & (n_r >= cfg.min_cone_fraction * r_r)
    # first touch: the points right at each jaw's extreme must be trusted and inside the cone
    if cfg.first_touch_height_cos < 1.0:
        # ... leaving out points whose normal lies along the fingers' height (the top of a rim seen
        # from above, within the depth noise of a jaw's extreme): the first touch is then the
        # extreme of the others, and each jaw must have one
        side = np.abs(N[2]) < _F(cfg.first_touch_height_cos)
        lo2 = seg_min(np.where(side, rel, BIG), st)[hid]
        hi2 = seg_max(np.where(side, rel, -BIG), st)[hid]
        tl = side & (rel <= lo2 + _F(cfg.first_touch))
        tr = side & (rel >= hi2 - _F(cfg.first_touch))
    else:
        tl = rel <= lo + _F(cfg.first_touch)
        tr = rel >= hi - _F(cfg.first_touch)
    if contact is not None:
        tl, tr = tl & contact, tr & contact
    if contact is not None or cfg.first_touch_height_cos < 1.0:  # some points were left out: each jaw needs one
        ok &= (seg_count(tl, st) > 0) & (seg_count(tr, st) > 0)
    cone_t = (align >= _F(np.cos(np.radians(cfg.first_touch_deg)))) & trusted
    ok &= seg_count(tl & cone_t, st) >= cfg.first_touch_fraction * seg_count(tl, st)
    ok &= seg_count(tr & cone_t, st) >= cfg.first_touch_fraction * seg_count(tr, st)
    with np.errstate(invalid="ignore", divide="ignore"):
        c_l = np.stack([seg_sum(w * gl, st) / n_l for w in (X, rel, Z)], axis=1)
        c_r = np.stack([seg_sum(w * gr, st) / n_r for w in (X, rel, Z)], axis=1)
        v = c_r - c_l
        width = v[:, 1]
        line_ok = (width <= 2 * cfg.contact_band) | (width / np.linalg.norm(v, axis=1) >= cos_mu)
        ok &= line_ok
        score = np.clip((align - _F(cos_mu)) / _F(1.0 - cos_mu), 0.0, 1.0) * trusted
        q_l = seg_sum(score * left, st) / np.maximum(r_l, 1)
        q_r = seg_sum(score * right, st) / np.maximum(r_r, 1)
        sign = np.sign(ny) * (gl | gr)
        target = np.stack([seg_sum(N[i] * sign, st) for i in range(3)], axis=1)
        target /= np.maximum(np.linalg.norm(target, axis=1, keepdims=True), 1e-12)
    return ok, np.nan_to_num(np.minimum(q_l, q_r)), target
