"""Vessels: handled and open containers of revolution (mugs, pans, bowls, baskets, funnels ...)."""
from __future__ import annotations

import numpy as np

from grasp.objects.parts import Parts
from grasp.objects.primitives import bezier, circle, lathe, place, rot, rounded_bar, slab, superellipse, sweep, warp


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
