"""How well tog's WordNet compression rebuilds the paper's Is-A hierarchy (75 classes, 106 edges).

Two measurements for each variant of the rules (kg.wordnet.Rules):
  scratch  build the whole hierarchy from WordNet for the 75 classes (compress_paths) and compare
           its edges with the paper's 106 Is-A edges: share reproduced (recall) and precision.
  attach   leave one class out: remove its own Is-A edges (and concepts left childless), run
           kg.wordnet.attach(class, rest) and compare the edges it proposes with the paper's edges
           out of that class and out of the concepts it recreates.

    python bench/bench_hierarchy.py [-o results.json] [--quick]
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import kg  # noqa: E402
from kg import wordnet as W  # noqa: E402
from kg.records import KGData  # noqa: E402


def gold_edges(data: KGData) -> set[tuple[str, str]]:
    return {(e.head, e.tail) for e in data.edges.values() if e.relation == "is_a" and e.source == "wordnet"}


def without_class_isa(data: KGData, cls: str) -> KGData:
    """The graph minus the class's outgoing Is-A edges and the concepts that leaves childless."""
    out = data.copy()
    for k in [k for k, e in out.edges.items() if e.relation == "is_a" and e.head == cls]:
        del out.edges[k]
    while True:
        has_child = {e.tail for e in out.edges.values() if e.relation == "is_a"}
        orphan = [n for n, nd in out.nodes.items() if nd.type == "concept" and n not in has_child and n != W.ROOT]
        if not orphan:
            return out
        for n in orphan:
            del out.nodes[n]
        for k in [k for k, e in out.edges.items() if e.head in orphan or e.tail in orphan]:
            del out.edges[k]


def scratch(classes, gold, rules) -> dict:
    pred = W.compress_paths(classes, rules)
    tp = len(pred & gold)
    return {"reproduced": tp, "gold": len(gold), "predicted": len(pred), "share": tp / len(gold),
            "precision": tp / len(pred) if pred else 0.0,
            "missing": sorted(map(list, gold - pred)), "extra": sorted(map(list, pred - gold))}


def leave_one_out(data, classes, gold, rules) -> dict:
    tp = fp = fn = 0
    exact = 0
    wrong = []
    for c in classes:
        rest = without_class_isa(data, c)
        removed = gold - gold_edges(rest)  # the class's edges and those of concepts that went with it
        _, edges = W.attach(c, rest, rules)
        pred = {(e.head, e.tail) for e in edges}
        t = len(pred & removed)
        tp, fp, fn = tp + t, fp + len(pred - removed), fn + len(removed - pred)
        if pred == removed:
            exact += 1
        else:
            wrong.append({"class": c, "missing": sorted(map(list, removed - pred)), "extra": sorted(map(list, pred - removed))})
    return {"reproduced": tp, "gold": tp + fn, "predicted": tp + fp, "share": tp / (tp + fn),
            "precision": tp / (tp + fp) if tp + fp else 0.0, "classes_exact": exact, "classes": len(classes),
            "wrong": wrong}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", help="write the results as JSON")
    ap.add_argument("--quick", action="store_true", help="only the default rules")
    a = ap.parse_args(argv)
    t0 = time.time()
    W.install()
    data = kg.open().data()
    gold = gold_edges(data)
    classes = sorted(n for n, nd in data.nodes.items() if nd.type == "class")
    W.information_content()
    variants = [W.DEFAULT_RULES]
    if not a.quick:
        for ic, sc, nc, kt, j in itertools.product([0, 2.0, 2.5, 2.75, 3.0], [True, False], [True, False],
                                                    [True, False], [True, False]):
            r = W.Rules(ic, sc, nc, kt, j)
            if r != W.DEFAULT_RULES:
                variants.append(r)
    rows = []
    for r in variants:
        s = scratch(classes, gold, r)
        rows.append({"rules": r.describe(), "default": r == W.DEFAULT_RULES, "scratch": s})
    rows.sort(key=lambda x: (-x["scratch"]["share"] - x["scratch"]["precision"], not x["default"]))
    # leave-one-out attach for the default and the best few others
    for row in rows[:6]:
        r = next(v for v in variants if v.describe() == row["rules"])
        row["attach_loo"] = leave_one_out(data, classes, gold, r)
    print(f"# Is-A hierarchy rebuilt from WordNet 3.0 (SemCor IC), {len(classes)} classes, {len(gold)} paper edges\n")
    print("| rules | scratch share | scratch precision | attach LOO share | attach LOO precision | classes exact |")
    print("|---|---|---|---|---|---|")
    for row in rows[:12]:
        s, l = row["scratch"], row.get("attach_loo")
        lo = (f"{l['share']:.3f} ({l['reproduced']}/{l['gold']}) | {l['precision']:.3f} | {l['classes_exact']}/{l['classes']}"
              if l else "- | - | -")
        mark = " **(default)**" if row["default"] else ""
        print(f"| {row['rules']}{mark} | {s['share']:.3f} ({s['reproduced']}/{s['gold']}) | {s['precision']:.3f} | {lo} |")
    print(f"\n{len(rows)} variants; {time.time() - t0:.1f} s")
    d = next(r for r in rows if r["default"])
    if d.get("attach_loo", {}).get("wrong"):
        print("default rules, classes not rebuilt exactly by attach():")
        for w in d["attach_loo"]["wrong"]:
            print(f"  {w['class']}: missing {w['missing']} extra {w['extra']}")
    if a.output:
        Path(a.output).write_text(json.dumps({"classes": len(classes), "gold_edges": len(gold), "variants": rows,
                                              "seconds": round(time.time() - t0, 1)}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
