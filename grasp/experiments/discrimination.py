"""Does a model rank *grasps* for the task, and *tasks* for the grasp? Two AUCs beside mAP.

Per-task AP pooled over objects rewards knowing which objects have many suitable grasps; a model
that ignores the grasp or the task can score well on it. These two figures cannot be gamed so:

* **within-task grasp AUC** -- for each (object, task) with at least one suitable and one
  unsuitable grasp: the ROC AUC of the scores of its grasps (the chance that a suitable grasp
  scores above an unsuitable one, ties count half). Averaged over those (object, task) groups,
  each with the same weight. A model that ignores the grasp scores 0.5.
* **same-grasp task AUC** -- for each (object, grasp) labelled suitable for at least one task
  and unsuitable for another: the share of (A suitable, B unsuitable) task pairs in which
  (grasp, A) scores above (grasp, B), ties half. Averaged over those grasps, each with the same
  weight. A model that ignores the task scores exactly 0.5.

Confidence intervals: percentile bootstrap over *objects* (the unit of independence: a class
and its grasps' labels are correlated within an object), resampling objects with replacement
and recomputing each mean over the groups of the drawn objects; ``n_boot`` draws, seeded.

Input rows are those of a run's ``predictions.tsv`` (:func:`grasp.experiments.train.read_predictions`):
dicts with ``obj``, ``grasp``, ``task``, ``label`` (0/1) and ``score``.
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

METRICS = ("within_task", "same_grasp")


def _pair_auc(pos: np.ndarray, neg: np.ndarray) -> float:
    """P(pos > neg) + 0.5 P(pos == neg) over all pairs: (P,), (N,) -> float."""
    d = pos[:, None] - neg[None, :]  # (P, N)
    return float(((d > 0).sum() + 0.5 * (d == 0).sum()) / d.size)


def group_aucs(rows: list[dict]) -> dict[str, dict[str, list[float]]]:
    """``{metric: {obj: [AUC of each of its groups]}}`` for both metrics.

    within_task groups are (obj, task), same_grasp groups are (obj, grasp); groups without both
    labels are skipped.
    """
    by_task: dict[tuple, list] = defaultdict(list)
    by_grasp: dict[tuple, list] = defaultdict(list)
    for r in rows:
        by_task[(r["obj"], r["task"])].append((int(r["label"]), float(r["score"])))
        by_grasp[(r["obj"], int(r["grasp"]))].append((int(r["label"]), float(r["score"])))
    out: dict[str, dict[str, list[float]]] = {m: defaultdict(list) for m in METRICS}
    for metric, groups in (("within_task", by_task), ("same_grasp", by_grasp)):
        for (obj, _), pairs in groups.items():
            y = np.array([p[0] for p in pairs])
            s = np.array([p[1] for p in pairs])
            if 0 < y.sum() < len(y):
                out[metric][obj].append(_pair_auc(s[y == 1], s[y == 0]))
    return {m: dict(v) for m, v in out.items()}


def discrimination(rows: list[dict], n_boot: int = 1000, seed: int = 0, level: float = 0.95) -> dict:
    """Both figures with bootstrap CIs over objects.

    Returns ``{metric: {"auc", "ci": [lo, hi], "groups", "objects"}}``; ``auc`` is NaN when no
    group qualifies, ``ci`` is NaN when ``n_boot`` is 0.
    """
    return _summarise(group_aucs(rows), n_boot, seed, level)


def pooled(runs: list[list[dict]], n_boot: int = 1000, seed: int = 0, level: float = 0.95) -> dict:
    """:func:`discrimination` over several runs (the folds of a study): groups are formed within
    each run (scores of different models are never compared), then all groups of an object, from
    every fold, are resampled together."""
    per: dict[str, dict[str, list[float]]] = {m: defaultdict(list) for m in METRICS}
    for rows in runs:
        for metric, by_obj in group_aucs(rows).items():
            for obj, aucs in by_obj.items():
                per[metric][obj] += aucs
    return _summarise(per, n_boot, seed, level)


def _summarise(per: dict[str, dict[str, list[float]]], n_boot: int, seed: int, level: float) -> dict:
    rng = np.random.default_rng(seed)
    res = {}
    for metric in METRICS:
        objs = sorted(per[metric])
        sums = np.array([sum(per[metric][o]) for o in objs])  # (O,)
        counts = np.array([len(per[metric][o]) for o in objs])  # (O,)
        if counts.sum() == 0:
            res[metric] = {"auc": float("nan"), "ci": [float("nan")] * 2, "groups": 0, "objects": 0}
            continue
        auc = float(sums.sum() / counts.sum())
        if n_boot < 1:  # the point estimate only (validation during training)
            res[metric] = {"auc": auc, "ci": [float("nan")] * 2, "groups": int(counts.sum()), "objects": len(objs)}
            continue
        draws = rng.integers(0, len(objs), size=(n_boot, len(objs)))  # (n_boot, O)
        boot = sums[draws].sum(1) / np.maximum(counts[draws].sum(1), 1)
        a = (1 - level) / 2
        res[metric] = {"auc": auc, "ci": [float(np.quantile(boot, a)), float(np.quantile(boot, 1 - a))],
                       "groups": int(counts.sum()), "objects": len(objs)}
    return res


def from_run(run_dir: str | Path, **kw) -> dict:
    """:func:`discrimination` of a run folder's ``predictions.tsv``."""
    from grasp.experiments.train import read_predictions

    return discrimination(read_predictions(Path(run_dir) / "predictions.tsv"), **kw)


def format_line(d: dict) -> str:
    """``within-task 0.862 [0.84, 0.88], same-grasp 0.810 [0.79, 0.83]``."""
    return ", ".join(f"{m.replace('_', '-')} {d[m]['auc']:.3f} [{d[m]['ci'][0]:.3f}, {d[m]['ci'][1]:.3f}]"
                     for m in METRICS)
