"""Flat or soft objects: book, sponge, cloth, coat hanger, charger, remote, flashlight, cookie cutter."""
from __future__ import annotations

import numpy as np

from grasp.objects.parts import Parts
from grasp.objects.primitives import box, circle, heightfield, lathe, place, rot, rounded_bar, smooth_path, superellipse, sweep, warp


def flat(p, rng):
    """Book, sponge, dust cloth, coat hanger, charger, remote control, flashlight, cookie cutter."""
    P = Parts()
    style = p["style"]
    s = []
    if style == "book":
        cover, pages, spine = P("cover", "body"), P("pages", "opening"), P("spine", "handle")
        L, W, T, c = p["length"], p["width"], p["thick"], 0.0025
        s.append(box([-L / 2, -W / 2, 0], [L / 2, W / 2, c], cover))
        s.append(box([-L / 2, -W / 2, T - c], [L / 2, W / 2, T], cover))
        s.append(box([-L / 2 + 0.002, -W / 2 + 0.004, c * 0.5], [L / 2 - 0.003, W / 2 - 0.003, T - c * 0.5], pages))
        path = np.linspace([-L / 2, -W / 2 + 0.006, T / 2], [L / 2, -W / 2 + 0.006, T / 2], 6)
        s.append(sweep(path, superellipse(0.0075, T / 2, 2.2, 24), spine, up=[0, 0, 1]))
    elif style == "sponge":
        foam, pad = P("sponge", "handle"), P("scourer", "working")
        L, W, T, tp = p["length"], p["width"], p["thick"], p.get("pad_t", 0.006)
        wob = lambda v: v + 0.0006 * np.sin(v * 700) * (v[:, 2:3] > 0.001)  # noqa: E731
        s.append(warp(box([-L / 2, -W / 2, 0], [L / 2, W / 2, T], foam), wob))
        s.append(box([-L / 2 + 0.0005, -W / 2 + 0.0005, T - 0.001], [L / 2 - 0.0005, W / 2 - 0.0005, T + tp], pad))
    elif style == "cloth":
        gathered, flat_ = P("gathered", "handle"), P("cloth", "working")
        L, W, T = p["length"], p["width"], p["thick"]
        k1, k2, ph = rng.uniform(20, 40), rng.uniform(15, 35), rng.uniform(0, 6)
        gx = p.get("gather", 0.35)

        def top(X, Y):
            u = (X + L / 2) / L
            hump = p.get("hump", 0.03) * np.exp(-((u - 0.12) / 0.14) ** 2)
            return T + hump + 0.003 * (1 + np.sin(k1 * X + ph) * np.cos(k2 * Y)) + 0.004 * np.exp(-((u - 0.12) / 0.14) ** 2) * np.sin(60 * Y) ** 2

        s.append(heightfield(L, W, top, lambda x, y: gathered if (x + L / 2) / L < gx else flat_, nx=32, ny=24))
    elif style == "hanger":
        hook, frame = P("hook", "handle"), P("frame", "working")
        W, H, r = p["width"], p["height"], p["wire_r"]
        tri = np.array([[-W / 2, 0, 0], [0, H, 0], [W / 2, 0, 0]])
        loop = smooth_path(tri, 90, 4, closed=True) + [0, 0, r * 1.4]
        sec = superellipse(r * p.get("flatness", 1.0), r, 2.5, 12)
        s.append(sweep(loop, sec, frame, closed=True, up=[0, 0, 1]))
        hr = p.get("hook_r", 0.02)
        th = np.linspace(np.pi, -np.pi * 0.6, 40)
        stem = np.linspace([0, H - 0.01, 0], [0, H + 0.03, 0], 6)[:-1]
        arc = np.c_[hr + hr * np.cos(th), H + 0.03 + hr * np.sin(th), np.zeros(40)]
        hookp = smooth_path(np.concatenate([stem, arc]), 50, 1) + [0, 0, r * 1.4]
        s.append(sweep(hookp, circle(r * 0.9, 12), hook, up=[0, 0, 1]))
    elif style == "charger":
        case, prong = P("case", "body"), P("prongs", "working")
        L, W, T = p["length"], p["width"], p["thick"]
        s.append(rounded_bar([-L / 2, 0, T / 2], [L / 2, 0, T / 2], W / 2, T / 2, case, p=5))
        for y in (-0.006, 0.006):
            s.append(box([L / 2 - 0.002, y - 0.0008, T / 2 - 0.003], [L / 2 + 0.018, y + 0.0008, T / 2 + 0.003], prong))
        if p.get("cord"):
            cord = P("cord", "handle")
            path = smooth_path([[-L / 2 + 0.002, 0, T / 2], [-L / 2 - 0.04, 0.01, 0.003], [-L / 2 - 0.09, -0.03, 0.003], [-L / 2 - 0.12, 0.02, 0.003]], 40, 2)
            s.append(sweep(path, circle(0.0025, 10), cord))
    elif style == "remote":
        case, buttons = P("case", "handle"), P("buttons", "working")
        L, W, T = p["length"], p["width"], p["thick"]
        s.append(rounded_bar([-L / 2, 0, T / 2], [L / 2, 0, T / 2], W / 2, T / 2, case, p=5))
        nb = p.get("rows", 6)
        for i in range(nb):
            for j in (-1, 0, 1):
                x = L / 2 - 0.025 - i * (L * 0.6 / nb)
                s.append(place(lathe([[0, 0], [0.0045, 0], [0.004, 0.003], [0, 0.003]], [buttons] * 3, 12), t=[x, j * W * 0.27, T - 0.001]))
    elif style == "flashlight":
        barrel, head, tail = P("barrel", "handle"), P("head", "working"), P("tail", "body")
        L, r, hr = p["length"], p["radius"], p["head_r"]
        hl = p.get("head_len", 0.04)
        prof = [[0, 0], [r * 0.95, 0], [r, 0.01], [r, L - hl], [hr, L - hl * 0.4], [hr, L], [0, L]]
        labs = [tail, tail, barrel, head, head, head]
        fl = place(lathe(prof, labs, 40), rot("y", 90), t=[-L / 2, 0, hr])
        s.append(fl)
        s.append(rounded_bar([-L * 0.05, 0, hr + r - 0.002], [L * 0.05, 0, hr + r - 0.002], 0.005, 0.004, tail, p=3))
    elif style == "cookie_cutter":
        edge, rim = P("edge", "working"), P("rim", "handle")
        R, H, shape = p["radius"], p["height"], p.get("shape", "star")
        a = np.linspace(0, 2 * np.pi, 120, endpoint=False)
        if shape == "star":
            rr = R * (0.8 + 0.2 * np.cos(5 * a))
        elif shape == "oval":
            rr = R / np.sqrt((np.cos(a) / 1.0) ** 2 + (np.sin(a) / 0.65) ** 2)
        elif shape == "flower":
            rr = R * (0.82 + 0.18 * np.cos(6 * a))
        else:
            rr = np.full_like(a, R)
        if rr is not None:
            outline = np.c_[rr * np.cos(a), rr * np.sin(a)]
        path = np.c_[outline, np.full(len(outline), 0.0)]
        wall = p.get("wall", 0.0012)
        s.append(sweep(path + [0, 0, H * 0.5], superellipse(wall, H * 0.5, 6, 12), edge, closed=True, up=[0, 0, 1]))
        s.append(sweep(path + [0, 0, H - 0.002], superellipse(0.0028, 0.0025, 2.5, 12), rim, closed=True, up=[0, 0, 1]))
    else:
        raise ValueError(f"unknown flat style {style!r}")
    return s, P.items
