"""Long-handled tools with a working head, bladed tools, and the masher, scrub brush and grater."""
from __future__ import annotations

import numpy as np

from grasp.objects.parts import Parts
from grasp.objects.primitives import box, circle, lathe, place, rod, rot, rounded_bar, shell, slab, smooth_path, superellipse, sweep, warp


def _handle(P, p, x0=0.0, z0=None, name="handle"):
    """A rounded handle along -x from ``x0``; returns the solid and the handle's centre height."""
    hl, hw, ht = p["handle_len"], p["handle_w"], p.get("handle_t", p["handle_w"])
    z0 = ht if z0 is None else z0
    lab = P(name, "handle")
    n = 16
    x = np.linspace(x0 - hl, x0, n)
    taper = p.get("handle_taper", 0.85)
    u = (x - x[0]) / hl
    sc = taper + (1 - taper) * np.sin(np.pi * np.clip(u * 0.9 + 0.1, 0, 1)) if p.get("handle_bulge") else 1.0 - (1 - taper) * u
    sc = np.maximum(sc, 0.3)
    end = np.linspace(1, 1, n)
    end[0] = 0.75  # rounded butt
    path = np.c_[x, np.zeros(n), np.full(n, z0)]
    shape = superellipse(hw, ht, p.get("handle_p", 2.6), 24)
    return sweep(path, shape, lab, scale=np.c_[sc * end, sc * end], up=[0, 0, 1]), z0


def tool(p, rng):
    """Handle along -x, optional neck, and a working head at +x (kind ``p["head"]``)."""
    P = Parts()
    head = p["head"]
    hw, ht = p["handle_w"], p.get("handle_t", p["handle_w"])
    solids = []
    if head in ("spoon", "ladle", "skimmer", "scoop"):
        a, d = p["bowl_r"], p["bowl_depth"]
        wall = p.get("bowl_wall", 0.002)
        name = p.get("head_name", "bowl")
        lab = P(name, "working")
        bowl = shell(a, d, wall, lab, lab, lab, flat=p.get("bowl_flat", 0.3))
        el = p.get("bowl_elong", 1.0)
        solids.append(place(bowl, t=[a * el - wall, 0, 0], scale=[el, 1, 1]))
        # neck from the bowl rim, rising, then the handle going back down towards the table
        nl = p.get("neck_len", 0.05)
        rise = np.radians(p.get("handle_rise", 15.0))
        neck_lab = P("neck", "body") if p.get("neck_part", True) else P(p.get("handle_name", "handle"), "handle")
        p0 = np.array([0.002, 0.0, d - wall])
        hlen = p["handle_len"]
        p1 = p0 + nl * np.array([-np.cos(rise), 0, np.sin(rise) + p.get("neck_lift", 0.0)])
        hook = p.get("hook", 0.0)
        slope = np.radians(p.get("handle_slope", -3.0))
        pts = p1 + np.linspace(0, 1, 10)[1:, None] * hlen * np.array([-np.cos(slope), 0, np.sin(slope)])
        full = np.concatenate([[p0], smooth_path(np.array([p0, p1, pts[-1]]), 30, 2)[1:]])
        if hook:  # ladle: hooked end
            full = np.concatenate([full, full[-1] + hook * np.array([[-0.5, 0, -0.2], [-0.9, 0, -0.7], [-1.0, 0, -1.3]])])
            full = smooth_path(full, 40, 2)
        s = np.r_[0, np.cumsum(np.linalg.norm(np.diff(full, axis=0), axis=1))]
        u = s / s[-1]
        neck_frac = nl / s[-1]
        seg_u = 0.5 * (u[1:] + u[:-1])
        hlab = P(p.get("handle_name", "handle"), "handle")
        labs = np.where(seg_u < neck_frac, neck_lab, hlab)
        w = np.interp(u, [0, neck_frac, min(neck_frac + 0.15, 0.95), 1], [0.35, 0.45, 1.0, 0.9])
        sc = np.c_[w * hw, w * ht]
        solids.append(sweep(full, superellipse(1, 1, p.get("handle_p", 2.6), 20), labs, scale=sc, up=[0, 1, 0]))
        return solids, P.items
    # Straight tools: handle along -x at height z0, head from x = 0.
    neck_len = p.get("neck_len", 0.0)
    h_solid, z0 = _handle(P, p, x0=-neck_len, z0=p.get("handle_z"), name=p.get("handle_name", "handle"))
    solids.append(h_solid)
    if neck_len > 0:
        nlab = P(p.get("neck_name", "neck"), "body")
        nr = p.get("neck_r", 0.004)
        drop = p.get("neck_drop", 0.0)
        path = smooth_path([[-neck_len - 0.01, 0, z0], [-neck_len * 0.4, 0, z0 - drop * 0.2], [0.005, 0, z0 - drop]], 16, 2)
        solids.append(sweep(path, superellipse(nr * p.get("neck_flat", 1.0), nr, 2.5, 16), nlab, up=[0, 1, 0]))
        z0 = z0 - drop
    solids += _head(P, p, z0, rng)
    return solids, P.items


