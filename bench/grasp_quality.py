"""Quality and coverage of sampled grasps, checked against the synthetic objects' meshes.

    python bench/grasp_quality.py [--kinds mug,knife,spatula,pan] [--seeds 0,1] [-o result.json]
    python bench/grasp_quality.py --kinds mug.n.04,saucepan.n.01 --seeds 0   # grasp.objects.catalog classes

For each object: sample 600 grasps on a 4096-point cloud, check each against the MESH
(collision-free, antipodal; see grasp/mesh_checks.py) and report, per part, the share of grasps
whose contacts lie on it, their good fraction, and how many of the 25 farthest-point-selected
grasps land on it. The target is checked per object (not only pooled): at least 95% of the grasps
collision-free and antipodal on every object; objects below it are listed at the end.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from grasp.mesh_checks import MeshChecker  # noqa: E402
from grasp.sampler import sample_grasps, select  # noqa: E402
from grasp.objects.mesh import part_areas, sample_cloud  # noqa: E402
from grasp.objects.toys import KINDS, make_object  # noqa: E402


def build(kind: str, seed: int):
    """``(mesh, triangle labels, part names)`` of a synthetic kind or of a ``grasp.objects.catalog`` synset."""
    if kind in KINDS:
        return make_object(kind, seed=seed)
    from grasp.objects.catalog import make_instance

    obj = make_instance(kind, seed)
    return obj.mesh, obj.triangle_labels, list(obj.part_names)


def evaluate(kind: str, seed: int, n: int, points: int, noise: float) -> dict:
    mesh, labels, names = build(kind, seed)
    pts, _ = sample_cloud(mesh, points, seed=seed, noise=noise)
    res = sample_grasps(pts, n=n, seed=seed)
    # the facet rule, the stricter one (grasp.mesh_checks), as when the README's figures were measured
    check = MeshChecker(mesh, labels, n_surface=100_000, seed=seed, rule="facet").check(res.poses)
    picked = select(res.poses, 25)
    area = part_areas(mesh, labels, len(names))
    parts = {}
    for i, name in enumerate(names):
        on = check.contact_part == i
        parts[name] = {
            "area_share": round(float(area[i] / area.sum()), 3),
            "grasp_share": round(float(on.mean()), 3),
            "grasps": int(on.sum()),
            "good_fraction": round(float(check.good[on].mean()), 3) if on.any() else None,
            "in_selected_25": int(np.sum(check.contact_part[picked] == i)),
        }
    return {"kind": kind, "seed": seed, "found": len(res), "seconds": round(res.timings["total"], 3), **check.summary(), "parts": parts}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("-n", type=int, default=600)
    ap.add_argument("--points", type=int, default=4096)
    ap.add_argument("--noise", type=float, default=0.0, help="std of Gaussian jitter on the cloud (m)")
    ap.add_argument("--target", type=float, default=0.95, help="good fraction required per object")
    ap.add_argument("-o", "--out", default=None)
    args = ap.parse_args()
    rows = [evaluate(k, int(s), args.n, args.points, args.noise) for k in args.kinds.split(",") for s in args.seeds.split(",")]
    print(f"{'object':<8} {'seed':>4} {'found':>5} {'coll-free':>9} {'antipodal':>9} {'both':>6}  per part: grasp share / good / of 25 selected")
    for r in rows:
        parts = "  ".join(f"{k} {v['grasp_share']:.0%}/{(v['good_fraction'] or 0):.0%}/{v['in_selected_25']}" for k, v in r["parts"].items())
        print(f"{r['kind']:<8} {r['seed']:>4} {r['found']:>5} {r['collision_free']:9.1%} {r['antipodal']:9.1%} {r['good']:6.1%}  {parts}")
    n_all = sum(r["n"] for r in rows)
    pooled = {k: sum(r[k] * r["n"] for r in rows) / n_all for k in ("collision_free", "antipodal", "good")}
    print("pooled: " + ", ".join(f"{k} {v:.1%}" for k, v in pooled.items()))
    short = [f"{r['kind']}/{r['seed']} {r['good']:.1%}" for r in rows if r["good"] < args.target]
    few = [f"{r['kind']}/{r['seed']} {r['found']}" for r in rows if r["found"] < 0.9 * args.n]
    bare = [f"{r['kind']}/{r['seed']} {p}" for r in rows for p, v in r["parts"].items() if v["grasps"] == 0]
    print(f"objects below {args.target:.0%} good: {', '.join(short) or 'none'}")
    print(f"objects with fewer than 90% of the {args.n} grasps: {', '.join(few) or 'none'}")
    print(f"parts without any grasp: {', '.join(bare) or 'none'}")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump({"rows": rows, "pooled": pooled, "below_target": short, "parts_without_grasps": bare}, fh, indent=2)


if __name__ == "__main__":
    main()
