"""Dataset statistics: sizes, label balance, annotator agreement and agreement between tasks."""
from __future__ import annotations

import json
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from grasp.data.annotate import N_ANNOTATORS, STAGE1_YES, randolph_kappa
from grasp.data.taskgrasp import TaskGraspData


def task_agreement(data: TaskGraspData) -> dict[str, float]:
    """Per object: Randolph's kappa with the object's valid tasks as raters of its grasps
    (how alike the grasps for different tasks are; the paper: 0.19 to 0.93)."""
    by_obj: dict[str, dict[int, list[int]]] = defaultdict(lambda: defaultdict(list))
    tasks_of: dict[str, set] = defaultdict(set)
    for (o, g, t), lab in data.stage2.items():
        tasks_of[o].add(t)
    for (o, g, t), lab in sorted(data.stage2.items()):
        by_obj[o][g].append(int(lab == 1))
    out = {}
    for o, grasps in by_obj.items():
        n = len(tasks_of[o])
        rows = [v for v in grasps.values() if len(v) == n]
        if n >= 2 and rows:
            out[o] = randolph_kappa(np.array([sum(v) for v in rows]), n)
    return dict(sorted(out.items()))


def stage2_votes(root: Path) -> np.ndarray | None:
    """Yes-counts of the simulated annotators (procedural data only: ``synthetic/stage2_votes.tsv``)."""
    path = root.parent / "synthetic" / "stage2_votes.tsv"
    if not path.is_file():
        return None
    rows = [line.split("\t") for line in path.read_text().splitlines()[1:] if line.strip()]
    return np.array([sum(int(v) for v in r[3:]) for r in rows], dtype=int)


def compute(data: TaskGraspData) -> dict:
    labels = Counter(data.stage2.values())
    s1 = Counter(data.stage1.values())
    yes1 = np.array([STAGE1_YES[v] for v in data.stage1.values()])
    votes2 = stage2_votes(data.root)
    agree = task_agreement(data)
    vals = np.array(list(agree.values())) if agree else np.array([])
    n_pos = labels.get(1, 0)
    return {
        "root": str(data.root),
        "objects": len(data.synsets),
        "classes": len(set(data.synsets.values())),
        "tasks_with_labels": len({t for _, _, t in data.stage2}),
        "grasps": int(sum(len(v) for v in data.grasp_ids.values())),
        "stage1_pairs": len(data.stage1),
        "stage1_labels": dict(sorted(s1.items())),
        "stage2_labels": {str(k): v for k, v in sorted(labels.items())},
        "stage2_positive_share": n_pos / max(1, sum(labels.values())),
        "valid_tasks_per_object": len(data.positive_pairs()) / max(1, len(data.synsets)),
        "kappa_stage1": randolph_kappa(yes1, N_ANNOTATORS) if len(yes1) else None,
        "kappa_stage2": randolph_kappa(votes2, N_ANNOTATORS) if votes2 is not None else None,
        "task_agreement": {
            "min": float(vals.min()) if len(vals) else None,
            "max": float(vals.max()) if len(vals) else None,
            "median": float(np.median(vals)) if len(vals) else None,
            "share_below_0.5": float((vals < 0.5).mean()) if len(vals) else None,
            "per_object": agree,
        },
    }


def histogram(stats: dict, out: str | Path) -> Path:
    """PNG histogram of the per-object agreement between tasks."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vals = list(stats["task_agreement"]["per_object"].values())
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    ax.hist(vals, bins=np.linspace(-0.2, 1.0, 25), color="#4477aa", edgecolor="white")
    ax.axvline(0.5, color="#cc3311", ls="--", lw=1)
    ax.set_xlabel("Randolph's kappa between tasks (per object)")
    ax.set_ylabel("objects")
    share = stats["task_agreement"]["share_below_0.5"]
    ax.set_title(f"{len(vals)} objects; {share:.0%} below 0.5" if share is not None else "no objects")
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out


def to_json(stats: dict) -> str:
    return json.dumps(stats, indent=2)
