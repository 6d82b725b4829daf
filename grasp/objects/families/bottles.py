"""Bottles and sprayers: bottles, atomizers, aerosols, shakers, mills, kegs, and the hose nozzle."""
from __future__ import annotations

import numpy as np

from grasp.objects.parts import Parts
from grasp.objects.primitives import lathe, place, rod, rot, rounded_bar, warp


def bottle(p, rng):
    """Closed bottle of revolution: body, shoulder/neck, mouth or cap; sprayer head, keg tap."""
    P = Parts()
    style = p.get("style", "bottle")
    R, H = p["radius"], p["height"]
    solids = []
    if style == "keg":
        body, rim, tap = P("body", "body"), P("rim", "handle"), P("tap", "opening")
        z = np.linspace(0, H, 16)
        r = R * (0.85 + 0.15 * np.sin(np.pi * z / H))
        prof = np.concatenate([[[0, 0]], np.c_[r, z], [[0, H]]])
        solids.append(lathe(prof, [body] * (len(prof) - 1), 48))
        for zz in (0.0, H - 0.025):
            solids.append(lathe([[R * 0.8, zz], [R * 0.88, zz], [R * 0.88, zz + 0.025], [R * 0.8, zz + 0.025]], [rim] * 4, 48, ring=True))
        solids.append(rounded_bar([R * 0.8, 0, H * 0.15], [R + 0.035, 0, H * 0.15], 0.008, 0.008, tap, p=2))
        solids.append(rounded_bar([R + 0.03, 0, H * 0.15 - 0.02], [R + 0.03, 0, H * 0.15 + 0.03], 0.006, 0.006, tap, p=2))
        return solids, P.items
    body = P("body", "handle" if style == "mill" else "body")
    neck_r, neck_h, shoulder = p.get("neck_r", R * 0.35), p.get("neck_h", 0.0), p.get("shoulder", 0.03)
    zb = H - neck_h - shoulder
    prof = [[0, 0], [R * 0.95, 0], [R, 0.006]]
    if style == "mill":
        z = np.linspace(0.006, zb, 12)
        w = 1 - p.get("waist", 0.2) * np.sin(np.pi * (z / zb)) ** 2
        prof += list(np.c_[R * w, z][1:])
    else:
        prof += [[R, zb]]
    t = np.linspace(0, 1, 6)[1:]
    prof += list(np.c_[neck_r + (R - neck_r) * np.cos(t * np.pi / 2) ** 1.5, zb + shoulder * t])
    if neck_h > 0:
        prof += [[neck_r, zb + shoulder + neck_h]]
    n_body = len(prof) - 1
    labs = [body] * n_body
    if neck_h > 0 and style == "bottle":
        neck = P("neck", "handle")
        labs = [body] * (n_body - 1) + [neck]
    prof += [[0, prof[-1][1]]]
    labs += [labs[-1]]
    solids.append(lathe(prof, labs, 48))
    ztop = prof[-1][1]
    if style == "bottle":
        cap = P("mouth", "opening")
        ch = p.get("cap_h", 0.015)
        solids.append(lathe([[0, ztop - 0.004], [neck_r * 1.15, ztop - 0.004], [neck_r * 1.15, ztop + ch], [0, ztop + ch]], [cap] * 3, 32))
    elif style in ("atomizer", "aerosol"):
        col = P("collar", "body")
        head = P("sprayer", "working")
        noz = P("nozzle", "opening")
        cr, chh = neck_r * 1.25, p.get("cap_h", 0.012)
        solids.append(lathe([[0, ztop - 0.003], [cr, ztop - 0.003], [cr, ztop + chh], [0, ztop + chh]], [col] * 3, 32))
        hr, hh = p.get("head_r", neck_r * 0.9), p.get("head_h", 0.018)
        solids.append(lathe([[0, ztop + chh - 0.002], [hr, ztop + chh - 0.002], [hr, ztop + chh + hh * 0.8], [hr * 0.7, ztop + chh + hh], [0, ztop + chh + hh]], [head] * 4, 32))
        zn = ztop + chh + hh * 0.55
        solids.append(rod([hr * 0.5, 0, zn], [hr + p.get("nozzle_len", 0.006), 0, zn], 0.0025, noz))
        if p.get("trigger"):  # trigger sprayer: a long nozzle arm and a trigger below it
            solids.append(rounded_bar([0, 0, zn], [hr + 0.035, 0, zn], 0.009, 0.007, head, p=3))
            solids.append(rounded_bar([hr + 0.01, 0, zn - 0.005], [hr + 0.018, 0, zn - 0.04], 0.006, 0.003, head, p=3, up=[1, 0, 0]))
    elif style == "shaker":
        cap = P("cap", "opening")
        ch = p.get("cap_h", 0.02)
        t = np.linspace(0, 1, 6)
        cp = [[0, ztop - 0.004], [neck_r * 1.12, ztop - 0.004]] + list(np.c_[neck_r * 1.12 * np.cos(t * np.pi / 2) ** 0.6, ztop + ch * np.sin(t * np.pi / 2)][:-1]) + [[0, ztop + ch]]
        cap_s = lathe(cp, [cap] * (len(cp) - 1), 32)
        solids.append(warp(cap_s, lambda v: v - np.c_[0 * v[:, :2], 0.0004 * (np.cos(v[:, 0] * 900) * np.cos(v[:, 1] * 900) > 0.7) * (v[:, 2] > ztop)]))
    elif style == "mill":
        crown, base = P("crown", "working"), P("base", "opening")
        ch = p.get("cap_h", 0.03)
        solids.append(lathe([[0, ztop - 0.004], [neck_r * 1.1, ztop - 0.004], [neck_r * 1.1, ztop + ch * 0.6], [neck_r * 0.4, ztop + ch * 0.9], [neck_r * 0.4, ztop + ch], [0, ztop + ch]], [crown] * 5, 32))
        solids.append(lathe([[R * 0.55, -0.0], [R * 1.02, 0.0], [R * 1.02, 0.012], [R * 0.55, 0.012]], [base] * 4, 48, ring=True))
    return solids, P.items



