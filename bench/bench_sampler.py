"""Speed of the grasp sampler: 600 candidates on a 4096-point object, median over repeats.

    python bench/bench_sampler.py [--object mug] [--repeats 5] [-o result.json]
    python bench/bench_sampler.py --object saucepan.n.01      # a grasp.objects.catalog class

Prints the median wall time, the median process CPU time (``time.process_time``: the machine may
be shared, so wall time alone overstates the cost when other jobs load it), the load average, and
the share of each stage (``grasp.sampler.STAGES``; they add up to the total).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from grasp.sampler import STAGES, sample_grasps  # noqa: E402
from grasp.objects.mesh import sample_cloud  # noqa: E402
from grasp.objects.toys import KINDS, make_object  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="mug", help=f"one of {', '.join(KINDS)} or a grasp.objects.catalog synset")
    ap.add_argument("--points", type=int, default=4096)
    ap.add_argument("-n", type=int, default=600)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("-o", "--out", default=None)
    args = ap.parse_args()
    if args.object in KINDS:
        mesh, _, _ = make_object(args.object, seed=0)
    else:
        from grasp.objects.catalog import make_instance

        mesh = make_instance(args.object, 0).mesh
    pts, _ = sample_cloud(mesh, args.points, seed=0)
    sample_grasps(pts, n=20, seed=0)  # warm-up (imports, caches)
    runs, cpu = [], []
    load = os.getloadavg()[0]
    for r in range(args.repeats):
        c0 = time.process_time()
        runs.append(sample_grasps(pts, n=args.n, seed=r))
        cpu.append(time.process_time() - c0)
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
    print(
        f"{args.n} candidates on a {args.points}-point {args.object}: median {total:.3f} s wall, "
        f"{cpu_med:.3f} s CPU over {args.repeats} runs (found {doc['found_median']}, {doc['seeds_median']} seeds; "
        f"load average {load:.1f} on {os.cpu_count()} cores)"
    )
    print(f"{'stage':<10} {'seconds':>8} {'share':>6}")
    for k in STAGES:
        print(f"{k:<10} {stages[k]:8.3f} {doc['stage_share'][k]:6.1%}")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(doc, fh, indent=2)


if __name__ == "__main__":
    main()
