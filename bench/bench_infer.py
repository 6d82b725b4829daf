"""`tog infer` end to end: time per stage for a synthetic mug on a table, 4096 object points.

    python bench/bench_infer.py [--presets cpu,paper] [-n 3] [-o results.json]

Stages: load (reading the .npy capture), segmentation (RANSAC table removal + DBSCAN),
sampling (600 candidates, 50 kept by farthest point sampling), scoring (the model on 50 grasps).
The model weights are untrained: the timing does not depend on them. Medians over n repeats;
the paper: about 3 s to score 50 grasps on a GTX 1080 Ti.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--presets", default="cpu,paper")
    ap.add_argument("-n", type=int, default=3)
    ap.add_argument("-o", "--out")
    args = ap.parse_args()

    import torch

    import kg
    from grasp import scene
    from grasp.objects.catalog import make_instance
    from grasp.model import build_model, preset, text_embeddings
    from grasp.sampler import sample_grasps, select
    from grasp.objects.views import tabletop_scene

    cloud, _ = tabletop_scene(make_instance("mug.n.04", 3), seed=3)
    tmp = Path(tempfile.mkdtemp()) / "scene.npy"
    np.save(tmp, cloud)
    adj = kg.open().adjacency("tasks+wordnet")
    emb = text_embeddings(adj)
    results = {"machine": f"{os.cpu_count()} cores, torch {torch.__version__}, threads {torch.get_num_threads()}",
               "stages_s": {}}
    for name in args.presets.split(","):
        torch.manual_seed(0)
        model = build_model("gcngrasp", preset(name), adj, emb).eval()
        rows = {"load": [], "segmentation": [], "sampling": [], "scoring": []}
        for rep in range(args.n):
            t0 = time.perf_counter()
            pts = scene.load_cloud(tmp)
            rows["load"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            obj, _ = scene.extract_object(pts, seed=rep)
            rows["segmentation"].append(time.perf_counter() - t0)
            sub = obj[np.random.default_rng(rep).choice(len(obj), size=min(4096, len(obj)), replace=False)]
            t0 = time.perf_counter()
            found = sample_grasps(sub[:, :3], n=600, seed=rep)
            cand = found.poses[select(found.poses, 50, seed=rep)]
            rows["sampling"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            model.score(sub, cand, "pour", "mug.n.04", seed=rep)
            rows["scoring"].append(time.perf_counter() - t0)
        med = {k: statistics.median(v) for k, v in rows.items()}
        med["total"] = sum(med.values())
        results["stages_s"][name] = med
        print(f"{name:>6}: " + ", ".join(f"{k} {v:.2f} s" for k, v in med.items()))
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
