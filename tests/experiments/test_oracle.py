"""The part oracle (grasp.experiments.oracle): the parent's inputs with each point's true part role."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from grasp.data import procedural, splits, taskgrasp
from grasp.experiments import oracle
from grasp.experiments.config import RunConfig
from grasp.experiments.errors import RunError
from grasp.experiments.samples import Inputs, group_items
from grasp.experiments.train import build, build_graph, run
from grasp.objects.parts import ROLES
from tests.data.conftest import write_miniature


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    return procedural.make(tmp_path_factory.mktemp("oracle") / "ds", preset="tiny", seed=0, progress=False)


@pytest.fixture(scope="module")
def setup(tiny):
    data = taskgrasp.load(tiny)
    cfg = RunConfig(split="instance", fold=0, data=str(tiny))  # the fast preset
    fold = splits.read_splits(data, "instance")[0]
    adj = build_graph(cfg, data, fold)[0]
    plain, _ = build(cfg, adj)
    model, mcfg = build(cfg, adj, point_channels=oracle.PartInputs.point_channels)
    assert mcfg.encoder.in_features == plain.cfg.encoder.in_features + len(ROLES)
    return data, plain, model, group_items(fold["train"])[:16]


@pytest.mark.parametrize("augment", [False, True])
def test_the_parents_inputs_with_each_points_part_role(setup, augment):
    data, plain, model, items = setup
    seeds = [7 + i for i in range(len(items))]
    base = Inputs(data, plain).batch(items, seeds, augment)[0]  # (B, n, 3 + 2 + F)
    pts = oracle.PartInputs(data, model).batch(items, seeds, augment)[0]  # (B, n, 3 + R + 2 + F)
    R = len(ROLES)
    assert pts.shape[-1] == model.in_channels == base.shape[-1] + R
    assert torch.equal(pts[..., :3], base[..., :3]) and torch.equal(pts[..., 3 + R:], base[..., 3:])
    k = 2 + R + plain.cfg.encoder.in_features  # the kind flag (then the per-grasp features)
    roles, kind = pts[..., 3:3 + R], pts[..., k]
    assert torch.equal(roles[kind == 2], torch.zeros_like(roles[kind == 2]))  # the gripper's points
    assert torch.equal(roles[kind != 2].sum(-1), torch.ones((kind != 2).sum().item()))  # one role each
    if augment:
        return
    scale = model.cfg.encoder.frame_scale
    for it, p, r in zip(items, pts, roles):  # forwards: every cloud point into the grasp's frame
        cloud = torch.as_tensor(data.cloud(it.obj)[:, :3], dtype=torch.float64)
        pose = torch.as_tensor(data.grasp(it.obj, it.grasp_id))
        local = (cloud - pose[:3, 3]) @ pose[:3, :3]  # (N, 3) metres
        truth = torch.from_numpy(oracle.point_roles(data, it.obj))
        in_crop = p[:, k] == 1
        crop = p[in_crop, :3].double() * scale
        assert len(crop) == model.cfg.encoder.local_points
        nearest = torch.cdist(crop, local).argmin(dim=1)
        assert torch.allclose(local[nearest], crop, atol=1e-5)
        assert torch.equal(r[in_crop], truth[nearest])


def test_point_roles_follow_the_generators_part_labels(tiny):
    data = taskgrasp.load(tiny)
    obj = data.objects[0]
    side = json.loads((tiny / "synthetic" / obj / "parts.json").read_text())
    labels = np.load(tiny / "synthetic" / obj / "point_parts.npy")
    r = oracle.point_roles(data, obj)
    assert r.shape == (len(data.cloud(obj)), len(ROLES))
    for part, role in enumerate(side["part_roles"]):
        assert (r[labels == part, ROLES.index(role)] == 1).all()


def test_an_oracle_run_is_recorded_and_kept_apart(tiny, tmp_path):
    short = dict(epochs=1, batch_size=8, train_samples=24, patience=None, val_grasps=20)
    rows = oracle.oracle_runs(str(tiny), "instance", [0], tmp_path / "o", **short)
    assert rows[0]["fold"] == 0 and 0.0 <= rows[0]["within_task"] <= 1.0 and rows[0]["epochs"] == 1
    assert 0.5 <= rows[0]["ceiling"]["within_task"] <= 1.0
    doc = json.loads((tmp_path / "o" / "fold0" / "metrics.json").read_text())
    assert doc["inputs"] == "grasp.experiments.oracle.PartInputs"
    from grasp.model.config import preset

    assert doc["model_config"]["encoder"]["in_features"] == preset("fast").encoder.in_features + len(ROLES)
    again = oracle.oracle_runs(str(tiny), "instance", [0], tmp_path / "o", **short)  # kept, not retrained
    assert again == rows
    assert (tmp_path / "o" / "fold0" / "inputs.txt").read_text().strip() == doc["inputs"]
    cfg = RunConfig(model="gcngrasp", split="instance", fold=0, data=str(tiny), **short)
    with pytest.raises(RunError, match="other inputs"):  # the same configuration, the default inputs
        run(cfg, tmp_path / "o" / "fold0", progress=False)
    (tmp_path / "o" / "fold0" / "metrics.json").unlink()  # as if killed mid-run: refused all the same
    with pytest.raises(RunError, match="other inputs"):
        run(cfg, tmp_path / "o" / "fold0", progress=False)
    run(cfg, tmp_path / "plain", progress=False)  # a default run's folder, then the oracle's inputs in it
    assert not (tmp_path / "plain" / "inputs.txt").exists()
    with pytest.raises(RunError, match="the default"):
        run(cfg, tmp_path / "plain", progress=False, inputs_class=oracle.PartInputs)


def test_the_oracle_needs_part_labels(tmp_path, capsys):
    bare = write_miniature(tmp_path / "release")  # the released format: no side information
    assert oracle.main(["--data", str(bare), "--out", str(tmp_path / "o"), "--folds", "0"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "side information" in err[0]
    with pytest.raises(SystemExit):
        oracle.main(["--folds", "zero"])