def _blade_outline(shape: str, L: float, W: float, n: int = 40) -> np.ndarray:
    """Blade outlines in xy from x = 0 (the handle end) to x = L, ``W`` wide (ccw)."""
    t = np.linspace(0, 1, n)
    if shape == "knife":  # straight spine on +y, curved edge rising to the tip
        edge = np.c_[L * t, -W / 2 + W * 0.9 * t**3]
        spine = np.c_[L * t[::-1], np.full(n, W / 2) - W * 0.1 * t[::-1] ** 4]
        return np.concatenate([edge, spine[1:-1]])
    if shape == "rect":  # turner / scraper: slight flare, rounded front corners
        yy = W / 2 * (0.8 + 0.2 * t)
        right = np.c_[L * t * 0.92, -yy]
        a = np.linspace(-np.pi / 2, np.pi / 2, 12)
        front = np.c_[L * 0.92 + 0.08 * L * np.cos(a), W / 2 * np.sin(a)]
        return np.concatenate([right, front[1:-1], right[::-1] * [1, -1]])
    if shape == "round":  # spatula: rounded tip
        a = np.linspace(-np.pi / 2, np.pi / 2, 20)
        side = np.c_[(L - W / 2) * t[:20], np.full(20, -W / 2)]
        front = np.c_[L - W / 2 + W / 2 * np.cos(a), W / 2 * np.sin(a)]
        return np.concatenate([side, front[1:-1], side[::-1] * [1, -1]])
    if shape == "tri":  # pie server: narrow at the handle, wide then pointed
        right = np.c_[L * t, -W / 2 * np.minimum(1, 0.35 + 1.6 * t) * (1 - np.maximum(t - 0.6, 0) * 2.4)]
        return np.concatenate([right[:-1], [[L, 0.0]], right[::-1][1:-1] * [1, -1]])
    if shape == "point":  # trowel: leaf shape
        y = W / 2 * np.sin(np.pi * np.clip(t * 0.9 + 0.1, 0, 1)) ** 0.7 * (1 - t**3)
        right = np.c_[L * t, -np.maximum(y, 0.004)]
        return np.concatenate([right[:-1], [[L, 0.0]], right[::-1][1:-1] * [1, -1]])
    raise ValueError(shape)


