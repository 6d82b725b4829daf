"""Model inputs for labelled samples: one encoded cloud + gripper per grasp, judged for all its tasks.

A training or test *item* is one annotated grasp of one object with every task it is labelled
for: its shape embedding does not depend on the task, so the encoder runs once per item and the
graph and evaluator once per (item, task) pair.

Every random choice of an item (cloud resampling, rotation, jitter, dropout) comes from a
generator seeded by ``(run seed, epoch, item index)``, so an item looks the same whichever
process of a distributed run draws it, and a resumed run redraws exactly what it would have.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from grasp.data.taskgrasp import Sample, TaskGraspData


@dataclass(frozen=True)
class GraspItem:
    obj: str
    grasp_id: int
    tasks: tuple[str, ...]
    labels: tuple[int, ...]


def group_items(samples: list[Sample]) -> list[GraspItem]:
    """Samples grouped by (object, grasp), in a deterministic order."""
    by: dict[tuple[str, int], list[Sample]] = {}
    for s in samples:
        by.setdefault((s.obj, s.grasp_id), []).append(s)
    out = []
    for (obj, gid), ss in sorted(by.items()):
        ss = sorted(ss, key=lambda s: s.task)
        out.append(GraspItem(obj, gid, tuple(s.task for s in ss), tuple(s.label for s in ss)))
    return out


def sample_seed(seed: int, epoch: int, index: int) -> int:
    return (seed * 1_000_003 + epoch * 7_919 + index) % (2**63 - 1)


class Inputs:
    """Encodes items of one dataset for one model (node indices resolved through the model)."""

    def __init__(self, data: TaskGraspData, model, n_points: int):
        self.data = data
        self.model = model
        self.n_points = n_points
        self._grasps: dict[str, dict[int, np.ndarray]] = {}

    def grasp(self, obj: str, gid: int) -> np.ndarray:
        if obj not in self._grasps:
            self._grasps[obj] = dict(zip(self.data.grasp_ids[obj], self.data.grasps(obj)))
        return self._grasps[obj][gid]

    def batch(self, items: list[GraspItem], seeds: list[int], augment: bool, tasks_per_grasp: int | None = None):
        """``points (G, n+7, 4)``, ``group (B,)``, ``task_idx (B,)``, ``class_idx (B,)``, ``labels (B,)``
        for G items holding B (item, task) pairs; ``tasks_per_grasp`` draws at most that many of
        an item's tasks (seeded like the rest of the item)."""
        from grasp.model.inputs import Augmentation, augment as aug_fn, encode

        if tasks_per_grasp is not None:
            items = [_subset(it, tasks_per_grasp, sd) for it, sd in zip(items, seeds)]
        pts = []
        for it, sd in zip(items, seeds):
            if not self.model.reads_points:  # scores ignore the shape (Random): skip the encoding
                pts.append(torch.zeros(1, 1, 4))
                continue
            p = encode(self.data.cloud(it.obj), self.grasp(it.obj, it.grasp_id), self.n_points, sd).points  # (1, n+7, 4)
            pts.append(aug_fn(p, Augmentation(), sd + 1) if augment else p)
        group = torch.tensor([g for g, it in enumerate(items) for _ in it.tasks], dtype=torch.long)
        tasks = [t for it in items for t in it.tasks]
        classes = [self.data.synsets[it.obj] for it in items for _ in it.tasks]
        t, c = self.model.node_indices(tasks, classes)
        labels = torch.tensor([lab for it in items for lab in it.labels], dtype=torch.float32)
        return torch.cat(pts), group, t, c, labels


def _subset(item: GraspItem, k: int, seed: int) -> GraspItem:
    if len(item.tasks) <= k:
        return item
    keep = sorted(np.random.default_rng(seed + 2).choice(len(item.tasks), size=k, replace=False))
    return GraspItem(item.obj, item.grasp_id, tuple(item.tasks[i] for i in keep), tuple(item.labels[i] for i in keep))


def epoch_order(n: int, seed: int, epoch: int, limit: int | None) -> np.ndarray:
    """Indices of the items of one epoch, shuffled; at most ``limit`` of them."""
    order = np.random.default_rng(sample_seed(seed, epoch, 0)).permutation(n)
    return order[:limit] if limit is not None and limit < n else order
