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


def augmentation_seeds(seeds: list[int]) -> list[int]:
    """The seeds of a batch's augmentation, from its encoding seeds (:meth:`Inputs._encode_batch`)."""
    return [sd + 1 for sd in seeds]


class Inputs:
    """Encodes items of one dataset for one model (node indices resolved through the model)."""

    point_channels = 0  # per-point channels a subclass adds to the encoder's (grasp.experiments.oracle)

    def __init__(self, data: TaskGraspData, model, n_points: int | None = None):
        self.data = data
        self.model = model
        self.enc_cfg = model.cfg.encoder
        if n_points is not None and n_points != self.enc_cfg.num_points:
            from dataclasses import replace

            self.enc_cfg = replace(self.enc_cfg, num_points=n_points)
        self.n_points = self.enc_cfg.num_points
        self._clouds: dict[str, torch.Tensor] = {}  # obj -> (N, 3) float32
        self._crops: dict[tuple[str, int], torch.Tensor] = {}  # gripper frame: (obj, grasp) -> (1, n_local, 3)
        self._pose: dict[tuple[str, int], torch.Tensor] = {}  # (obj, grasp) -> (1, F) probe features
        self._unaugmented: dict[tuple[str, int, int], torch.Tensor] = {}  # (obj, grasp, seed) -> (1, n, C) input

    def cloud(self, obj: str) -> torch.Tensor:
        """``(N, 3) float32`` xyz of an object's cloud (read once)."""
        if obj not in self._clouds:
            self._clouds[obj] = torch.from_numpy(np.ascontiguousarray(self.data.cloud(obj)[:, :3], dtype=np.float32))
        return self._clouds[obj]

    def frame(self, obj: str):
        """The frame ``(mean, axes)`` of the object's global context (:func:`grasp.model.inputs.context_frame`),
        computed once per loaded dataset; None for encodings without one."""
        if self.enc_cfg.frame != "gripper" or self.enc_cfg.context == "gripper":
            return None
        from grasp.model.inputs import context_frame

        ctx = self.enc_cfg.context
        return self.data.memo(("frame", obj, ctx), lambda: context_frame(self.cloud(obj), ctx))

    def crop(self, obj: str, gid: int):
        """``(1, n_local, 3)``: the deterministic local crop of a grasp (gripper-frame encodings),
        computed once per object for all its grasps; None for other encodings."""
        if self.enc_cfg.frame != "gripper" or not self.enc_cfg.local_points:
            return None
        if (obj, gid) not in self._crops:
            ids = self.data.grasp_ids[obj]
            k = self.enc_cfg.local_points

            def crops():  # gripper_crop's values, from its indices
                from grasp.model.inputs import crop_points

                return crop_points(self.cloud(obj), self._poses(obj), self._crop_index(obj))  # (G, k, 3)

            for i, c in zip(ids, self.data.memo(("crops", obj, k), crops)):
                self._crops[(obj, i)] = c.unsqueeze(0)
        return self._crops[(obj, gid)]

    def _poses(self, obj: str) -> torch.Tensor:
        """``(G, 4, 4) float32``: the poses of an object's grasps, in ``grasp_ids`` order."""
        return torch.as_tensor(np.stack([self.grasp(obj, i) for i in self.data.grasp_ids[obj]]), dtype=torch.float32)

    def _crop_index(self, obj: str) -> torch.Tensor:
        """``(G, k)``: which cloud points the crops of an object's grasps hold (:func:`gripper_crop_index`)."""
        from grasp.model.inputs import gripper_crop_index

        k = self.enc_cfg.local_points
        return self.data.memo(("crop_index", obj, k), lambda: gripper_crop_index(self.cloud(obj), self._poses(obj), k))

    def local_shape(self, obj: str) -> torch.Tensor:
        """``(N, F) float32``: the local shape descriptors of an object's points
        (:func:`grasp.model.local_shape.local_shape`), computed once per loaded dataset."""
        from grasp.model.local_shape import local_shape

        return self.data.memo(("local_shape", obj), lambda: local_shape(self.cloud(obj)))

    def crop_shape(self, obj: str, gid: int) -> torch.Tensor:
        """``(1, k, F)``: the descriptors of the points of a grasp's crop."""
        row = self.data.grasp_ids[obj].index(gid)
        return self.local_shape(obj)[self._crop_index(obj)[row]].unsqueeze(0)

    def grasp_features(self, obj: str, gid: int) -> torch.Tensor:
        """``(1, F) float32``: the per-grasp features of a grasp (models with ``pose_features`` or
        ``support_features``: :func:`grasp.model.base.grasp_features`; the dataset's clouds are z-up)."""
        if (obj, gid) not in self._pose:
            from grasp.model.base import grasp_features

            ids = self.data.grasp_ids[obj]
            f = grasp_features(self.model.cfg, self.data.cloud(obj), np.stack([self.grasp(obj, i) for i in ids]))
            for i, row in zip(ids, f):
                self._pose[(obj, i)] = row.unsqueeze(0)
        return self._pose[(obj, gid)]

    def grasp(self, obj: str, gid: int) -> np.ndarray:
        return self.data.grasp(obj, gid)  # read once by the dataset

    def batch(self, items: list[GraspItem], seeds: list[int], augment: bool, tasks_per_grasp: int | None = None):
        """``points (G, n+7, 4)``, ``group (B,)``, ``task_idx (B,)``, ``class_idx (B,)``, ``labels (B,)``
        for G items holding B (item, task) pairs; ``tasks_per_grasp`` draws at most that many of
        an item's tasks (seeded like the rest of the item)."""
        from grasp.model.pointnet2 import _threads

        if tasks_per_grasp is not None:
            items = [_subset(it, tasks_per_grasp, sd) for it, sd in zip(items, seeds)]
        with _threads(1):  # hundreds of tiny ops: 2 threads on a shared 2-core machine are 5-50x slower
            pts = self._encode(items, seeds, augment) if augment else self._fixed_inputs(items, seeds)
        group = torch.tensor([g for g, it in enumerate(items) for _ in it.tasks], dtype=torch.long)
        tasks = [t for it in items for t in it.tasks]
        classes = [self.data.synsets[it.obj] for it in items for _ in it.tasks]
        t, c = self.model.node_indices(tasks, classes)
        labels = torch.tensor([lab for it in items for lab in it.labels], dtype=torch.float32)
        return torch.cat(pts), group, t, c, labels

    def _fixed_inputs(self, items: list[GraspItem], seeds: list[int]) -> list[torch.Tensor]:
        """:meth:`_encode` without augmentation, each (object, grasp, seed) encoded once: validation
        encodes the same grasps with the same seed after every epoch."""
        keys = [(it.obj, it.grasp_id, sd) for it, sd in zip(items, seeds)]
        todo = {k: it for k, it in zip(keys, items) if k not in self._unaugmented}  # new keys, once each
        self._unaugmented.update(zip(todo, self._encode(list(todo.values()), [k[2] for k in todo], False)))
        return [self._unaugmented[k] for k in keys]

    def _encode(self, items: list[GraspItem], seeds: list[int], augment: bool) -> list[torch.Tensor]:
        """One ``(1, n, C)`` input per item (the model's encoding and augmentation); with
        ``pose_features`` / ``support_features`` those ride along as extra channels of every point
        row (see :meth:`grasp.model.base.GraspModel.shape`)."""
        from grasp.model.base import append_features, extra_features
        from grasp.model.inputs import AUGMENTATIONS

        if not self.model.reads_points:  # scores ignore the shape (Random): skip the encoding
            return [torch.zeros(1, 1, 4) for _ in items]
        pts = self._encode_batch(items, seeds, AUGMENTATIONS[self.model.cfg.augment] if augment else None) \
            if items else []
        if extra_features(self.model.cfg):  # after the augmentation: per-grasp features are not points
            pts = [append_features(p, self.grasp_features(it.obj, it.grasp_id)) for p, it in zip(pts, items)]  # (1, n, C + F)
        return pts

    def _encode_batch(self, items: list[GraspItem], seeds: list[int], aug) -> list[torch.Tensor]:
        """The encoding (and, with ``aug``, augmentation) of a batch in one pass
        (:func:`grasp.model.inputs.encode_gripper_batch` / ``encode_batch`` and their augmentations),
        whose rows equal the item-by-item functions' (``encode_for``, ``augment_for``) byte for byte."""
        from grasp.model import inputs as I

        e = self.enc_cfg
        poses = torch.as_tensor(np.stack([self.grasp(it.obj, it.grasp_id) for it in items]), dtype=torch.float32)
        clouds = [self.cloud(it.obj) for it in items]  # checked once by TaskGraspData.cloud
        aug_seeds = augmentation_seeds(seeds)
        if e.frame == "gripper":
            crops = torch.cat([self.crop(it.obj, it.grasp_id) for it in items]) if e.local_points else None
            frames = [self.frame(it.obj) for it in items] if e.context != "gripper" else None
            shapes = [self.local_shape(it.obj) for it in items] if e.local_shape else None
            crop_shapes = torch.cat([self.crop_shape(it.obj, it.grasp_id) for it in items]) \
                if e.local_shape and e.local_points else None
            pts = I.encode_gripper_batch(clouds, poses, seeds, e.num_points, e.local_points, e.frame_scale, crops,
                                         frames, shapes, crop_shapes)  # (B, n, 5 [+ F])
            pts = pts if aug is None else I.augment_gripper_batch(pts, aug, aug_seeds)
        else:
            pts = I.encode_batch(clouds, poses, seeds, e.num_points)  # (B, n + 7, 4)
            pts = pts if aug is None else I.augment_batch(pts, aug, aug_seeds)
        return list(pts.split(1))


def _subset(item: GraspItem, k: int, seed: int) -> GraspItem:
    if len(item.tasks) <= k:
        return item
    keep = sorted(np.random.default_rng(seed + 2).choice(len(item.tasks), size=k, replace=False))
    return GraspItem(item.obj, item.grasp_id, tuple(item.tasks[i] for i in keep), tuple(item.labels[i] for i in keep))


def epoch_order(n: int, seed: int, epoch: int, limit: int | None) -> np.ndarray:
    """Indices of the items of one epoch, shuffled; at most ``limit`` of them."""
    order = np.random.default_rng(sample_seed(seed, epoch, 0)).permutation(n)
    return order[:limit] if limit is not None and limit < n else order
