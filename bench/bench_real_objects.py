"""Grasp candidates on real scanned objects (YCB) in simulated single-view tabletop captures.

    python bench/bench_real_objects.py [--objects 025_mug,032_knife] [--poses 10] [--views 1] [-o result.json]
    python bench/bench_real_objects.py --baseline          # the former pipeline (object alone, FPS selection)
    python bench/bench_real_objects.py --infer 12          # also `tog infer` end to end on 12 captures

For each object of the development set (grasp.realobjects.DEVELOPMENT_SET) and pose: a capture
(one camera about 0.55 m away at 40-65 degrees elevation, ~1 mm depth noise, the object turned
and moved on the table), the pipeline of `tog infer` up to scoring (grasp.candidates: table
removal, object choice, 600 candidates on the table-aware sampler with the camera centre, 50
kept for coverage), then checks against the full mesh and the table (grasp.realobjects.checks,
independent of the cloud): collision-free and antipodal ("good", the mesh check's default rule:
each jaw's mean contact normal in the friction cone), the part each kept grasp holds (the part
of most of the surface between the fingers). Part coverage: share of the object's labelled parts
with at least one good kept grasp on them. Beside both, the same by the facet rule ("good,
facet", "cov., facet": half of each jaw's first-touch facets in the cone, the benchmark's rule
until 20 December 2026, which refuses every grasp across an edge thinner than about 1 mm, see
grasp.mesh_checks). Sampling time: the pipeline's sampling stage (sampler + selection), wall and
process CPU seconds; medians per object.
Targets (2 cores): coverage >= 0.95, good >= 95 %, >= 25 kept on every object, sampling <= 1.0 s
median per capture, `tog infer` <= 1.5 s median (cpu preset, model loading excluded).

Reachability ceiling (``--no-ceiling`` skips it): for every labelled part, a dense search over the
true mesh and the table (grasp.realobjects.reachability, no cloud) for any grasp the checks above
count as good on that part; once per object (its captures differ only by a turn about the table
normal and a shift along it, which change no check; verified per capture). A part the sampler
covers in some capture is reachable whatever the search found (counted as "search missed").
Reported per object: parts the search finds unreachable, and coverage among reachable parts next
to coverage among all parts (the target is on all parts).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from grasp.candidates import tabletop_candidates, tabletop_config_json  # noqa: E402
from grasp.errors import GraspError  # noqa: E402
from grasp.realobjects import DEVELOPMENT_SET, ONTOLOGY_CLASSES  # noqa: E402
from grasp.realobjects.capture import tabletop_capture  # noqa: E402
from grasp.realobjects.checks import SceneChecker  # noqa: E402
from grasp.realobjects.reachability import part_reachability, same_resting  # noqa: E402
from grasp.realobjects.ycb import load  # noqa: E402

TARGETS = {"coverage": 0.95, "good": 0.95, "kept": 25, "sampling_s": 1.0, "infer_s": 1.5}
RULE = "mean"  # the mesh check's antipodal rule of "good" (grasp.mesh_checks; the facet rule's columns beside)


def run_capture(name, obj, checker, pose, args, config, ceiling=None):
    cap = tabletop_capture(obj, seed=pose, n_views=args.views)
    if ceiling is not None and not same_resting(ceiling["object_pose"], cap.object_pose):
        raise RuntimeError(f"{name} pose {pose}: another resting pose than the ceiling's; search it per capture")
    c0 = time.process_time()
    try:
        c = tabletop_candidates(cap.cloud, n_candidates=args.n, n_kept=args.keep, seed=pose,
                                viewpoint=None if args.no_viewpoint else cap.cameras,
                                table_aware=not args.baseline, config=config)
    except GraspError as exc:
        return {"object": name, "pose": pose, "error": str(exc), "found": 0, "kept": 0, "good": 0.0, "kept_good": 0.0,
                "coverage": 0.0, "good_facet": 0.0, "coverage_facet": 0.0, "parts_covered": [], "sampling_s": float("nan"), "pipeline_cpu_s": float("nan")}
    cpu = time.process_time() - c0
    res = checker.check(c.sampled.poses, cap.object_pose)
    kept_good = res.good[c.kept]
    held = res.held_part[c.kept]
    covered = sorted({int(p) for p, g in zip(held, kept_good) if g and p >= 0})
    covered_facet = {int(p) for p, g in zip(held, res.good_facet[c.kept]) if g and p >= 0}
    n_parts = len(obj.parts)
    return {"object": name, "pose": pose, "found": int(len(c.sampled.poses)), "kept": int(len(c.kept)),
            "good": float(res.good.mean()), "collision_free": float(res.collision_free.mean()),
            "antipodal": float(res.antipodal.mean()), "kept_good": float(kept_good.mean()),
            "coverage": len(covered) / n_parts, "parts_covered": [obj.part_names[i] for i in covered],
            "good_facet": float(res.good_facet.mean()), "coverage_facet": len(covered_facet) / n_parts,
            "parts_seen": [obj.part_names[i] for i, k in enumerate(cap.parts_seen(n_parts)) if k >= 20],
            "sampling_s": c.timings["sampling"], "segmentation_s": c.timings["segmentation"],
            "pipeline_cpu_s": cpu,  # process CPU of segmentation + sampling
            "stages_s": {k: round(v, 4) for k, v in c.sampled.timings.items()}}


def object_ceiling(obj, checker, args):
    """The reachability search on the object as its first capture places it (see the module)."""
    cap = tabletop_capture(obj, seed=0, n_views=args.views)
    t = time.perf_counter()
    parts = part_reachability(checker, cap.object_pose, seed=0)
    return {"object_pose": cap.object_pose, "seconds": time.perf_counter() - t,
            "parts": {r.part: {"reachable": r.reachable, "candidates": r.candidates, "filtered": r.filtered,
                               "checked": r.checked} for r in parts}}


def add_reachable_coverage(rows, ceiling):
    """Per capture ``coverage_reachable``: the share of the reachable parts with a good kept grasp
    (reachable: found by the search, or covered by the sampler in any capture of the object)."""
    covered_any = {p for r in rows for p in r["parts_covered"]}
    reach = {p for p, v in ceiling["parts"].items() if v["reachable"]} | covered_any
    ceiling["search_missed"] = sorted(covered_any - {p for p, v in ceiling["parts"].items() if v["reachable"]})
    ceiling["unreachable"] = sorted(set(ceiling["parts"]) - reach)
    for r in rows:
        r["coverage_reachable"] = len(set(r["parts_covered"]) & reach) / len(reach) if reach else float("nan")
        r["parts_reachable"] = len(reach)


def summarise(rows):
    ok = [r for r in rows if "error" not in r]
    found = sum(r["found"] for r in rows)
    med = lambda xs: statistics.median(xs) if xs else float("nan")  # noqa: E731
    return {
        "captures": len(rows), "failed": len(rows) - len(ok),
        "found_median": med([r["found"] for r in rows]),
        "good": sum(r["good"] * r["found"] for r in rows) / max(found, 1),
        "kept_good": sum(r["kept_good"] * r["kept"] for r in rows) / max(sum(r["kept"] for r in rows), 1),
        "coverage": float(np.mean([r["coverage"] for r in rows])),
        "good_facet": sum(r["good_facet"] * r["found"] for r in rows) / max(found, 1),
        "coverage_facet": float(np.mean([r["coverage_facet"] for r in rows])),
        "coverage_reachable": (float(np.nanmean([r["coverage_reachable"] for r in rows]))
                               if rows and all("coverage_reachable" in r for r in rows) else float("nan")),
        "kept_min": min(r["kept"] for r in rows), "kept_median": med([r["kept"] for r in rows]),
        "sampling_s_median": med([r["sampling_s"] for r in ok]),
        "pipeline_cpu_s_median": med([r["pipeline_cpu_s"] for r in ok]),
    }


def infer_timing(captures, run_dir=None):
    """`tog infer` on captures (array input): seconds per stage, medians; model loading apart."""
    from grasp.infer import infer

    rows = []
    for name, obj, pose in captures:
        cap = tabletop_capture(obj, seed=pose)
        res = infer(cap.cloud, "handover", ONTOLOGY_CLASSES[name], viewpoint=cap.cameras, seed=pose, progress=False,
                    run_dir=run_dir)
        rows.append(res.timings)
    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    med["end_to_end_without_model"] = statistics.median(sum(v for k, v in r.items() if k != "model") for r in rows)
    return med


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", default=",".join(DEVELOPMENT_SET))
    ap.add_argument("--poses", type=int, default=10, help="random poses per object (capture seeds 0..poses-1)")
    ap.add_argument("--views", type=int, default=1, choices=(1, 2))
    ap.add_argument("-n", type=int, default=600)
    ap.add_argument("--keep", type=int, default=50)
    ap.add_argument("--config", default="{}", help="JSON of grasp.sampler.SamplerConfig changes (table-aware runs)")
    ap.add_argument("--baseline", action="store_true", help="the former pipeline: object alone, farthest point selection")
    ap.add_argument("--no-viewpoint", action="store_true", help="table-aware, but without the camera centre")
    ap.add_argument("--infer", type=int, default=0, help="also time `tog infer` on this many captures (the default model, `fast` preset; "
                    "--checkpoint a `cpu`-preset run for the issue's figure)")
    ap.add_argument("--checkpoint", default=None, help="run folder of the model --infer uses (default: the default model)")
    ap.add_argument("--no-ceiling", action="store_true", help="skip the reachability search (the coverage ceiling)")
    ap.add_argument("-o", "--out", default=None)
    args = ap.parse_args()
    try:
        config = None if args.baseline else tabletop_config_json(args.config)
    except ValueError as exc:
        ap.error(str(exc))
    names = args.objects.split(",")
    rows, per_object = [], {}
    load_avg = os.getloadavg()[0]
    ceilings = {}
    print(f"{'object':<26} {'found':>5} {'good':>6} {'kept good':>9} {'coverage':>8} {'kept min':>8} "
          f"{'sampling s':>10} {'cpu s':>6} {'unreachable':>11} {'cov. reachable':>14} {'good, facet':>11} {'cov., facet':>11}",
          flush=True)
    for name in names:
        obj = load(name)
        checker = SceneChecker(obj, rule=RULE)
        ceiling = None if args.no_ceiling else object_ceiling(obj, checker, args)
        obj_rows = [run_capture(name, obj, checker, p, args, config, ceiling) for p in range(args.poses)]
        if ceiling is not None:
            add_reachable_coverage(obj_rows, ceiling)
            ceilings[name] = {k: v for k, v in ceiling.items() if k != "object_pose"}
        rows += obj_rows
        s = per_object[name] = summarise(obj_rows)
        if ceiling is not None:
            s["parts"], s["unreachable"], s["search_missed"] = len(ceiling["parts"]), ceiling["unreachable"], ceiling["search_missed"]
        unreach = "" if ceiling is None else f"{len(ceiling['unreachable'])} of {len(ceiling['parts'])}"
        print(f"{name:<26} {s['found_median']:5.0f} {s['good']:6.1%} {s['kept_good']:9.1%} {s['coverage']:8.2f} "
              f"{s['kept_min']:8d} {s['sampling_s_median']:10.2f} {s['pipeline_cpu_s_median']:6.2f} {unreach:>11} "
              f"{s['coverage_reachable']:14.2f} {s['good_facet']:11.1%} {s['coverage_facet']:11.2f}", flush=True)
    pooled = summarise(rows)
    n_unreach = sum(len(c["unreachable"]) for c in ceilings.values())
    n_parts = sum(len(c["parts"]) for c in ceilings.values())
    unreach = f"{n_unreach} of {n_parts}" if ceilings else ""
    print(f"{'all':<26} {pooled['found_median']:5.0f} {pooled['good']:6.1%} {pooled['kept_good']:9.1%} "
          f"{pooled['coverage']:8.2f} {pooled['kept_min']:8d} {pooled['sampling_s_median']:10.2f} "
          f"{pooled['pipeline_cpu_s_median']:6.2f} {unreach:>11} {pooled['coverage_reachable']:14.2f} "
          f"{pooled['good_facet']:11.1%} {pooled['coverage_facet']:11.2f}")
    if ceilings:
        print("unreachable parts (no good grasp found by the search): "
              + ("; ".join(f"{n}: {', '.join(c['unreachable'])}" for n, c in ceilings.items() if c["unreachable"]) or "none")
              + "; search missed (covered by the sampler, not found by the search): "
              + ("; ".join(f"{n}: {', '.join(c['search_missed'])}" for n, c in ceilings.items() if c["search_missed"]) or "none"))
    print(f"machine: {os.cpu_count()} cores, load average {load_avg:.1f} at start, {os.getloadavg()[0]:.1f} at the end")
    misses = [f"{n}: coverage {s['coverage']:.2f}" for n, s in per_object.items() if s["coverage"] < TARGETS["coverage"]]
    misses += [f"{n}: good {s['good']:.1%}" for n, s in per_object.items() if s["good"] < TARGETS["good"]]
    misses += [f"{n}: {s['kept_min']} kept" for n, s in per_object.items() if s["kept_min"] < TARGETS["kept"]]
    print("objects below a target: " + ("; ".join(misses) or "none"))
    doc = {"args": vars(args), "rule": RULE, "per_object": per_object, "pooled": pooled, "rows": rows,
           "targets": TARGETS,
           "ceiling": ceilings,
           "load_average": [load_avg, os.getloadavg()[0]]}
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(doc, fh, indent=1)
    if args.infer:
        picks = [(n, load(n), p) for p in range(args.poses) for n in names][: args.infer]  # one per object first
        t_load = time.perf_counter()
        from grasp.infer import ensure_default_model, load_model

        run_dir = args.checkpoint or ensure_default_model(progress=False)
        model = load_model(run_dir)
        doc["model_load_s"] = time.perf_counter() - t_load
        doc["model"] = {"run": str(run_dir), "preset": model[1].preset}
        doc["infer_s"] = infer_timing(picks, run_dir)
        print(f"tog infer ({doc['model']['preset']} preset), {len(picks)} captures, medians: "
              + ", ".join(f"{k} {v:.2f} s" for k, v in doc["infer_s"].items()) + f"; model loading {doc['model_load_s']:.2f} s "
              f"({doc['model']['run']})")
        if args.out:
            with open(args.out, "w") as fh:
                json.dump(doc, fh, indent=1)


if __name__ == "__main__":
    main()
