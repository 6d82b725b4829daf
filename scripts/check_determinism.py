"""Is the procedural dataset the same on every CPU? Build a sample of the default preset's objects
under different numerical set-ups and compare what comes out.

Each set-up runs in a fresh process (the variables take effect at library load): the BLAS thread
count, OpenBLAS kernels for another CPU generation (``OPENBLAS_CORETYPE``), and numpy's SIMD
dispatch limited to the x86-64 baseline (``NPY_DISABLE_CPU_FEATURES``). For every object it
compares the fused cloud, the sampled grasp poses, the candidate count and the labels (Stage 1
and Stage 2), and prints one table row per set-up.

It then trains one small run (``--train``: the tiny preset on a miniature dataset) under torch's
CPU kernel levels (``ATEN_CPU_CAPABILITY`` default / avx2 / avx512) and thread counts, and
compares the test predictions digit for digit.

    python scripts/check_determinism.py [--objects 12] [--train] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SETUPS = {
    "reference (as installed, 2 threads)": {},
    "1 BLAS/OpenMP thread": {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
    "OpenBLAS Prescott kernels (SSE3)": {"OPENBLAS_CORETYPE": "Prescott"},
    "OpenBLAS Haswell kernels (AVX2)": {"OPENBLAS_CORETYPE": "Haswell"},
    "cloud with 1e-6 relative noise (another ray caster)": {"TOG_CHECK_CLOUD_NOISE": "1e-6"},
    "numpy SIMD at the x86-64-v2 baseline": {"NPY_DISABLE_CPU_FEATURES": "AVX2 FMA3 AVX512F AVX512CD AVX512_SKX "
                                             "AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR F16C"},
}

CHILD = r"""
import hashlib, json, os, sys, tempfile
from pathlib import Path
import numpy as np
from grasp.data import procedural
eps = float(os.environ.get("TOG_CHECK_CLOUD_NOISE", "0"))
if eps:  # a stand-in for another CPU's ray caster: relative noise on every cloud coordinate
    import grasp.objects.views as views
    fused = views.fused_cloud
    def noisy(*a, **k):
        c, parts = fused(*a, **k)
        c = c.copy()
        c[:, :3] *= 1 + eps * np.random.default_rng(7).standard_normal(c[:, :3].shape)
        return c, parts
    views.fused_cloud = noisy
plan = procedural.object_plan(procedural.PRESETS["default"], 0)
idx = json.loads(sys.argv[1])
out = Path(tempfile.mkdtemp())
(out / "taskgrasp" / "scans").mkdir(parents=True); (out / "synthetic").mkdir()
res = {}
for i in idx:
    rec = procedural.build_object(plan[i], out, procedural.N_CANDIDATES)
    scan = out / "taskgrasp" / "scans" / plan[i].name
    h = lambda a: hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()[:16]
    res[plan[i].name] = {"cloud": h(np.load(scan / "fused_pc_clean.npy")),
                         "grasps": h(np.load(scan / "fused_grasps_clean.npy")),
                         "candidates": rec["candidates"], "annotated": len(rec["held"]),
                         "labels": hashlib.sha256(json.dumps([rec["stage1"], rec["stage2"]], sort_keys=True).encode()).hexdigest()[:16]}
import threadpoolctl
res["_blas"] = [(p.get("internal_api"), p.get("architecture"), p.get("num_threads")) for p in threadpoolctl.threadpool_info()]
print(json.dumps(res))
"""


TRAIN_SETUPS = {
    "torch as installed, 2 threads": {},
    "the same again (run to run)": {},
    "torch 1 thread": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
    "torch kernels: avx2": {"ATEN_CPU_CAPABILITY": "avx2"},
    "torch kernels: default (no SIMD dispatch)": {"ATEN_CPU_CAPABILITY": "default"},
}

TRAIN_CHILD = r"""
import hashlib, json, sys
from pathlib import Path
import torch
from grasp.experiments.config import RunConfig
from grasp.experiments.train import run
from grasp.data import procedural
data = sys.argv[1]
cfg = RunConfig(model="gcngrasp", preset="tiny", split="instance", fold=0, epochs=2, batch_size=8, train_samples=32,
                data=data)