def _head(P, p, z0, rng):
    head = p["head"]
    hw, ht = p["handle_w"], p.get("handle_t", p["handle_w"])
    out = []
    if head == "blade":
        lab = P(p.get("head_name", "blade"), "working")
        L, W, t = p["blade_len"], p["blade_w"], p["blade_t"]
        o = _blade_outline(p.get("blade_shape", "knife"), L, W)
        o[:, 0] -= 0.01  # into the handle / neck
        # thinner towards the cutting edge (lower y for knives, the front for turners)
        ht_v = t / 2 * (0.35 + 0.65 * np.clip((o[:, 1] + W / 2) / W * 1.5, 0, 1)) if p.get("blade_shape") == "knife" else np.full(len(o), t / 2)
        bz = p.get("blade_z", z0)
        blade = slab(o, ht_v, lab, centre=[L * 0.4, W * 0.1 if p.get("blade_shape") == "knife" else 0.0], z=bz)
        if p.get("blade_curl"):  # trowel: a trough across the blade
            k = p["blade_curl"]
            blade = warp(blade, lambda v: v + np.c_[0 * v[:, :2], k * v[:, 1] ** 2])
        if p.get("bolster"):
            out.append(rounded_bar([-0.012, 0, z0], [0.004, 0, z0], hw * 0.8, ht * 0.8, P("bolster", "body"), p=3))
        out.append(blade)
    elif head == "peeler":
        fl = P("frame", "body")
        lab = P("blade", "working")
        L, W = p["blade_len"], p["blade_w"]
        for s in (1, -1):
            out.append(rounded_bar([-0.005, s * W / 2, z0], [L, s * W / 2, z0], 0.0025, 0.003, fl, p=2.5, n=6))
        out.append(rounded_bar([L - 0.002, -W / 2, z0], [L + 0.004, W / 2, z0], 0.003, 0.003, fl, p=2.5, up=[0, 0, 1]))
        out.append(slab([[0.004, -W / 2 + 0.002], [L - 0.004, -W / 2 + 0.002], [L - 0.004, W / 2 - 0.006], [0.004, W / 2 - 0.006]], 0.0012, lab, z=z0))
    elif head == "tines":
        lab = P("tines", "working")
        n, L, W = p["n_tines"], p["tine_len"], p["head_w"]
        base = p.get("palm_len", 0.025)
        bt = p.get("tine_t", 0.0025)
        curl = p.get("tine_curl", 0.0)
        palm = slab([[-0.006, -hw * 0.6], [base * 0.6, -W / 2], [base, -W / 2], [base, W / 2], [base * 0.6, W / 2], [-0.006, hw * 0.6]], bt, lab, z=z0)
        out.append(palm)
        tw = p.get("tine_w", W / n * 0.45)
        for k in range(n):
            y = -W / 2 + tw + (W - 2 * tw) * k / max(n - 1, 1)
            x = np.linspace(base - 0.004, base + L, 10)
            path = np.c_[x, np.full(10, y), z0 + curl * ((x - base) / L).clip(0) ** 2]
            sc = np.linspace(1.0, 0.55, 10)
            out.append(sweep(path, superellipse(tw, bt, 2.5, 12), lab, scale=sc, up=[0, 0, 1]))
    elif head == "whisk":
        lab = P("wires", "working")
        L, Rw, n = p["whisk_len"], p["whisk_r"], p["n_wires"]
        r0, wr = hw * 0.55, p.get("wire_r", 0.0013)
        phi = np.linspace(0.02, np.pi - 0.02, 50)
        for k in range(n):
            th = np.pi * k / n + 0.1
            lat = np.cos(phi) * (r0 + (Rw - r0) * np.sin(phi) ** 0.8)
            x = -0.01 + (L + 0.01) * np.sin(phi) ** 0.9
            d = np.array([0, np.cos(th), np.sin(th)])
            off = 0.0015 * (k - n / 2) / n  # keep the loops from meeting at one point
            path = np.stack([x + off, lat * d[1], z0 + lat * d[2]], 1)
            out.append(sweep(path, circle(wr, 8), lab, up=np.cross([1, 0, 0], d) + 1e-9))
    elif head in ("bristle_tuft", "bristle_cyl"):
        lab = P("bristles", "working")
        if head == "bristle_tuft":  # dish brush: a ferrule and a round tuft on the axis
            fer = P("head", "body")
            fr, fl = p["tuft_r"] * 1.05, p.get("ferrule_len", 0.02)
            out.append(place(lathe([[0, 0], [fr, 0], [fr, fl], [0, fl]], [fer] * 3, 32), rot("y", 90), t=[-0.005, 0, z0]))
            tr, tl = p["tuft_r"], p["tuft_len"]
            prof = [[0, 0], [tr * 0.9, 0], [tr, tl * 0.6], [tr * 0.9, tl], [0, tl * 1.02]]
            tuft = place(lathe(prof, [lab] * 4, 32), rot("y", 90), t=[fl - 0.006, 0, z0])
            out.append(warp(tuft, lambda v: v + 0.0006 * np.sin(v * 2400)))
        else:  # bottle brush: long cylinder of bristles around a wire
            wl = P("wire", "body")
            L, rb = p["bristle_len"], p["bristle_r"]
            out.append(rod([-0.01, 0, z0], [p.get("wire_len", 0.03) + L + 0.01, 0, z0], 0.002, wl))
            prof = [[0, 0], [rb * 0.6, 0], [rb, 0.015], [rb, L - 0.01], [rb * 0.5, L], [0, L]]
            b = place(lathe(prof, [lab] * 5, 32), rot("y", 90), t=[p.get("wire_len", 0.03), 0, z0])
            out.append(warp(b, lambda v: v + 0.0012 * np.sin(v * 900)))
    elif head == "paintbrush":
        fer = P("ferrule", "body")
        lab = P("bristles", "working")
        fw, ft, fl = p["brush_w"], p["brush_t"], p.get("ferrule_len", 0.025)
        out.append(rounded_bar([-0.008, 0, z0], [fl, 0, z0], fw / 2, ft / 2, fer, p=4))
        L = p["bristle_len"]
        x = np.linspace(fl - 0.004, fl + L, 10)
        sc = np.c_[np.ones(10), np.linspace(0.95, 0.3, 10)]
        out.append(sweep(np.c_[x, np.zeros(10), np.full(10, z0)], superellipse(fw / 2 * 0.97, ft / 2 * 0.95, 4, 24), lab, scale=sc, up=[0, 0, 1]))
    elif head == "hammer":
        lab = P("head", "working")
        hl_, hr_ = p["head_len"], p["head_r"]
        x = hr_ * 0.8
        path = np.linspace([x, -hl_ * 0.45, z0], [x, hl_ * 0.55, z0], 10)
        sc = np.r_[np.linspace(0.75, 1, 3), np.ones(4), np.linspace(1, 0.7, 3)] if p.get("claw") else np.ones(10)
        shape = superellipse(hr_, hr_ * p.get("head_flat", 1.0), p.get("head_p", 4), 24)
        out.append(sweep(path, shape, lab, scale=sc, up=[0, 0, 1]))
    elif head == "shaft_tip":  # screwdriver
        sl = P("shaft", "body")
        tl = P("tip", "working")
        L, r = p["shaft_len"], p["shaft_r"]
        out.append(rod([-0.01, 0, z0], [L, 0, z0], r, sl))
        out.append(rounded_bar([L - 0.004, 0, z0], [L + 0.012, 0, z0], r * 1.3, r * 0.45, tl, p=4, n=5))
    elif head == "squeegee":
        bl = P("holder", "body")
        lab = P("blade", "working")
        W = p["head_w"]
        out.append(rounded_bar([0.012, -W / 2, z0], [0.012, W / 2, z0], 0.012, 0.01, bl, p=4, up=[0, 0, 1]))
        out.append(rounded_bar([0.028, -W / 2 + 0.003, z0], [0.028, W / 2 - 0.003, z0], 0.009, 0.0025, lab, p=4, up=[0, 0, 1]))
        out.append(rounded_bar([-0.02, 0, z0], [0.015, 0, z0], 0.008, 0.008, bl, p=2))
    elif head == "roller":  # paint roller: wire frame then a roller across
        fl = P("frame", "body")
        lab = P("roller", "working")
        W, rr = p["roller_w"], p["roller_r"]
        xr = p.get("frame_len", 0.06) + rr
        zr = rr
        pts = [[-0.02, 0, z0], [0.03, 0, z0], [0.03, -(W / 2 + 0.015), z0 * 0.5 + zr * 0.5], [xr, -(W / 2 + 0.015), zr], [xr, -(W / 2 - 0.02), zr]]
        out.append(sweep(smooth_path(pts, 40, 3), circle(0.003, 10), fl))
        prof = [[0, 0], [rr, 0], [rr, W], [0, W]]
        out.append(place(lathe(prof, [lab] * 3, 40), rot("x", -90), t=[xr, -W / 2, zr]))
    elif head == "dustpan":
        lab = P("pan", "working")
        lip = P("lip", "opening")
        L, W, wh = p["pan_len"], p["pan_w"], p["wall_h"]
        t = 0.003
        xb = 0.0
        out.append(box([xb, -W / 2, 0], [xb + L, W / 2, t], lab))
        out.append(box([xb + L - 0.02, -W / 2, 0.0005], [xb + L + 0.015, W / 2, t * 0.6], lip))
        for s in (1, -1):
            side = slab([[xb, 0], [xb + L * 0.98, 0], [xb + L * 0.98, 0.006], [xb, wh]], 0.0015, lab)
            out.append(place(side, rot("x", 90), t=[0, s * (W / 2 - 0.0015), 0]))
        out.append(box([xb - t, -W / 2, 0], [xb + t, W / 2, wh], lab))
        out.append(box([xb - t, -W / 2, wh - 0.004], [xb + 0.02, W / 2, wh], lab))
    elif head == "claw":  # back scratcher: a small cupped hand of short curled fingers
        lab = P("claw", "working")
        W, n = p["head_w"], 5
        out.append(slab([[-0.006, -0.006], [0.02, -W / 2], [0.03, -W / 2], [0.03, W / 2], [0.02, W / 2], [-0.006, 0.006]], 0.003, lab, z=z0))
        for k in range(n):
            y = -W / 2 + 0.004 + (W - 0.008) * k / (n - 1)
            path = smooth_path([[0.025, y, z0], [0.04, y, z0 + 0.002], [0.048, y, z0 + 0.012]], 12, 2)
            out.append(sweep(path, superellipse(0.0035, 0.0025, 2.5, 12), lab, up=None))
    elif head == "bulb_tube":  # baster: the handle is the bulb; a long tube with a tip
        tb = P("tube", "body")
        tip = P("tip", "opening")
        L, r = p["tube_len"], p["tube_r"]
        prof = [[0, 0], [r, 0], [r, L * 0.85], [r * 0.45, L], [0, L]]
        out.append(place(lathe(prof, [tb, tb, tip, tip], 32), rot("y", 90), t=[-0.01, 0, z0]))
    else:
        raise ValueError(f"unknown head {head!r}")
    return out


