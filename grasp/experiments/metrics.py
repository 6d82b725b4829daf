"""Average precision per object instance, class and task, pooled over folds (the paper's protocol).

Each test grasp appears in exactly one fold, so pooling the folds' predictions gives every
category one AP. Categories without a positive have no AP: they are left out of the mean and
counted. AP is scikit-learn's ``average_precision_score``.
"""
from __future__ import annotations

from collections import defaultdict

import numpy as np

LEVELS = ("instance", "class", "task")


def per_category(rows: list[dict]) -> dict[str, dict[str, float]]:
    """``{level: {category: AP}}`` from rows with keys obj, synset, task, label, score."""
    from sklearn.metrics import average_precision_score

    out: dict[str, dict[str, float]] = {}
    for level, key in zip(LEVELS, ("obj", "synset", "task")):
        groups: dict[str, list] = defaultdict(list)
        for r in rows:
            groups[r[key]].append((r["label"], r["score"]))
        aps = {}
        for cat, pairs in sorted(groups.items()):
            y = np.array([p[0] for p in pairs])
            if y.sum() == 0:
                continue
            aps[cat] = float(average_precision_score(y, np.array([p[1] for p in pairs])))
        out[level] = aps
    return out


def summary(rows: list[dict]) -> dict:
    """Three mAPs (percent), with how many categories had no positive and were left out."""
    aps = per_category(rows)
    res = {}
    for level, key in zip(LEVELS, ("obj", "synset", "task")):
        cats = {r[key] for r in rows}
        vals = list(aps[level].values())
        res[level] = {
            "mAP": 100.0 * float(np.mean(vals)) if vals else float("nan"),
            "categories": len(cats),
            "left_out": len(cats) - len(vals),
        }
    return {"mAP": res, "ap": aps, "samples": len(rows), "positives": int(sum(r["label"] for r in rows))}
