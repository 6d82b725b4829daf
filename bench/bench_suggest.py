"""Leave-one-out evaluation of the Used-For generators against the paper's Used-For table.

classes: for each of the 75 classes, remove its Used-For edges, ask each generator for the tasks
         it could be used for (ranking all 56 tasks), and compare with the removed edges.
tasks:   for each of the 56 tasks, remove its Used-For edges and rank the 75 classes for it.
Metrics (means over held-out items): precision@5, recall@10, average precision
(sklearn.metrics.average_precision_score). Baseline: always the most frequent tasks (classes with
most tasks) of the remaining graph.

    python bench/bench_suggest.py [-o results.json] [--methods embedding,wordnet,both]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from sklearn.metrics import average_precision_score  # noqa: E402

import kg  # noqa: E402
from kg import generators  # noqa: E402
from kg import wordnet as W  # noqa: E402
from kg.generators.base import FeatureGenerator, used_for_table  # noqa: E402


def metrics(ranked: list[str], scores: dict[str, float], gold: set[str], pool: list[str]) -> dict:
    y = np.array([1 if x in gold else 0 for x in pool])
    s = np.array([scores.get(x, 0.0) for x in pool])
    return {"p@5": len(set(ranked[:5]) & gold) / 5, "r@10": len(set(ranked[:10]) & gold) / len(gold),
            "ap": float(average_precision_score(y, s))}


def baseline(rest, mode, pool):
    table = used_for_table(rest)
    if mode == "classes":  # rank tasks by how many classes use them
        cnt = Counter(t for ts in table.values() for t in ts)
    else:  # rank classes by how many tasks they have
        cnt = Counter({c: len(ts) for c, ts in table.items()})
    n = max(cnt.values()) if cnt else 1
    scores = {x: cnt.get(x, 0) / n + 1e-6 * (len(pool) - i) for i, x in enumerate(sorted(pool))}
    return sorted(pool, key=lambda x: (-scores[x], x)), scores


def run(data, mode, methods):
    table = used_for_table(data)
    classes = sorted(n for n, nd in data.nodes.items() if nd.type == "class")
    tasks = sorted(n for n, nd in data.nodes.items() if nd.type == "task")
    items = [c for c in classes if c in table] if mode == "classes" else sorted({t for ts in table.values() for t in ts})
    res = {m: [] for m in ["baseline"] + methods}
    gens = {m: generators.get(m) for m in methods}
    for it in items:
        if mode == "classes":
            gold, pool = table[it], tasks
            rest = FeatureGenerator._without(data, head=it)
        else:
            gold = {c for c, ts in table.items() if it in ts}
            pool = classes
            rest = FeatureGenerator._without(data, task=it)
        ranked, scores = baseline(rest, mode, pool)
        res["baseline"].append(metrics(ranked, scores, gold, pool))
        for m, g in gens.items():
            ps = g.propose(rest, head=it, top_k=None) if mode == "classes" else g.propose(rest, task=it, top_k=None)
            key = (lambda p: p.tail) if mode == "classes" else (lambda p: p.head)
            ranked = [key(p) for p in ps]
            scores = {key(p): p.score for p in ps}
            res[m].append(metrics(ranked, scores, gold, pool))
    return {m: {k: float(np.mean([r[k] for r in rs])) for k in ("p@5", "r@10", "ap")} | {"n": len(rs)}
            for m, rs in res.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output")
    ap.add_argument("--methods", default="embedding,wordnet,both")
    a = ap.parse_args(argv)
    t0 = time.time()
    W.install()
    data = kg.open().data()
    methods = [m.strip() for m in a.methods.split(",") if m.strip()]
    out = {}
    for mode in ("classes", "tasks"):
        t = time.time()
        out[mode] = run(data, mode, methods)
        out[mode]["seconds"] = round(time.time() - t, 1)
    label = {"classes": "class held out (suggest its tasks)", "tasks": "task held out (suggest its classes)"}
    print("| held out | method | P@5 | R@10 | AP |")
    print("|---|---|---|---|---|")
    for mode in ("classes", "tasks"):
        for m in ["baseline"] + methods:
            r = out[mode][m]
            name = "most-frequent baseline" if m == "baseline" else m
            print(f"| {label[mode]} ({r['n']}) | {name} | {r['p@5']:.3f} | {r['r@10']:.3f} | {r['ap']:.3f} |")
    out["seconds"] = round(time.time() - t0, 1)
    print(f"\n{out['seconds']} s")
    if a.output:
        Path(a.output).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
