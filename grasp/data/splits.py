"""Held-out splits: instance, class or task, k-fold, each category held out exactly once.

``grasp`` (not in the release) holds out grasps: every object, class and task is trained on and
new grasps of known objects are tested (the split of a model meant for use, e.g. ``tog infer``'s
default model, which must know every task a user may ask for).

Fold ``f`` tests on the ``f``-th quarter of the categories; of the remaining categories about
0.10 / 0.75 go to validation, the rest to training (overall about 0.65 / 0.10 / 0.25 as in the
release). Only Stage-1-valid pairs (those with Stage-2 labels) are ever tested; the grasps of a
Stage-1-negative pair join training and validation as negatives when ``stage1_negatives``.
Splits are written in the released ``splits_final/{i,o,t}/{fold}/{split}_split.txt`` format.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from grasp.data.taskgrasp import SPLIT_KINDS, DataFormatError, Sample, TaskGraspData, parse_stage2_line
from kg.files import atomic_write

SPLITS = ("train", "val", "test")


def category(sample: Sample, kind: str, data: TaskGraspData) -> str:
    if kind == "instance":
        return sample.obj
    if kind == "class":
        return data.synsets[sample.obj]
    if kind == "task":
        return sample.task
    if kind == "grasp":
        return f"{sample.obj}/{sample.grasp_id}"
    raise DataFormatError(f"unknown split kind {kind!r}; use instance, class, task or grasp")


def assign(categories: list[str], folds: int, seed: int, val_fraction: float = 0.10 / 0.75) -> list[dict[str, str]]:
    """Per fold, ``{category: split}`` with every category in exactly one test fold."""
    cats = sorted(set(categories))
    if len(cats) < folds:
        raise DataFormatError(f"{len(cats)} categories cannot be split into {folds} folds")
    order = [cats[i] for i in np.random.default_rng(seed).permutation(len(cats))]
    parts = np.array_split(np.arange(len(order)), folds)
    out = []
    for f in range(folds):
        test = {order[i] for i in parts[f]}
        rest = [c for c in order if c not in test]
        n_val = max(1, int(round(val_fraction * len(rest)))) if len(rest) > 1 else 0
        val = set(rest[:n_val])
        out.append({c: ("test" if c in test else "val" if c in val else "train") for c in cats})
    return out


def make_splits(data: TaskGraspData, kind: str, folds: int = 4, seed: int = 0,
                stage1_negatives: bool = True) -> list[dict[str, list[Sample]]]:
    """``[fold] -> {"train"|"val"|"test": [Sample]}``."""
    valid = data.samples(stage1_negatives=False)
    cats = [category(s, kind, data) for s in valid]
    out = []
    for table in assign(cats, folds, seed):
        split: dict[str, list[Sample]] = {k: [] for k in SPLITS}
        for s in valid:
            split[table[category(s, kind, data)]].append(s)
        if stage1_negatives:
            _add_stage1_negatives(split, table, data, kind)
        out.append(split)
    return out


def _add_stage1_negatives(split: dict[str, list[Sample]], table: dict[str, str], data: TaskGraspData, kind: str) -> None:
    """Grasps of Stage-1-negative pairs join the split of their category, never the test split."""
    for s in data.samples(stage1_negatives=True):
        if (s.obj, s.grasp_id, s.task) in data.stage2:
            continue
        where = table.get(category(s, kind, data), "train")
        if where != "test":
            split[where].append(s)


def write_splits(data: TaskGraspData, kind: str, folds: int = 4, seed: int = 0) -> Path:
    """Write the Stage-2 lines of each split in the released format; returns the kind's folder."""
    base = data.root / "splits_final" / SPLIT_KINDS[kind]
    for f, split in enumerate(make_splits(data, kind, folds, seed, stage1_negatives=False)):
        d = base / str(f)
        d.mkdir(parents=True, exist_ok=True)
        for name, samples in split.items():
            lines = [s.line(data.stage2[(s.obj, s.grasp_id, s.task)]) for s in samples]
            atomic_write(d / f"{name}_split.txt", "\n".join(lines) + "\n")
    return base


def read_splits(data: TaskGraspData, kind: str, stage1_negatives: bool = True) -> list[dict[str, list[Sample]]]:
    """Read ``splits_final/<kind>/*``; Stage-1 negatives join train/val by their category. Parsed
    once per loaded dataset while the files are unchanged (their sizes and times are checked);
    every call returns new lists."""
    base = data.root / "splits_final" / SPLIT_KINDS[kind]
    if not base.is_dir():
        raise DataFormatError(f"{data.root}: no splits_final/{SPLIT_KINDS[kind]} (write them with `tog data split`)")
    stamp = tuple((str(p), p.stat().st_mtime_ns, p.stat().st_size) for p in sorted(base.glob("*/*_split.txt")))
    folds = data.memo(("splits", kind, stage1_negatives, stamp), lambda: _read_splits(data, base, kind, stage1_negatives))
    return [{name: list(samples) for name, samples in split.items()} for split in folds]


def folds_of(data: TaskGraspData, kind: str, seed: int = 0, stage1_negatives: bool = True) -> list[dict[str, list[Sample]]]:
    """The folds a run of ``kind`` uses: with ``seed`` 0 the dataset's written splits (made with seed
    0 where it has none, e.g. ``grasp``), with another seed the categories' folds drawn anew."""
    if seed == 0:
        try:
            return read_splits(data, kind, stage1_negatives)
        except DataFormatError:  # none written (or unreadable): seed 0's, as write_splits makes them
            pass
    folds = data.memo(("made splits", kind, seed, stage1_negatives),
                      lambda: make_splits(data, kind, 4, seed=seed, stage1_negatives=stage1_negatives))
    return [{name: list(samples) for name, samples in split.items()} for split in folds]


def _read_splits(data: TaskGraspData, base, kind: str, stage1_negatives: bool) -> list[dict[str, list[Sample]]]:
    tasks = set(data.tasks)
    out = []
    for fold_dir in sorted((p for p in base.iterdir() if p.name.isdigit()), key=lambda p: int(p.name)):
        split: dict[str, list[Sample]] = {}
        table: dict[str, str] = {}
        for name in SPLITS:
            path = fold_dir / f"{name}_split.txt"
            if not path.is_file():
                raise DataFormatError(f"missing {path}")
            samples = []
            for n, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if raw.strip():
                    obj, gid, task, lab = parse_stage2_line(raw, f"{path}:{n}", tasks)
                    if obj not in data.synsets:
                        raise DataFormatError(f"{path}:{n}: object {obj} is not in misc.pkl")
                    s = Sample(obj, gid, task, int(lab == 1))
                    samples.append(s)
                    table[category(s, kind, data)] = name
            split[name] = samples
        if stage1_negatives:
            _add_stage1_negatives(split, table, data, kind)
        out.append(split)
    if not out:
        raise DataFormatError(f"{base}: no fold folders")
    return out
