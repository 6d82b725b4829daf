"""Two-limbed tools on a pivot or hinge: tongs, scissors, clamps, presses, can opener, straightener."""
from __future__ import annotations

import numpy as np

from grasp.objects.parts import Parts
from grasp.objects.primitives import box, circle, lathe, place, rod, rot, rounded_bar, shell, slab, smooth_path, superellipse, sweep


def limbs(p, rng):
    """Two limbs on a pivot: tongs, scissors, spring clamp, garlic press, squeezer, can opener,
    hair straightener. Limbs lie in the xy plane (on their side), handles at -x."""
    P = Parts()
    style = p["style"]
    solids = []
    if style == "tongs":
        L, spread, w, t = p["length"], p["spread"], p["limb_w"], p["limb_t"]
        hinge, hl, gl = P("hinge", "body"), P("handles", "handle"), P("grips", "working")
        grip_frac = p.get("grip_frac", 0.3)
        for s in (1, -1):
            x = np.linspace(0, L, 24)
            y = s * (0.008 + spread / 2 * (x / L) ** 0.8)
            path = np.c_[x, y, np.full(24, w)]
            seg_x = 0.5 * (x[1:] + x[:-1])
            labs = np.where(seg_x > L * (1 - grip_frac), gl, hl)
            sc = np.c_[np.ones(24), np.where(x > L * (1 - grip_frac), 1.25, 1.0)]
            solids.append(sweep(path, superellipse(t / 2, w, 4, 20), labs, scale=sc, up=[0, 0, 1]))
            # scalloped pad at the tip, turned inwards
            pad = rounded_bar([L - 0.035, s * (0.008 + spread / 2) - s * 0.004, w], [L + 0.004, s * (0.008 + spread / 2) - s * 0.006, w], 0.004, w * 1.2, gl, p=3)
            solids.append(pad)
        solids.append(place(lathe([[0, 0], [0.012, 0], [0.012, 2 * w + 0.002], [0, 2 * w + 0.002]], [hinge] * 3, 32), t=[0.004, 0, -0.001]))
    elif style == "scissors":
        bl, hl, pv = P("blades", "working"), P("handles", "handle"), P("pivot", "body")
        L, W, ang = p["blade_len"], p["blade_w"], p.get("open_deg", 12)
        for k, s in enumerate((1, -1)):
            z = 0.0016 + k * 0.0032
            o = np.array([[-0.012, -W / 2], [L * 0.6, -W / 2], [L, -W * 0.05], [L, W * 0.05], [L * 0.5, W / 2], [-0.012, W / 2]])
            blade = place(slab(o, 0.0015, bl, z=z), rot("z", s * ang / 2))
            solids.append(blade)
            # finger loop behind the pivot
            lr = p["loop_r"] * (1.0 if k == 0 else 1.25)
            c = np.array([-p["shank_len"] - lr, 0, 0])
            a = np.linspace(0, 2 * np.pi, 36, endpoint=False)
            loop = np.c_[c[0] + lr * 1.3 * np.cos(a), lr * np.sin(a), np.full(36, 0.0045)]
            R = rot("z", s * ang / 2 + s * 4)
            solids.append(place(sweep(loop, superellipse(0.0035, 0.0045, 3, 12), hl, closed=True, up=[0, 0, 1]), R))
            shank = rounded_bar([-0.014, 0, 0.0045], [c[0] + lr * 1.2, s * 0.0, 0.0045], 0.005, 0.0042, hl, p=3)
            solids.append(place(shank, R))
        solids.append(place(lathe([[0, 0], [0.005, 0], [0.005, 0.009], [0, 0.009]], [pv] * 3, 20), t=[0, 0, -0.0001]))
    elif style == "straightener":  # hinge at x = 0, arms along +x, heated plates at the far half
        hn, hl, pl = P("hinge", "body"), P("arms", "handle"), P("plates", "working")
        L, w, t = p["length"], p["arm_h"], p["arm_t"]
        frac = p.get("plate_frac", 0.5)
        for s in (1, -1):
            y0, y1 = s * (t + 0.002), s * (t + 0.002 + p.get("gap", 0.006))
            solids.append(rounded_bar([0.0, y0, w], [L * (1 - frac) + 0.005, (y0 + y1) / 2, w], t, w, hl, p=4))
            solids.append(rounded_bar([L * (1 - frac), (y0 + y1) / 2, w], [L, y1, w], t, w, pl, p=4))
        solids.append(place(lathe([[0, 0], [t * 2.2, 0], [t * 2.2, 2 * w], [0, 2 * w]], [hn] * 3, 24), t=[0.0, 0, 0.0]))
        cord = P("cord", "body")
        solids.append(sweep(smooth_path([[0, 0, w], [-0.04, 0.0, 0.004], [-0.08, 0.02, 0.003]], 20, 2), circle(0.003, 10), cord))
    else:  # pliers-like: pivot at the origin, handles diverge along -x, head at +x
        hl, pv = P("handles", "handle"), P("pivot", "body")
        L, w, th = p["handle_len"], p["handle_w"], p["handle_t"]
        ang = p.get("open_deg", 12)
        zc = th
        for s in (1, -1):
            path = smooth_path([[0.01, s * 0.004, zc], [-L * 0.3, s * 0.012, zc], [-L, s * (0.012 + L * np.tan(np.radians(ang / 2))), zc]], 16, 2)
            solids.append(sweep(path, superellipse(w / 2, th, 3, 20), hl, up=[0, 0, 1]))
        solids.append(place(lathe([[0, 0], [0.009, 0], [0.009, 2 * th + 0.004], [0, 2 * th + 0.004]], [pv] * 3, 24), t=[0, 0, -0.001]))
        if style == "clamp":
            jl = P("jaws", "working")
            J = p["jaw_len"]
            for s in (1, -1):
                solids.append(rounded_bar([0.0, s * 0.006, zc], [J, s * 0.003, zc], 0.004, th * 1.1, jl, p=3))
                solids.append(rounded_bar([J - 0.012, s * 0.002, zc], [J, s * 0.002, zc], 0.003, th * 1.4, jl, p=3))
            sp = P("spring", "body")
            a = np.linspace(0, 2 * np.pi * 3, 60)
            coil = np.c_[-0.004 + 0.008 * a / a[-1], 0.012 * np.cos(a), zc + 0.012 * np.sin(a)]
            solids.append(sweep(coil, circle(0.0012, 8), sp))
        elif style == "press":
            cl = P("chamber", "working")
            C = p["chamber_len"]
            solids.append(box([-C - 0.01, -0.018, 0], [-0.01, 0.018, zc * 2 + 0.01], cl))
        elif style == "squeezer":
            cl = P("cups", "working")
            r = p["cup_r"]
            cup = shell(r, r * 0.8, 0.0025, cl, cl, cl, flat=0.2, segments=32)
            solids.append(place(cup, rot("x", 90), t=[-r - 0.01, -0.004, zc + 0.0]))
            solids.append(place(cup, rot("x", -90), t=[-r - 0.01, 0.004, zc]))
        elif style == "can_opener":
            hd, wl, kl = P("head", "body"), P("wheel", "working"), P("key", "body")
            solids.append(box([-0.005, -0.015, 0], [0.04, 0.015, 2 * th], hd))
            solids.append(place(lathe([[0, 0], [0.011, 0], [0.011, 0.003], [0, 0.003]], [wl] * 3, 32), rot("x", 90), t=[0.028, -0.015, 0.011]))
            solids.append(rod([0.02, 0, 2 * th - 0.002], [0.02, 0, 2 * th + 0.018], 0.004, kl))
            solids.append(rounded_bar([0.02, -0.03, 2 * th + 0.018], [0.02, 0.03, 2 * th + 0.018], 0.008, 0.004, kl, p=3, up=[1, 0, 0]))
        else:
            raise ValueError(f"unknown limbs style {style!r}")
    return solids, P.items