def masher(p, rng):
    """Potato masher standing on its head: plate or zigzag wire, two shank rods, a vertical handle."""
    P = Parts()
    lab = P("head", "working")
    W, H = p["head_w"], p["shank_h"]
    solids = []
    if p.get("style", "plate") == "plate":
        o = superellipse(W / 2, W * 0.36, 3, 32)
        solids.append(slab(o, 0.003, lab, z=0.003))
    else:
        n, Lh, wr = 4, W * 0.33, 0.0028  # serpentine: straight runs joined by half circles (separate solids)
        sp = W / (n - 1)
        for k in range(n):
            x = -W / 2 + k * sp
            solids.append(rounded_bar([x, -Lh - 0.001, 0.003], [x, Lh + 0.001, 0.003], wr, wr, lab, p=2.0, n=4))
            if k < n - 1:
                yc = Lh if k % 2 == 0 else -Lh
                t = np.linspace(np.pi, 0, 16)
                arc = np.c_[x + sp / 2 + sp / 2 * np.cos(t), yc + np.sign(yc) * sp / 2 * np.sin(t), np.full(16, 0.003)]
                solids.append(sweep(arc, circle(wr, 10), lab, up=[0, 0, 1]))
    sh = P("shank", "body")
    for s in (1, -1):
        solids.append(sweep(smooth_path([[s * W * 0.35, 0, 0.004], [s * W * 0.3, 0, H * 0.5], [s * 0.008, 0, H + 0.005]], 20, 2), circle(0.003, 10), sh))
    hl = P("handle", "handle")
    L, r = p["handle_len"], p["handle_r"]
    prof = [[0, 0], [r * 0.8, 0], [r, 0.02], [r, L - 0.01], [r * 0.7, L], [0, L]]
    solids.append(place(lathe(prof, [hl] * 5, 32), t=[0, 0, H]))
    return solids, P.items



