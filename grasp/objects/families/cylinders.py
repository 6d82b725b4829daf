"""Cylinders: rolling pins (with handles or French) and a hand roller, lying along x."""
from __future__ import annotations

import numpy as np

from grasp.objects.parts import Parts
from grasp.objects.primitives import lathe, place, rot, smooth_path, superellipse, sweep


def cylinder(p, rng):
    """Rolling pin (with handles or tapered French pin) and a hand roller, lying along x."""
    P = Parts()
    style = p["style"]
    s = []
    if style == "pin":
        barrel, handle = P("barrel", "working"), P("handles", "handle")
        L, R = p["length"], p["radius"]
        prof = [[0, 0], [R * 0.9, 0], [R, 0.006], [R, L - 0.006], [R * 0.9, L], [0, L]]
        s.append(place(lathe(prof, [barrel] * 5, 48), rot("y", 90), t=[-L / 2, 0, R]))
        hl, hr = p["handle_len"], p["handle_r"]
        prof = [[0, 0], [hr * 0.6, 0], [hr, hl * 0.3], [hr, hl * 0.8], [hr * 0.7, hl], [0, hl]]
        hs = lathe(prof, [handle] * 5, 32)
        s.append(place(hs, rot("y", 90), t=[L / 2 - 0.005, 0, R]))
        s.append(place(hs, rot("y", -90), t=[-L / 2 + 0.005, 0, R]))
    elif style == "french":
        barrel, handle = P("barrel", "working"), P("ends", "handle")
        L, R = p["length"], p["radius"]
        z = np.linspace(0, L, 21)
        u = z / L
        r = R * (0.45 + 0.55 * np.sin(np.pi * u) ** 0.5)
        r[0] = r[-1] = R * 0.3
        prof = np.concatenate([[[0, 0]], np.c_[r, z], [[0, L]]])
        mid = 0.5 * (z[1:] + z[:-1]) / L
        labs = [handle] + [handle if (m < 0.18 or m > 0.82) else barrel for m in mid] + [handle]
        s.append(place(lathe(prof, labs, 48), rot("y", 90), t=[-L / 2, 0, R]))
    elif style == "roller":  # lint roller: roller on a frame with a handle
        roller, frame, handle = P("roller", "working"), P("frame", "body"), P("handle", "handle")
        W, R = p["length"], p["radius"]
        s.append(place(lathe([[0, 0], [R, 0], [R, W], [0, W]], [roller] * 3, 48), rot("x", -90), t=[0, -W / 2, R]))
        path = smooth_path([[0, -W / 2 - 0.003, R], [0, -W / 2 - 0.012, R], [-R - 0.02, -W / 2 - 0.012, R], [-R - 0.03, 0, R]], 30, 2)
        s.append(sweep(path, superellipse(0.004, 0.004, 2.5, 12), frame))
        s.append(sweep(path * [1, -1, 1], superellipse(0.004, 0.004, 2.5, 12), frame))
        hl, hr = p["handle_len"], p["handle_r"]
        prof = [[0, 0], [hr * 0.8, 0], [hr, 0.01], [hr, hl - 0.01], [hr * 0.7, hl], [0, hl]]
        s.append(place(lathe(prof, [handle] * 5, 32), rot("y", -90), t=[-R - 0.025, 0, R]))
    else:
        raise ValueError(f"unknown cylinder style {style!r}")
    return s, P.items