def spray_gun(p, rng):
    """Hose nozzle: a pistol grip (handle), a barrel (body), a tip (opening), a trigger."""
    P = Parts()
    grip, barrel, tip = P("grip", "handle"), P("barrel", "body"), P("tip", "opening")
    L, r = p["barrel_len"], p["barrel_r"]
    gl = p["grip_len"]
    zb = r
    prof = [[0, 0], [r, 0], [r, L * 0.8], [r * 0.7, L], [0, L]]
    s = [place(lathe(prof, [barrel] * 4, 32), rot("y", 90), t=[0, 0, zb])]
    s.append(place(lathe([[0, 0], [r * 0.7, 0], [r * 0.55, 0.03], [0, 0.03]], [tip] * 3, 32), rot("y", 90), t=[L - 0.002, 0, zb]))
    ang = np.radians(p.get("grip_angle", 110))
    start = np.array([0.015, 0, zb])
    end = start + gl * np.array([np.cos(ang), 0, 0]) + np.array([0, 0, 0])
    # lying on its side: the grip goes along -x and down in y
    end = start + gl * np.array([np.cos(ang), -np.sin(ang), 0])
    s.append(rounded_bar(start, end, p["grip_w"], p["grip_w"] * 0.8, grip, p=3, up=[0, 0, 1]))
    trig = P("trigger", "body")
    s.append(rounded_bar(start + [0.03, -0.01, 0], start + [0.03 + 0.5 * gl * np.cos(ang), -0.01 - 0.6 * gl * np.sin(ang), 0], 0.006, 0.005, trig, p=3, up=[0, 0, 1]))
    return s, P.items