out = Path(sys.argv[2])
doc = run(cfg, out, progress=False)
rows = (out / "predictions.tsv").read_text()
print(json.dumps({"predictions": hashlib.sha256(rows.encode()).hexdigest()[:16], "metrics": doc["metrics"],
                  "capability": torch.backends.cpu.get_cpu_capability()}))
"""


def train_check() -> list[str]:
    import tempfile

    tmp = Path(tempfile.mkdtemp())
    data = tmp / "tiny"
    r = subprocess.run([sys.executable, "-m", "cli.main", "data", "make", "--preset", "tiny", "--out", str(data),
                        "--quiet"], cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        return [f"tiny dataset build failed: {r.stderr.strip()[-300:]}"]
    res = {}
    for i, (name, extra) in enumerate(TRAIN_SETUPS.items()):
        env = dict(os.environ, **extra)
        r = subprocess.run([sys.executable, "-c", TRAIN_CHILD, str(data), str(tmp / f"run{i}")], cwd=ROOT, env=env,
                           capture_output=True, text=True)
        res[name] = json.loads(r.stdout.strip().splitlines()[-1]) if r.returncode == 0 else {"error": r.stderr[-300:]}
    ref = next(iter(res.values()))
    lines = ["", "| training set-up | torch CPU kernels | predictions equal | metrics equal |", "|---|---|---|---|"]
    for name, x in res.items():
        if "error" in x:
            lines.append(f"| {name} | failed: {x['error'].strip().splitlines()[-1]} | | |")
            continue
        lines.append(f"| {name} | {x['capability']} | {'yes' if x['predictions'] == ref.get('predictions') else 'no'} | "
                     f"{'yes' if json.dumps(x['metrics'], sort_keys=True) == json.dumps(ref.get('metrics'), sort_keys=True) else 'no'} |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=12, help="objects spread over the 190 of the default preset")
    ap.add_argument("--json", default=None, help="write the full comparison here")
    ap.add_argument("--include", default="basket,coat_hanger,frying_pan",
                    help="also every object whose class lemma is one of these (hard shapes near the sampler's limits)")
    ap.add_argument("--only", default=None, help="run only the reference and the set-ups whose name holds this")
    ap.add_argument("--train", action="store_true", help="also compare a small training run across torch set-ups")
    args = ap.parse_args(argv)
    if args.objects == 0:
        print("\n".join(train_check()))
        return 0
    n = 190
    idx = {round(i * (n - 1) / max(1, args.objects - 1)) for i in range(args.objects)}
    if args.include:
        sys.path.insert(0, str(ROOT))
        from grasp.data import procedural

        plan = procedural.object_plan(procedural.PRESETS["default"], 0)
        wanted = set(args.include.split(","))
        idx |= {i for i, p in enumerate(plan) if p.name.split("_", 1)[1] in wanted}
    idx = sorted(idx)
    results = {}
    for i, (name, extra) in enumerate(SETUPS.items()):
        if args.only and i > 0 and args.only not in name:
            continue
        env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES")}
        env.update(extra)
        r = subprocess.run([sys.executable, "-c", CHILD, json.dumps(idx)], cwd=ROOT, env=env, capture_output=True,
                           text=True)
        if r.returncode != 0:
            print(f"{name}: failed: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}")
            continue
        results[name] = json.loads(r.stdout.strip().splitlines()[-1])
    if not results:
        print("no set-up ran", file=sys.stderr)
        return 1
    ref_name = next(iter(results))
    ref = results[ref_name]
    objs = [k for k in ref if not k.startswith("_")]
    print(f"{len(objs)} objects of the default preset: {', '.join(objs)}\n")
    print("| set-up | BLAS kernel | clouds equal | grasp poses equal | candidate counts equal | labels equal |")
    print("|---|---|---|---|---|---|")
    for name, res in results.items():
        def same(key):
            return sum(res[o][key] == ref[o][key] for o in objs)
        blas = ", ".join(sorted({str(b[1]) for b in res["_blas"] if b[0] == "openblas"})) or "-"
        print(f"| {name} | {blas} | {same('cloud')}/{len(objs)} | {same('grasps')}/{len(objs)} | "
              f"{sum(res[o]['candidates'] == ref[o]['candidates'] and res[o]['annotated'] == ref[o]['annotated'] for o in objs)}/{len(objs)} | "
              f"{same('labels')}/{len(objs)} |")
    if args.train:
        print("\n".join(train_check()))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
