"""Speed of the grasp sampler: 600 candidates on a 4096-point object, median over repeats.

    python bench/bench_sampler.py [--object mug] [--repeats 5] [-o result.json]
    python bench/bench_sampler.py --object saucepan.n.01      # a grasp.objects.catalog class
    python bench/bench_sampler.py --compare                   # compiled loops against numpy, same runs
    python bench/bench_sampler.py --tabletop 2 --compare      # real objects: 2 captures of each

Prints the median wall time, the median process CPU time (``time.process_time``: the machine may
be shared, so wall time alone overstates the cost when other jobs load it), the load average, and
the share of each stage (``grasp.sampler.STAGES``; they add up to the total).

``--compare`` runs every repeat twice, with the compiled collision loops (grasp.sampler.kernels)
and with their numpy reference, alternating, checks that both give the same grasps, and reports
both medians and the median of the per-run ratios (a noisy machine slows both alike).
``--tabletop P``: instead of a synthetic object, the captures 0..P-1 of every object of the
real-object development set (grasp.realobjects; one camera, on a table), through the pipeline of
`tog infer` up to scoring (grasp.candidates.tabletop_candidates: segmentation, the table-aware
sampler, the covering selection); the sampling stage's time is reported.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402

from grasp.sampler import STAGES, kernels, sample_grasps  # noqa: E402
from grasp.objects.mesh import sample_cloud  # noqa: E402
from grasp.objects.toys import KINDS, make_object  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="mug", help=f"one of {', '.join(KINDS)} or a grasp.objects.catalog synset")
    ap.add_argument("--points", type=int, default=4096)
    ap.add_argument("-n", type=int, default=600)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--compare", action="store_true", help="also run the numpy reference of the compiled loops")
    ap.add_argument("--tabletop", type=int, default=0, metavar="P", help="real objects: captures 0..P-1 of each")
    ap.add_argument("--objects", default=None, help="with --tabletop: comma-separated YCB names (default the development set)")
    ap.add_argument("-o", "--out", default=None)
    args = ap.parse_args()
    if args.tabletop:
        return tabletop(args)
    if args.object in KINDS:
        mesh, _, _ = make_object(args.object, seed=0)
    else:
        from grasp.objects.catalog import make_instance

        mesh = make_instance(args.object, 0).mesh
    pts, _ = sample_cloud(mesh, args.points, seed=0)
    modes = (True, False) if args.compare else (kernels.enabled(),)
    for on in modes:
        with kernels.use(on):
            sample_grasps(pts, n=20, seed=0)  # warm-up (imports, compilation, caches)
    runs, cpu, ref = [], [], []
    load = os.getloadavg()[0]
    for r in range(args.repeats):
        for on in modes:
            with kernels.use(on):
                out, _, c = _timed(lambda: sample_grasps(pts, n=args.n, seed=r))
            (runs if on == modes[0] else ref).append((out, c))
    runs, cpu = [r for r, _ in runs], [c for _, c in runs]
    total = statistics.median(r.timings["total"] for r in runs)
    cpu_med = statistics.median(cpu)
    stages = {s: statistics.median(r.timings[s] for r in runs) for s in STAGES}
    doc = {
        "object": args.object,
        "points": args.points,
        "requested": args.n,
        "found_median": statistics.median(len(r) for r in runs),
        "seeds_median": statistics.median(r.n_seeds for r in runs),
        "repeats": args.repeats,
        "cpu_count": os.cpu_count(),
        "median_seconds": round(total, 4),
        "median_cpu_seconds": round(cpu_med, 4),
        "load_average_1min": round(load, 2),
        "stage_seconds": {k: round(v, 4) for k, v in stages.items()},
        "stage_share": {k: round(v / sum(stages.values()), 3) for k, v in stages.items()},
    }
    doc["compiled_loops"] = modes[0]
    if args.compare:
        doc["numpy_median_seconds"] = round(statistics.median(o.timings["total"] for o, _ in ref), 4)
        doc["numpy_median_cpu_seconds"] = round(statistics.median(c for _, c in ref), 4)
        doc["median_ratio"] = round(statistics.median(o.timings["total"] / a.timings["total"] for (o, _), a in zip(ref, runs)), 3)
        doc["all_identical"] = all(_same(a, o) for (o, _), a in zip(ref, runs))
    print(
        f"{args.n} candidates on a {args.points}-point {args.object}: median {total:.3f} s wall, "
        f"{cpu_med:.3f} s CPU over {args.repeats} runs (found {doc['found_median']}, {doc['seeds_median']} seeds; "
        f"load average {load:.1f} on {os.cpu_count()} cores)"
    )
    if args.compare:
        print(f"numpy reference: median {doc['numpy_median_seconds']:.3f} s wall, {doc['numpy_median_cpu_seconds']:.3f} s CPU; "
              f"median ratio {doc['median_ratio']:.2f}; identical grasps: {doc['all_identical']}")
    print(f"{'stage':<10} {'seconds':>8} {'share':>6}")
    for k in STAGES:
        print(f"{k:<10} {stages[k]:8.3f} {doc['stage_share'][k]:6.1%}")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(doc, fh, indent=2)


def _timed(fn):
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w0, time.process_time() - c0


def _same(a, b) -> bool:
    return np.array_equal(a.poses, b.poses) and np.array_equal(a.quality, b.quality)


def tabletop(args) -> None:
    """Sampling time on real-object captures (see the module), optionally against numpy."""
    from grasp.candidates import tabletop_candidates
    from grasp.realobjects import DEVELOPMENT_SET
    from grasp.realobjects.capture import tabletop_capture
    from grasp.realobjects.ycb import load

    names = args.objects.split(",") if args.objects else list(DEVELOPMENT_SET)
    modes = (True, False) if args.compare else (kernels.enabled(),)
    load_avg = os.getloadavg()[0]
    rows = []
    first = True
    for name in names:
        obj = load(name)
        for pose in range(args.tabletop):
            cap = tabletop_capture(obj, seed=pose)

            def run():
                return tabletop_candidates(cap.cloud, n_candidates=args.n, seed=pose, viewpoint=cap.cameras)

            if first:  # imports, compilation or the compiled code's cache
                for on in modes:
                    with kernels.use(on):
                        run()
                first = False
            row = {"object": name, "pose": pose}
            results = {}
            for on in modes:
                with kernels.use(on):
                    c, _, cpu = _timed(run)
                results[on] = c.sampled
                key = "compiled" if on else "numpy"
                row[key] = {"sampling_s": round(c.timings["sampling"], 4), "cpu_s": round(cpu, 4),
                            "found": int(len(c.sampled.poses))}
            if args.compare:
                row["identical"] = _same(results[True], results[False])
                row["ratio"] = round(row["numpy"]["sampling_s"] / row["compiled"]["sampling_s"], 3)
            rows.append(row)
            print(" ".join([f"{name} pose {pose}:"] + [f"{k} {row[k]['sampling_s']:.2f} s" for k in ("compiled", "numpy")
                                                         if k in row]) + (f", ratio {row['ratio']:.2f}" if args.compare else ""),
                  flush=True)
    doc = {"captures": len(rows), "cpu_count": os.cpu_count(), "load_average_1min_start": round(load_avg, 2),
           "load_average_1min_end": round(os.getloadavg()[0], 2), "rows": rows}
    for key in ("compiled", "numpy"):
        if key in rows[0]:
            doc[f"{key}_median_sampling_s"] = round(statistics.median(r[key]["sampling_s"] for r in rows), 3)
            doc[f"{key}_median_cpu_s"] = round(statistics.median(r[key]["cpu_s"] for r in rows), 3)
    if args.compare:
        doc["median_ratio"] = round(statistics.median(r["ratio"] for r in rows), 3)
        doc["all_identical"] = all(r["identical"] for r in rows)
    print(f"{len(rows)} captures: " + ", ".join(f"{k} median {doc[k + '_median_sampling_s']:.3f} s wall, "
                                                 f"{doc[k + '_median_cpu_s']:.3f} s CPU" for k in ("compiled", "numpy")
                                                 if k + "_median_sampling_s" in doc)
          + (f"; median ratio {doc['median_ratio']:.2f}, identical grasps: {doc['all_identical']}" if args.compare else "")
          + f" (load average {load_avg:.1f} -> {doc['load_average_1min_end']:.1f} on {os.cpu_count()} cores)")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(doc, fh, indent=2)


if __name__ == "__main__":
    main()
