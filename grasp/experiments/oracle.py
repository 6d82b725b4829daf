"""The part oracle: how far would GCNGrasp get if it saw which part every point belongs to?

Every model of the default study, the task-blind geometry probe too, ranks a held-out object's
grasps at about 0.82 within-task, against a label ceiling of 0.90 (:mod:`grasp.experiments.ceiling`).
Is the gap in perception (telling from the points which part a grasp holds) or elsewhere (the
learning, the labels, the knowledge about a task)? The oracle trains the same model as a study
(the run configuration's preset, seeds, budget and early stopping, the same splits) with the
procedural generator's part role of every input point as more input channels: one-hot over
:data:`grasp.objects.parts.ROLES` for the local crop's and the global context's points, zero for
the 7 gripper points. The labels' part rule (:mod:`grasp.data.rules`) is what the hand holds of
each role, so with these channels part perception is solved and what is left is the rest.

The released TaskGrasp has no part labels: this is a diagnostic of the procedural data, not a
model. It needs a gripper-frame encoding with a context frame (the ``fast`` preset).

    python -m grasp.experiments.oracle [--data DIR] [--split instance] [--folds 0,1,2,3]
                                       [--split-seed N] [--seed N] [--out DIR] [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

from grasp.data.taskgrasp import TaskGraspData
from grasp.experiments.errors import RunError
from grasp.experiments.samples import GraspItem, Inputs, augmentation_seeds
from grasp.objects.parts import ROLES

MATCH_TOLERANCE = 1e-4  # metres: an encoded point maps back onto a cloud point at least this closely


def point_roles(data: TaskGraspData, obj: str) -> np.ndarray:
    """``(N, len(ROLES)) float32``: the one-hot part role of every point of ``obj``'s cloud, from the
    procedural side information (``synthetic/<object>/point_parts.npy`` and ``parts.json``);
    :class:`RunError` for a dataset without it."""
    side = data.root.parent / "synthetic" / obj
    try:
        roles = json.loads((side / "parts.json").read_text(encoding="utf-8"))["part_roles"]
        labels = np.load(side / "point_parts.npy", allow_pickle=False).astype(np.int64)
    except (OSError, ValueError, KeyError) as exc:
        raise RunError(f"{side}: no readable part labels ({exc}); the part oracle needs the procedural "
                       "dataset's side information") from None
    n = len(data.cloud(obj))
    if labels.shape != (n,) or labels.min(initial=0) < 0 or labels.max(initial=0) >= len(roles):
        raise RunError(f"{side}: point_parts.npy does not label the {n} points of the cloud by its {len(roles)} parts")
    unknown = sorted(set(roles) - set(ROLES))
    if unknown:
        raise RunError(f"{side}: unknown part roles {', '.join(unknown)}")
    table = np.array([[float(r == q) for q in ROLES] for r in roles], dtype=np.float32)  # (parts, R)
    return table[labels]


class PartInputs(Inputs):
    """:class:`Inputs` with each point's part role as ``len(ROLES)`` more channels, after xyz:
    ``(1, n, 3 + R + 2)`` per item (then the per-grasp features, as for :class:`Inputs`). The
    encoding and augmentation are the parent's, value for value; the roles follow each point
    (a context point replaced by the dropout takes the role of the point it copies)."""

    point_channels = len(ROLES)

    def __init__(self, data: TaskGraspData, model, n_points: int | None = None):
        super().__init__(data, model, n_points)
        if self.enc_cfg.frame != "gripper" or self.enc_cfg.context == "gripper":
            raise RunError("the part oracle needs a gripper-frame encoding with a context frame (the fast preset)")
        self._roles: dict[str, tuple] = {}  # obj -> (KD-tree of the cloud, (N, R) roles)

    def _lookup(self, obj: str):
        if obj not in self._roles:
            from scipy.spatial import cKDTree

            self._roles[obj] = (cKDTree(self.cloud(obj).double().numpy()), point_roles(self.data, obj))
        return self._roles[obj]

    def item_roles(self, item: GraspItem, points: torch.Tensor) -> torch.Tensor:
        """The roles of one item's unaugmented encoded points: each crop / context point mapped back
        to the object's frame and found in its cloud.

        Shapes:
            points: (n, 5) -> (n, R)
        """
        tree, roles = self._lookup(item.obj)
        pose = torch.as_tensor(self.grasp(item.obj, item.grasp_id), dtype=torch.float32)
        mean, axes = self.frame(item.obj)
        xyz, kind = points[:, :3].double() * self.enc_cfg.frame_scale, points[:, -1]  # metres
        back = torch.where((kind == 1).unsqueeze(-1), xyz @ pose[:3, :3].double().T + pose[:3, 3].double(),
                           xyz @ axes.double().T + mean.double())  # (n, 3) in the cloud's frame
        dist, idx = tree.query(back.numpy())
        out = torch.from_numpy(roles[idx])  # (n, R)
        real = (kind != 2).numpy()
        if real.any() and float(dist[real].max()) > MATCH_TOLERANCE:
            raise RunError(f"{item.obj} grasp {item.grasp_id}: an encoded point is {float(dist[real].max()):.2e} m "
                           "from every cloud point")
        out[kind == 2] = 0.0  # the gripper's own points hold no part
        return out

    def _encode_batch(self, items: list[GraspItem], seeds: list[int], aug) -> list[torch.Tensor]:
        from grasp.model.inputs import augment_gripper_batch

        plain = torch.cat(super()._encode_batch(items, seeds, None))  # (B, n, 5) the parent's, unaugmented
        roles = torch.stack([self.item_roles(it, p) for it, p in zip(items, plain)])  # (B, n, R)
        pts = plain
        if aug is not None:
            pts = augment_gripper_batch(plain, aug, augmentation_seeds(seeds))  # as the parent augments
            glob = plain[..., -1] == 0  # (B, n) context points, the only ones the dropout replaces
            first = glob.float().argmax(dim=1)  # (B,)
            rows = torch.arange(len(items))
            copies = (pts[..., :3] == pts[rows, first, :3].unsqueeze(1)).all(dim=-1) & glob  # (B, n)
            roles = torch.where(copies.unsqueeze(-1), roles[rows, first].unsqueeze(1), roles)
        return list(torch.cat([pts[..., :3], roles, pts[..., 3:]], dim=-1).split(1))  # B x (1, n, 3 + R + 2)


def oracle_runs(data_dir: str | None, split: str, folds: list[int], out: Path, split_seed: int = 0, seed: int = 0,
                progress: bool = False, **run_fields) -> list[dict]:
    """Train and evaluate GCNGrasp (the default recipe) with :class:`PartInputs` on each fold, in
    ``out/fold<N>`` (resumable); per fold ``{"fold", "within_task", "same_grasp", "epochs", "ceiling":
    {...}}`` with the label ceiling of the same test set. ``data_dir``: None for the embedded dataset;
    ``run_fields``: other :class:`~grasp.experiments.config.RunConfig` fields (a test's short budget)."""
    from grasp.data import procedural
    from grasp.experiments.ceiling import ceilings
    from grasp.experiments.config import RunConfig
    from grasp.experiments.train import run

    data = procedural.ensure(data_dir, progress=False)
    truth = ceilings(data, split, sources=("truth",), split_seed=split_seed)
    rows = []
    for f in folds:
        cfg = RunConfig(model="gcngrasp", split=split, fold=f, data=data_dir, split_seed=split_seed, seed=seed,
                        **run_fields)
        doc = run(cfg, out / f"fold{f}", progress=progress, data=data, inputs_class=PartInputs)
        d = doc["discrimination"]
        rows.append({"fold": f, "within_task": d["within_task"]["auc"], "same_grasp": d["same_grasp"]["auc"],
                     "epochs": doc["train"]["epochs"], "ceiling": {k: truth[f]["truth"][k] for k in ("within_task", "same_grasp")}})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=None, help="a procedural dataset folder (default: the embedded one)")
    ap.add_argument("--split", default="instance", choices=("instance", "class", "task"))
    ap.add_argument("--folds", default="0,1,2,3", help="comma-separated fold numbers")
    ap.add_argument("--split-seed", type=int, default=0, help="fold assignment (0: the dataset's written splits)")
    ap.add_argument("--seed", type=int, default=0, help="training seed")
    ap.add_argument("--out", default="build/oracle", help="where the runs go (one folder per split, seeds and fold)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    try:
        folds = [int(x) for x in args.folds.split(",")]
    except ValueError:
        ap.error(f"--folds must be comma-separated integers, not {args.folds!r}")
    if args.split_seed < 0 or any(f < 0 for f in folds):
        ap.error("--split-seed and the folds must be >= 0")
    try:
        out = Path(args.out) / f"{args.split}-split{args.split_seed}-seed{args.seed}"
        rows = oracle_runs(args.data, args.split, folds, out, args.split_seed, args.seed, progress=not args.json)
    except (RunError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print("fold   oracle: within / same-grasp   label ceiling: within / same-grasp")
    for r in rows:
        print(f"{r['fold']:<6} {r['within_task']:.3f} / {r['same_grasp']:.3f}{'':<15}"
              f"{r['ceiling']['within_task']:.3f} / {r['ceiling']['same_grasp']:.3f}")
    mean = {k: float(np.nanmean([r[k] for r in rows])) for k in ("within_task", "same_grasp")}
    cm = {k: float(np.nanmean([r["ceiling"][k] for r in rows])) for k in ("within_task", "same_grasp")}
    print(f"{'mean':<6} {mean['within_task']:.3f} / {mean['same_grasp']:.3f}{'':<15}"
          f"{cm['within_task']:.3f} / {cm['same_grasp']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
