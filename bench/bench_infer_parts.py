"""Does `tog infer` pick the task-appropriate part? Top-1 rate on new synthetic objects vs chance.

    python bench/bench_infer_parts.py [--checkpoint RUN] [--objects 30] [-o results.json]

New instances (seeds the dataset never used) of classes that have a handle, scored for their
valid tasks whose intent prefers a part (use the working part -> hold the handle; strike;
keep the rim free; handover -> away from the handle). Success: the best-scored of the 50
candidates satisfies the intent's rule (:mod:`grasp.data.rules`, noiseless). Chance: the share
of the 50 candidates that satisfy it. Numbers are on procedural objects, not real captures.
"""
from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

CLEAR = ("use_working", "strike", "hold_contents", "handover")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--checkpoint", default=None, help="run folder (default: the default GCNGrasp model)")
    ap.add_argument("--objects", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("-o", "--out")
    args = ap.parse_args()

    import kg
    from grasp.objects.catalog import CATALOG, make_instance
    from grasp.data import rules
    from grasp.data.procedural import held_parts
    from grasp.infer import ensure_default_model, load_model
    from grasp.sampler import sample_grasps, select
    from grasp.objects.views import fused_cloud

    run_dir = Path(args.checkpoint) if args.checkpoint else ensure_default_model()
    model, cfg, adj, g = load_model(run_dir)
    data = g.data()
    rng = np.random.default_rng(args.seed)
    candidates = []
    for synset in sorted(CATALOG):
        tasks = sorted(e.tail for e in data.edges.values() if e.relation == "used_for" and e.head == synset)
        tasks = [t for t in tasks if rules.intent(t) in CLEAR]
        if tasks:
            candidates.append((synset, tasks))
    picks = [candidates[i] for i in rng.choice(len(candidates), size=min(args.objects, len(candidates)), replace=False)]
    hits, chance, n = defaultdict(float), defaultdict(float), defaultdict(int)
    role_names = list(rules.ROLES)
    for k, (synset, tasks) in enumerate(picks):
        obj = make_instance(synset, 50_000 + k)
        if "handle" not in obj.part_roles:
            continue
        cloud, parts = fused_cloud(obj, seed=50_000 + k)
        xyz = cloud[:, :3] - cloud[:, :3].mean(axis=0)
        roles = np.array([role_names.index(obj.part_roles[p]) for p in parts])
        sub = np.random.default_rng(k).choice(len(xyz), size=min(4096, len(xyz)), replace=False)
        try:
            found = sample_grasps(xyz[sub], n=600, seed=k)
        except Exception:
            continue
        cand = found.poses[select(found.poses, min(50, len(found.poses)), seed=k)]
        length = float(np.ptp(xyz, axis=0).max())
        held = [held_parts(xyz, roles, p, length, role_names) for p in cand]
        for task in tasks:
            intent = rules.intent(task)
            ok = np.array([rules.suitability(intent, h) == 1.0 for h in held])
            if ok.all() or not ok.any():
                continue  # nothing to choose between
            scores = model.score(np.c_[xyz, cloud[:, 3:]], cand, task, synset, seed=k)
            hits[intent] += float(ok[int(np.argmax(scores))])
            chance[intent] += float(ok.mean())
            n[intent] += 1
    rows = {i: {"pairs": n[i], "top1": hits[i] / n[i], "chance": chance[i] / n[i]} for i in n}
    total = sum(n.values())
    rows["all"] = {"pairs": total, "top1": sum(hits.values()) / max(total, 1), "chance": sum(chance.values()) / max(total, 1)}
    print(f"model {run_dir} ({cfg.model}, {cfg.preset}); procedural objects, seeds 50000+")
    print("| intent | object-task pairs | top-1 on the right part | chance |\n|---|---|---|---|")
    for i, r in rows.items():
        print(f"| {i} | {r['pairs']} | {r['top1']:.2f} | {r['chance']:.2f} |")
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