def scrub_brush(p, rng):
    """Scrub brush: a block standing on its bristles, or a dish brush (handle and round tuft)."""
    if p.get("style", "block") == "handled":
        return tool({**p, "head": "bristle_tuft"}, rng)
    P = Parts()
    blk, br = P("block", "handle"), P("bristles", "working")
    L, W, T, bh = p["block_len"], p["block_w"], p["block_t"], p["bristle_h"]
    s = [rounded_bar([-L / 2, 0, bh + T / 2], [L / 2, 0, bh + T / 2], W / 2, T / 2, blk, p=p.get("block_p", 4))]
    o = superellipse(L / 2 - 0.006, W / 2 - 0.005, p.get("block_p", 4), 32)
    bristles = slab(o, bh / 2 + 0.002, br, z=bh / 2 + 0.002)
    s.append(warp(bristles, lambda v: v + np.c_[0.0007 * np.sin(v[:, 2:3] * 3000 + v[:, :2] * 900), 0 * v[:, 2:3]]))
    if p.get("grip"):
        gl = P("grip", "handle")
        s.append(rounded_bar([-L * 0.3, 0, bh + T + 0.01], [L * 0.3, 0, bh + T + 0.01], 0.01, 0.012, gl, p=2.5))
    return s, P.items


def grater(p, rng):
    """Box grater: four grating walls leaning in (working), a top frame (body), a handle arc."""
    P = Parts()
    wl, top, hl = P("grating", "working"), P("top", "body"), P("handle", "handle")
    H, A, B, k = p["height"], p["base_x"], p["base_y"], p.get("top_frac", 0.75)
    t = 0.0015
    s = []
    for axis, half, other in (("x", A / 2, B / 2), ("y", B / 2, A / 2)):
        for sg in (1, -1):
            lean = np.degrees(np.arctan((1 - k) * half / H))
            outline = [[-other, 0], [other, 0], [other * k, H], [-other * k, H]]
            w = slab(outline, t, wl)  # in the xy plane: x across, y up
            w = place(w, rot("x", 90))  # now x across, z up, thin along y
            w = place(w, rot("x", (-sg if axis == "x" else sg) * lean))
            if axis == "x":
                w = place(w, rot("z", 90))
                w = place(w, t=[sg * half, 0, 0])
            else:
                w = place(w, t=[0, sg * half, 0])
            s.append(w)
    s.append(box([-A / 2 * k - 0.004, -B / 2 * k - 0.004, H - 0.008], [A / 2 * k + 0.004, B / 2 * k + 0.004, H], top))
    th = np.linspace(0, np.pi, 30)
    a = A / 2 * k * 0.8
    path = np.c_[-a * np.cos(th), np.zeros(30), H - 0.004 + p.get("handle_h", 0.04) * np.sin(th)]
    s.append(sweep(path, superellipse(0.012, 0.005, 3, 16), hl, up=[0, 1, 0]))
    return s, P.items
