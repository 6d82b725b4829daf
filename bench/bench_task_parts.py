"""Does the best grasp lie on the part a person uses for the task? Real objects (YCB), tabletop captures.

    python bench/bench_task_parts.py [--run RUN_DIR[,RUN_DIR...]] [--poses 5] [--objects 025_mug,032_knife] [-o result.json]

For each object of the real-object development set (grasp.realobjects.DEVELOPMENT_SET), each
random pose (one simulated single-view capture, as bench_real_objects.py) and each task of
:data:`TASK_PARTS`: the pipeline of `tog infer` (grasp.candidates: table removal, table-aware
sampling with the camera centre, 50 kept for coverage) then the model's scores for the task; the
part the best-scored grasp holds is judged on the full mesh (grasp.realobjects.checks: the part of
most of the surface between the fingers). A case counts as right when that part is one a person
uses for the task (the part only: "right and good" also asks the chosen grasp to be collision-free
and antipodal on the mesh). Both also with the grasps of the sampler's edge pass
(``GraspSamples.from_edges``: on the unseen edges of low plates, often failing) ranked after the
others ("edges last"; measured, not done by `tog infer`: it changed little). Beside it:

- chance: the share of the kept candidates on a right part (what a random candidate scores);
- reachable: cases where at least one kept candidate lies on a right part (the sampler's bound);
- task-blind: the same model's best grasp for another task of the object, judged for this task
  (does the choice move with the task?).

The task list and the parts are written by hand here, from what a person does (hold a knife by
its handle to cut, offer it by the blade), not from the procedural rules. Sampling is shared by
the tasks of one capture; the scores are those of ``GraspModel.score`` as `tog infer` calls it.
Target of issue 14: right in >= 80 % of (object, task, pose) cases.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from grasp.candidates import tabletop_candidates, tabletop_config_json  # noqa: E402
from grasp.errors import GraspError  # noqa: E402
from grasp.realobjects import DEVELOPMENT_SET, ONTOLOGY_CLASSES  # noqa: E402
from grasp.realobjects.capture import tabletop_capture  # noqa: E402
from grasp.realobjects.checks import SceneChecker  # noqa: E402
from grasp.realobjects.ycb import load  # noqa: E402

TARGET = 0.80
CUP_TASKS = {"drink": ("body",), "pour": ("body",)}  # keep the rim free for the mouth / the stream
# object -> {task: parts a person holds for it}; part names of grasp/realobjects/parts.json
TASK_PARTS = {
    "025_mug": {"drink": ("handle", "body"), "pour": ("handle", "body"), "handover": ("body", "rim")},
    "032_knife": {"cut": ("handle",), "slice": ("handle",), "handover": ("blade",)},
    "033_spatula": {"flip": ("handle",), "scoop": ("handle",), "handover": ("head",)},
    "031_spoon": {"stir": ("handle",), "scoop": ("handle",), "handover": ("bowl",)},
    "048_hammer": {"hammer": ("handle",), "pound": ("handle",), "handover": ("head",)},
    "043_phillips_screwdriver": {"screw": ("handle",), "handover": ("shaft",)},
    "037_scissors": {"cut": ("handles",), "handover": ("blades",)},
    "024_bowl": {"pour": ("body",)},
    **{f"065-{c}_cups": CUP_TASKS for c in "abcdefghij"},
}


def judge_capture(name, obj, checker, pose, models: dict, n_kept: int, config=None) -> list[dict]:
    """One capture: the cases of every task of the object, for each of ``models`` ({run: model}),
    all scoring the same candidates (``config``: the sampler's, default the tabletop one)."""
    cls, tasks = ONTOLOGY_CLASSES[name], TASK_PARTS[name]
    cap = tabletop_capture(obj, seed=pose)
    try:
        c = tabletop_candidates(cap.cloud, n_kept=n_kept, seed=pose, viewpoint=cap.cameras, config=config)
    except GraspError as exc:
        return [{"model": run, "object": name, "pose": pose, "task": t, "error": str(exc), "right": False,
                 "right_good": False, "chance": 0.0, "reachable": False, "blind_right": False}
                for run in models for t in tasks]
    res = checker.check(c.poses, cap.object_pose)
    held, good = res.held_part, res.good  # (K,) part index (-1 none), collision-free and antipodal on the mesh
    names = np.array([obj.part_names[i] if i >= 0 else "" for i in held])
    rows = []
    edge = c.sampled.from_edges[c.kept] if c.sampled.from_edges is not None else np.zeros(len(c.kept), bool)
    for run, model in models.items():
        scores = {t: model.score(c.object_cloud, c.poses, t, cls, seed=pose, up=c.up) for t in tasks}
        best = {t: int(np.argmax(s)) for t, s in scores.items()}
        # the edge pass's grasps ranked after the others (where there are others)
        last = {t: int(np.argmax(np.where(edge, -np.inf, s))) if not edge.all() else best[t] for t, s in scores.items()}
        for t, parts in tasks.items():
            ok = np.isin(names, parts)  # (K,) kept candidate on a right part
            others = [best[u] for u in tasks if u != t]
            rows.append({"model": run, "object": name, "pose": pose, "task": t,
                         "best_part": str(names[best[t]]) or None, "right": bool(ok[best[t]]),
                         "right_good": bool(ok[best[t]] and good[best[t]]),
                         "edge_chosen": bool(edge[best[t]]),
                         "right_edges_last": bool(ok[last[t]]), "right_good_edges_last": bool(ok[last[t]] and good[last[t]]),
                         "chance": float(ok.mean()), "reachable": bool(ok.any()),
                         "blind_right": float(np.mean([ok[i] for i in others])) if others else float("nan")})
    return rows


def summarise(rows: list[dict]) -> dict:
    blind = [r["blind_right"] for r in rows if r["blind_right"] == r["blind_right"]]
    return {"cases": len(rows), "right": float(np.mean([r["right"] for r in rows])),
            "right_good": float(np.mean([r.get("right_good", False) for r in rows])),
            "edge_chosen": float(np.mean([r.get("edge_chosen", False) for r in rows])),
            "right_edges_last": float(np.mean([r.get("right_edges_last", False) for r in rows])),
            "right_good_edges_last": float(np.mean([r.get("right_good_edges_last", False) for r in rows])),
            "chance": float(np.mean([r["chance"] for r in rows])),
            "reachable": float(np.mean([r["reachable"] for r in rows])),
            "task_blind": float(np.mean(blind)) if blind else float("nan"),
            "failed": sum("error" in r for r in rows)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default=None, help="`tog train` run folders, comma-separated, scored on the same "
                    "candidates (default: the model `tog infer` uses)")
    ap.add_argument("--objects", default=",".join(DEVELOPMENT_SET))
    ap.add_argument("--poses", type=int, default=5, help="random poses per object (capture seeds 0..poses-1)")
    ap.add_argument("--keep", type=int, default=50, help="candidates kept and scored per capture")
    ap.add_argument("--config", default="{}", help="JSON of grasp.sampler.SamplerConfig changes to the tabletop sampler")
    ap.add_argument("-o", "--out", default=None)
    args = ap.parse_args()
    try:
        config = tabletop_config_json(args.config)
    except ValueError as exc:
        ap.error(str(exc))

    from grasp.infer import ensure_default_model, load_model

    runs = args.run.split(",") if args.run else [str(ensure_default_model(progress=False))]
    models = {run: load_model(run)[0] for run in runs}
    rows = []
    for name in args.objects.split(","):
        obj = load(name)
        checker = SceneChecker(obj)
        rows += [r for p in range(args.poses) for r in judge_capture(name, obj, checker, p, models, args.keep, config)]
        for run in runs:
            s = summarise([r for r in rows if r["object"] == name and r["model"] == run])
            print(f"{name:<26} {s['cases']:5d} {s['right']:6.1%} {s['chance']:6.1%} {s['reachable']:9.1%} "
                  f"{s['task_blind']:10.1%}  {run}", flush=True)
    docs = {}
    for run in runs:
        mine = [r for r in rows if r["model"] == run]
        print(f"\nmodel: {run}\n{'object':<26} {'cases':>5} {'right':>6} {'chance':>6} {'reachable':>9} "
              f"{'task-blind':>10}")
        per = {}
        for name in args.objects.split(","):
            s = per[name] = summarise([r for r in mine if r["object"] == name])
            print(f"{name:<26} {s['cases']:5d} {s['right']:6.1%} {s['chance']:6.1%} {s['reachable']:9.1%} "
                  f"{s['task_blind']:10.1%}")
        by_task = {}
        for r in mine:
            by_task.setdefault(r["task"], []).append(r)
        pooled = summarise(mine)
        print(f"{'all':<26} {pooled['cases']:5d} {pooled['right']:6.1%} {pooled['chance']:6.1%} "
              f"{pooled['reachable']:9.1%} {pooled['task_blind']:10.1%}   (target right >= {TARGET:.0%}); "
              f"right and good on the mesh {pooled['right_good']:.1%}; an edge-pass grasp chosen in "
              f"{pooled['edge_chosen']:.1%}; with those ranked last: right {pooled['right_edges_last']:.1%}, right and "
              f"good {pooled['right_good_edges_last']:.1%}")
        for t, rs in sorted(by_task.items()):
            s = summarise(rs)
            print(f"  task {t:<19} {s['cases']:5d} {s['right']:6.1%} {s['chance']:6.1%} {s['reachable']:9.1%}"
                  f"   right and good {s['right_good']:6.1%}; edges last: right {s['right_edges_last']:6.1%}, "
                  f"right and good {s['right_good_edges_last']:6.1%}")
        docs[run] = {"pooled": pooled, "objects": per, "tasks": {t: summarise(rs) for t, rs in by_task.items()},
                     "median_chance": statistics.median(r["chance"] for r in mine) if mine else None}
    doc = {"runs": docs, "poses": args.poses, "load_average": os.getloadavg()[0], "rows": rows}
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=1)


if __name__ == "__main__":
    main()
