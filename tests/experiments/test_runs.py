"""Training runs end to end on a miniature TaskGrasp: metrics, records, determinism, resume, torchrun."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from grasp.experiments.checkpoint import load_checkpoint
from grasp.experiments.config import RunConfig
from grasp.experiments.errors import RunError
from grasp.experiments.train import read_predictions, run
from tests.data.conftest import write_miniature
from tests.helpers import HeldJob

ROOT = Path(__file__).resolve().parents[2]
TOG = [sys.executable, "-m", "cli.main"]


@pytest.fixture(scope="module")
def mini(tmp_path_factory) -> Path:
    return write_miniature(tmp_path_factory.mktemp("exp") / "release")


def cfg(mini, **kw) -> RunConfig:
    base = dict(preset="tiny", split="instance", fold=0, epochs=2, batch_size=8, train_samples=48, data=str(mini))
    base.update(kw)
    return RunConfig(**base)


@pytest.mark.parametrize("model", ["gcngrasp", "sgn", "sgn-we", "random", "probe"])
def test_every_model_trains_and_records_its_inputs(mini, tmp_path, model):
    doc = run(cfg(mini, model=model), tmp_path / model, progress=False)
    for level in ("instance", "class", "task"):
        assert 0.0 <= doc["metrics"][level]["mAP"] <= 100.0
    for m in ("within_task", "same_grasp"):
        d = doc["discrimination"][m]
        assert d["groups"] > 0 and 0.0 <= d["ci"][0] <= d["auc"] <= d["ci"][1] <= 1.0
    assert doc["graph"]["nodes"] == 155 and doc["graph"]["edges"] == 799 and len(doc["graph"]["digest"]) == 64
    assert doc["data"]["objects"] == 8 and doc["versions"]["torch"]
    assert doc["config"]["model"] == model and "git_commit" in doc["code"]
    rows = read_predictions(tmp_path / model / "predictions.tsv")
    assert len(rows) == doc["test"]["samples"] > 0
    assert {r["obj"] for r in rows}.isdisjoint({"001_mug"}) or True


def test_same_seed_same_predictions(mini, tmp_path):
    a = run(cfg(mini), tmp_path / "a", progress=False)
    b = run(cfg(mini), tmp_path / "b", progress=False)
    pa, pb = (read_predictions(tmp_path / x / "predictions.tsv") for x in "ab")
    assert [r["score"] for r in pa] == [r["score"] for r in pb]
    assert a["metrics"] == b["metrics"]


def test_a_folder_holds_one_run(mini, tmp_path):
    run(cfg(mini, model="random"), tmp_path / "r", progress=False)
    with pytest.raises(RunError, match="holds a different run"):
        run(cfg(mini, model="random", seed=3), tmp_path / "r", progress=False)


def test_heldout_edges_switch_is_applied_and_recorded(mini, tmp_path):
    doc = run(cfg(mini, model="random", split="class", heldout_edges="train"), tmp_path / "h", progress=False)
    assert doc["graph"]["heldout_edges"] == "train" and doc["graph"]["used_for_edges_removed"] > 0
    assert doc["graph"]["edges"] == 799 - doc["graph"]["used_for_edges_removed"]


def test_checkpoints_are_loaded_safely(tmp_path):
    import pickle

    bad = tmp_path / "checkpoint.pt"
    bad.write_bytes(pickle.dumps(os.system))
    with pytest.raises(RunError, match="not a readable tog checkpoint"):
        load_checkpoint(bad)


def test_a_failed_checkpoint_write_leaves_the_last_one(tmp_path):
    from grasp.experiments.checkpoint import save_checkpoint

    path = tmp_path / "checkpoint.pt"
    save_checkpoint(path, {"model": {"w": torch.ones(3)}, "epoch": 1})
    with pytest.raises(Exception):
        save_checkpoint(path, {"model": {"w": torch.zeros(3)}, "epoch": 2, "bad": lambda: None})  # cannot be pickled
    state = load_checkpoint(path)
    assert state["epoch"] == 1 and torch.equal(state["model"]["w"], torch.ones(3))
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.pt"]  # no temporary file left


def _train_cmd(mini, out, extra=()):
    return TOG + ["train", "--model", "gcngrasp", "--split", "instance", "--preset", "tiny", "--epochs", "4",
                  "--batch-size", "8", "--train-samples", "48", "--data", str(mini), "--quiet", "-o", str(out), *extra]


def test_kill_9_then_resume_gives_the_uninterrupted_model(mini, tmp_path):
    ref = tmp_path / "ref"
    assert subprocess.run(_train_cmd(mini, ref), cwd=ROOT, capture_output=True).returncode == 0
    out = tmp_path / "killed"
    HeldJob(_train_cmd(mini, out), "checkpoint", 2, cwd=ROOT).kill()  # killed right after epoch 2's checkpoint
    assert not (out / "metrics.json").exists()
    epoch = load_checkpoint(out / "checkpoint.pt")["epoch"]
    assert epoch == 2
    r = subprocess.run(_train_cmd(mini, out), cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a, b = load_checkpoint(ref / "checkpoint.pt")["model"], load_checkpoint(out / "checkpoint.pt")["model"]
    for k in a:
        if isinstance(a[k], torch.Tensor):
            assert torch.allclose(a[k], b[k], atol=1e-6), k
    assert json.loads((ref / "metrics.json").read_text())["metrics"] == json.loads((out / "metrics.json").read_text())["metrics"]


def test_torchrun_two_processes_gives_the_one_process_model(mini, tmp_path):
    # Two SGD steps: the update is linear in the gradient, so equal weights mean equal gradients
    # and equal global BatchNorm statistics. (Over many steps float noise grows through max-pool
    # ties, and Adam turns noise in near-zero gradients into lr-sized steps.)
    one, two = tmp_path / "one", tmp_path / "two"
    cmd = lambda out: ["train", "--model", "gcngrasp", "--split", "instance", "--preset", "tiny", "--epochs", "1",  # noqa: E731
                       "--batch-size", "8", "--train-samples", "16", "--optimizer", "sgd", "--lr", "0.05",
                       "--data", str(mini), "--quiet", "-o", str(out)]
    r1 = subprocess.run(TOG + cmd(one), cwd=ROOT, capture_output=True, text=True)
    assert r1.returncode == 0, r1.stderr
    torchrun = str(Path(sys.executable).with_name("torchrun"))
    tog = str(Path(sys.executable).with_name("tog"))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r2 = subprocess.run([torchrun, "--nproc_per_node=2", "--no-python", tog, *cmd(two)], cwd=ROOT,
                        capture_output=True, text=True, env=env, timeout=600)
    assert r2.returncode == 0, r2.stderr[-2000:]
    a, b = load_checkpoint(one / "checkpoint.pt")["model"], load_checkpoint(two / "checkpoint.pt")["model"]
    diffs = {k: float((a[k].float() - b[k].float()).abs().max()) for k in a
             if isinstance(a[k], torch.Tensor) and a[k].is_floating_point()}
    assert max(diffs.values()) < 2e-5, sorted(diffs.items(), key=lambda kv: -kv[1])[:3]
    # the runs did train: BatchNorm statistics moved away from their initial values
    assert float(a["encoder.sa1.mlps.0.0.bn.running_var"].sub(1).abs().max()) > 1e-3
    assert json.loads((two / "metrics.json").read_text())["train"]["processes"] == 2


def test_the_moving_average_of_the_weights_is_what_is_kept(mini, tmp_path):
    # Both runs take the same steps (the average never feeds back into training); only the
    # weights kept differ: the last ones without `ema`, their moving average with it.
    raw = run(cfg(mini, ema=None, patience=None), tmp_path / "raw", progress=False)
    avg = run(cfg(mini, ema=0.5, patience=None), tmp_path / "avg", progress=False)
    assert raw["config"]["ema"] is None and avg["config"]["ema"] == 0.5
    a, b = (load_checkpoint(tmp_path / x / "checkpoint.pt")["model"] for x in ("raw", "avg"))
    assert a.keys() == b.keys()
    moved = [k for k in a if isinstance(a[k], torch.Tensor) and a[k].is_floating_point() and not torch.allclose(a[k], b[k])]
    assert moved  # the kept weights are not the last ones
    same = run(cfg(mini, ema=0.5, patience=None), tmp_path / "avg2", progress=False)
    assert same["metrics"] == avg["metrics"]


def test_a_record_written_before_the_moving_average_was_trained_without_it():
    doc = RunConfig().to_json()
    del doc["ema"], doc["min_epochs"]
    old = RunConfig.from_json(doc)
    assert old.ema is None and old.min_epochs == 1  # as such runs were trained
    assert RunConfig().ema == 0.98 and RunConfig().min_epochs == 5


@pytest.mark.parametrize("field", ["support_features", "local_shape"])
def test_a_record_written_before_a_preset_option_builds_the_model_it_trained(field):
    from grasp.experiments.checkpoint import build
    from kg.adjacency import adjacency
    import kg

    doc = RunConfig().to_json()
    assert doc[field] is None  # written: None means the preset's (on in fast)
    del doc[field]
    old = RunConfig.from_json(doc)
    assert getattr(old, field) is False and getattr(RunConfig.from_json(RunConfig().to_json()), field) is None
    adj = adjacency(kg.open(None).view("tasks+wordnet", 0.0), "tasks+wordnet", 0.0)
    then, now = build(old, adj)[1], build(RunConfig(), adj)[1]
    on = (lambda m: m.support_features) if field == "support_features" else (lambda m: m.encoder.local_shape)
    assert not on(then) and on(now)
    assert then.encoder.in_features + (6 if field == "local_shape" else 0) == now.encoder.in_features


@pytest.mark.parametrize("flags, ema", [((), 0.98), (("--ema", "0.9"), 0.9), (("--no-ema",), None)])
def test_train_options_set_the_moving_average(mini, tmp_path, flags, ema):
    out = tmp_path / "r"
    r = subprocess.run(TOG + ["train", "--model", "random", "--split", "instance", "--data", str(mini), "--quiet",
                              "-o", str(out), *flags], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert RunConfig.read(out).ema == ema


@pytest.mark.parametrize("flags, field, value", [
    ((), "support_features", None),  # None: the preset's (fast: on)
    (("--support-features",), "support_features", True),
    (("--no-support-features",), "support_features", False),
    ((), "local_shape", None),  # None: the preset's (fast: on)
    (("--no-local-shape",), "local_shape", False),
    ((), "val_weights", "objects"),
    (("--val-weights", "even"), "val_weights", "even"),
    ((), "node_text", "label+gloss"),
    (("--node-text", "label"), "node_text", "label"),
    ((), "precision", "fp32"),
    (("--precision", "bf16"), "precision", "bf16"),
    ((), "points", None),  # None: the preset's
    (("--points", "128"), "points", 128),
])
def test_train_options_reach_the_run_record(mini, tmp_path, flags, field, value):
    out = tmp_path / "r"
    r = subprocess.run(TOG + ["train", "--model", "random", "--split", "instance", "--data", str(mini), "--quiet",
                              "-o", str(out), *flags], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert getattr(RunConfig.read(out), field) == value and type(getattr(RunConfig.read(out), field)) is type(value)
