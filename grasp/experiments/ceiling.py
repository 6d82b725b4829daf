"""How well could any model do? Ceilings of the discrimination AUCs on the procedural dataset.

The procedural labels are votes of simulated annotators on a part rule (:mod:`grasp.data.rules`):
each task has an *intent*, each intent a rule on the parts a grasp holds. Two ceilings:

- **label ceiling**: the noiseless rule with every task's true intent, scored against the voted
  labels. No model beats it but by luck: what is left is annotator noise and ambiguous grasps.
- **knowledge ceiling** (held-out task): a held-out task's intent is not given; what can be known
  is what the knowledge graph (or the text model) says about it. The noiseless rule is scored with
  the intent of the *known* task most similar to it, by the Jaccard similarity of their graph
  neighbours (``graph``: the classes they are used for; :mod:`grasp.model.transfer`) or by the
  cosine of their text embeddings (``text``). A model that transfers what it learned from similar
  tasks cannot do better than its similarity allows.

Both need the procedural side information (``synthetic/<object>/parts.json``: what each grasp
holds); the released TaskGrasp has none.

    python -m grasp.experiments.ceiling [--data DIR] [--split task] [--split-seed N] [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from grasp.data import rules, splits
from grasp.data.taskgrasp import Sample, TaskGraspData
from grasp.experiments.discrimination import discrimination, pooled
from grasp.experiments.errors import RunError

INTENT_SOURCES = ("truth", "graph", "text")


def held_parts(data: TaskGraspData) -> dict[tuple[str, int], rules.HeldParts]:
    """``{(object, grasp): HeldParts}`` from the procedural side information; :class:`RunError`
    for a dataset without it."""
    side = data.root.parent / "synthetic"
    out = {}
    for obj in data.objects:
        path = side / obj / "parts.json"
        if not path.is_file():
            raise RunError(f"{path}: missing; ceilings need the procedural dataset's side information")
        rec = json.loads(path.read_text(encoding="utf-8"))
        roles = frozenset(rec["part_roles"])
        for gid, h in enumerate(rec["held"]):
            out[(obj, gid)] = rules.HeldParts(h["share"], h["working_distance"], roles)
    return out


def similarities(data: TaskGraspData, source: str, variant: str = "tasks") -> dict[tuple[str, str], float]:
    """``{(task a, task b): similarity}`` over the dataset's tasks: Jaccard of graph neighbours
    (``graph``, on the shipped ontology's ``variant``) or text-embedding cosine (``text``)."""
    tasks = sorted(data.tasks)
    if source == "graph":
        import kg
        from kg.adjacency import adjacency

        from grasp.model.gcn import adjacency_matrix
        from grasp.model.transfer import neighbourhood_similarity

        adj = adjacency(kg.open(None).view(variant, 0.0), variant, 0.0)
        sim = neighbourhood_similarity(adjacency_matrix(adj)).numpy()
        pos = {n: i for i, n in enumerate(adj.names)}
        return {(a, b): float(sim[pos[a], pos[b]]) if a in pos and b in pos else 0.0 for a in tasks for b in tasks}
    if source == "text":
        from grasp.model.embeddings import embed_texts

        e = dict(zip(tasks, embed_texts([t.replace("_", " ") for t in tasks])))
        return {(a, b): float(e[a] @ e[b]) for a in tasks for b in tasks}
    raise RunError(f"unknown intent source {source!r}; use one of {', '.join(INTENT_SOURCES)}")


def intents(test_tasks, known_tasks, source: str, sim: dict | None = None) -> dict[str, str]:
    """The intent a ceiling gives each test task: its own (``truth``) or that of the most similar
    known task (ties: the first in name order)."""
    if source == "truth":
        return {t: rules.intent(t) for t in test_tasks}
    known = sorted(known_tasks)  # max() keeps the first of equals
    return {t: rules.intent(max(known, key=lambda k: sim[(t, k)])) for t in test_tasks}


def rule_rows(test: list[Sample], held: dict, intent_of: dict[str, str], synsets: dict[str, str]) -> list[dict]:
    """Prediction rows (as a run writes them) scored by the noiseless rule."""
    return [{"obj": s.obj, "grasp": s.grasp_id, "task": s.task, "synset": synsets[s.obj], "label": s.label,
             "score": rules.suitability(intent_of[s.task], held[(s.obj, s.grasp_id)])} for s in test]


def ceilings(data: TaskGraspData, split: str = "task", sources=INTENT_SOURCES, n_boot: int = 0,
             split_seed: int = 0) -> list[dict]:
    """Per fold of ``split`` (the folds of ``split_seed``, see :func:`grasp.data.splits.folds_of`):
    for each intent source, both AUCs of the rule and the share of test tasks given their true
    intent; then a row ``fold="pooled"`` over the folds' groups, as the study tables pool them
    (:func:`~grasp.experiments.discrimination.pooled`). Sources other than ``truth`` apply to the
    task split only."""
    held = held_parts(data)
    sims = {s: similarities(data, s) for s in sources if s != "truth" and split == "task"}
    out, runs = [], {}
    for f, fold in enumerate(splits.folds_of(data, split, split_seed, stage1_negatives=False)):
        test = fold["test"]
        test_tasks = sorted({s.task for s in test})
        known = {s.task for s in fold["train"]}
        row = {"fold": f}
        for source in sources:
            if source != "truth" and split != "task":
                continue
            it = intents(test_tasks, known, source, sims.get(source))
            rows = rule_rows(test, held, it, data.synsets)
            runs.setdefault(source, []).append(rows)
            d = discrimination(rows, n_boot=n_boot)
            row[source] = {"within_task": d["within_task"]["auc"], "same_grasp": d["same_grasp"]["auc"],
                           "intent_right": sum(it[t] == rules.intent(t) for t in test_tasks) / len(test_tasks)}
        out.append(row)
    total = {}
    for source, rr in runs.items():
        d = pooled(rr, n_boot=n_boot)
        right = [r[source]["intent_right"] for r in out]
        total[source] = {"within_task": d["within_task"]["auc"], "same_grasp": d["same_grasp"]["auc"],
                         "intent_right": sum(right) / len(right)}
    return out + [{"fold": "pooled", **total}]


def main(argv: list[str] | None = None) -> int:
    from grasp.data import procedural

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=None, help="a procedural dataset folder (default: the embedded one)")
    ap.add_argument("--split", default="task", choices=("instance", "class", "task"))
    ap.add_argument("--split-seed", type=int, default=0, help="fold assignment (0: the dataset's written splits)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.split_seed < 0:
        ap.error("--split-seed must be >= 0")
    try:
        rows = ceilings(procedural.ensure(args.data, progress=False), args.split, split_seed=args.split_seed)
    except (RunError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    sources = [s for s in INTENT_SOURCES if s in rows[0]]
    print("fold   " + "  ".join(f"{s + ': within / same-grasp (intent right)':<40}" for s in sources))
    folds = [r for r in rows if r["fold"] != "pooled"]
    mean = {"fold": "mean", **{s: {k: sum(x[s][k] for x in folds) / len(folds) for k in folds[0][s]} for s in sources}}
    for r in folds + [mean, rows[-1]]:
        print(f"{r['fold']!s:<6} " + "  ".join(
            f"{r[s]['within_task']:.3f} / {r[s]['same_grasp']:.3f} ({r[s]['intent_right']:.0%})".ljust(40)
            for s in sources))
    return 0


if __name__ == "__main__":
    sys.exit(main())
