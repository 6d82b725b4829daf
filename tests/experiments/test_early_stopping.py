"""Early stopping on validation AUC: the curve is recorded, the best epoch's model is kept, a
killed run resumes to the same result; the discrimination metrics reach `tog eval`."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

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
    return write_miniature(tmp_path_factory.mktemp("stop") / "release")


def cfg(mini, **kw) -> RunConfig:
    base = dict(model="gcngrasp", preset="fast", split="instance", fold=0, epochs=5, batch_size=8,
                train_samples=48, data=str(mini), patience=2, min_epochs=1, lr=3e-3)
    base.update(kw)
    return RunConfig(**base)


def test_the_best_epoch_is_kept_and_the_curve_recorded(mini, tmp_path):
    doc = run(cfg(mini), tmp_path / "a", progress=False)
    curve = doc["train"]["curve"]
    assert [p["epoch"] for p in curve] == list(range(1, doc["train"]["epochs"] + 1))
    assert all({"train_loss", "within_task", "same_grasp", "score"} <= set(p) for p in curve)
    best = max(curve, key=lambda p: (p["score"], -p["epoch"]))
    assert doc["train"]["best_epoch"] == best["epoch"]
    stopped_early = doc["train"]["epochs"] < 5
    assert stopped_early == (doc["train"]["epochs"] - best["epoch"] >= 2)
    # the kept model is the best epoch's: a run capped at that epoch without early stopping scores the same
    capped = run(cfg(mini, epochs=best["epoch"], patience=None), tmp_path / "b", progress=False)
    pa, pb = (read_predictions(tmp_path / x / "predictions.tsv") for x in "ab")
    assert [r["score"] for r in pa] == [r["score"] for r in pb]
    assert capped["train"]["curve"] == [] and capped["train"]["best_epoch"] is None
    state = load_checkpoint(tmp_path / "a" / "checkpoint.pt")
    assert state["best"]["epoch"] == best["epoch"] and state["curve"] == curve
    for k, v in state["best"]["model"].items():  # the checkpoint's model (what `tog infer` loads) is the kept one
        if isinstance(v, torch.Tensor):
            assert torch.equal(v, state["model"][k]), k


def test_early_stopping_waits_for_min_epochs(mini, tmp_path):
    eager = run(cfg(mini, patience=1), tmp_path / "eager", progress=False)["train"]
    patient = run(cfg(mini, patience=1, min_epochs=4), tmp_path / "patient", progress=False)["train"]
    assert patient["curve"][:len(eager["curve"])] == eager["curve"]  # the same training up to where it stopped
    assert patient["epochs"] >= 4
    first_stop = next(p["epoch"] for p in eager["curve"]
                      if p["epoch"] - max(eager["curve"][:p["epoch"]], key=lambda q: (q["score"], -q["epoch"]))["epoch"] >= 1)
    assert eager["epochs"] == first_stop


def test_the_validation_score_weighs_each_auc_by_its_objects():
    from grasp.experiments.train import val_score

    d = {"within_task": {"auc": 0.8, "objects": 30}, "same_grasp": {"auc": 0.2, "objects": 10}}
    assert val_score(d, "objects") == pytest.approx((0.8 * 30 + 0.2 * 10) / 40)
    assert val_score(d, "even") == pytest.approx(0.5)
    lacking = {"within_task": {"auc": 0.7, "objects": 12}, "same_grasp": {"auc": float("nan"), "objects": 0}}
    assert val_score(lacking, "objects") == pytest.approx(0.7) and val_score(lacking, "even") == pytest.approx(0.7)  # no same-grasp groups
    none = {m: {"auc": float("nan"), "objects": 0} for m in ("within_task", "same_grasp")}
    assert val_score(none) != val_score(none)  # NaN


def test_the_curve_follows_the_weighted_score(mini, tmp_path):
    from grasp.experiments.train import val_score

    for w in ("objects", "even"):
        doc = run(cfg(mini, val_weights=w, epochs=2, patience=5), tmp_path / w, progress=False)
        for p in doc["train"]["curve"]:
            assert p["score"] == pytest.approx(val_score({"within_task": {"auc": p["within_task"], "objects": p["objects"][0]},
                                                           "same_grasp": {"auc": p["same_grasp"], "objects": p["objects"][1]}}, w))


def test_a_record_written_before_the_glosses_embedded_the_labels_alone(mini):
    from grasp.experiments.checkpoint import build
    from kg.adjacency import adjacency
    import kg

    doc = RunConfig().to_json()
    assert doc["node_text"] == "label+gloss"
    del doc["node_text"]
    old = RunConfig.from_json(doc)
    assert old.node_text == "label"
    adj = adjacency(kg.open(None).view("tasks+wordnet", 0.0), "tasks+wordnet", 0.0)
    a, b = build(old, adj)[0], build(RunConfig(), adj)[0]
    i, j = adj.index("fork.n.01"), adj.index("fork.n.04")
    assert torch.equal(a.nodes.table[i], a.nodes.table[j]) and not torch.equal(b.nodes.table[i], b.nodes.table[j])
    with pytest.raises(RunError, match="node_text must be one of label[+]gloss, label"):
        RunConfig(node_text="gloss").validate()


def test_a_record_written_before_the_weighted_score_was_stopped_on_the_plain_mean():
    doc = RunConfig().to_json()
    assert doc["val_weights"] == "objects"
    del doc["val_weights"]
    assert RunConfig.from_json(doc).val_weights == "even"


def test_patience_is_validated():
    with pytest.raises(RunError, match="patience must be >= 1"):
        RunConfig(patience=0).validate()
    with pytest.raises(RunError, match="min_epochs must be >= 1"):
        RunConfig(min_epochs=0).validate()
    with pytest.raises(RunError, match="val_weights must be one of objects, even"):
        RunConfig(val_weights="groups").validate()
    with pytest.raises(RunError, match="augmentation must be one of paper, mild, none"):
        RunConfig(augment="heavy").validate()


def _cmd(mini, out):
    return TOG + ["train", "--model", "gcngrasp", "--split", "instance", "--preset", "fast", "--epochs", "4",
                  "--patience", "3", "--min-epochs", "1", "--batch-size", "8", "--train-samples", "48", "--data", str(mini), "--quiet",
                  "-o", str(out)]


def test_kill_9_with_early_stopping_resumes_to_the_same_model(mini, tmp_path):
    ref = tmp_path / "ref"
    assert subprocess.run(_cmd(mini, ref), cwd=ROOT, capture_output=True).returncode == 0
    out = tmp_path / "killed"
    HeldJob(_cmd(mini, out), "checkpoint", 2, cwd=ROOT).kill()
    assert load_checkpoint(out / "checkpoint.pt")["epoch"] == 2 and not (out / "metrics.json").exists()
    r = subprocess.run(_cmd(mini, out), cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a, b = (json.loads((d / "metrics.json").read_text()) for d in (ref, out))
    assert a["train"]["curve"] == b["train"]["curve"] and a["metrics"] == b["metrics"]
    assert a["discrimination"] == b["discrimination"]
    sa, sb = (load_checkpoint(d / "checkpoint.pt")["best"]["model"] for d in (ref, out))
    for k in sa:
        if isinstance(sa[k], torch.Tensor):
            assert torch.allclose(sa[k], sb[k], atol=1e-6), k


def test_eval_prints_and_emits_the_discrimination_metrics(mini, tmp_path):
    out = tmp_path / "p"
    assert subprocess.run(TOG + ["train", "--model", "probe", "--split", "instance", "--data", str(mini), "--quiet",
                                 "-o", str(out)], cwd=ROOT, capture_output=True).returncode == 0
    r = subprocess.run(TOG + ["eval", str(out), "--json"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["config"]["model"] == "probe"
    assert set(doc["discrimination"]) == {"within_task", "same_grasp"}
    assert all(len(v["ci"]) == 2 and v["groups"] > 0 for v in doc["discrimination"].values())
    text = subprocess.run(TOG + ["eval", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert text.returncode == 0 and "within-task" in text.stdout and "same-grasp" in text.stdout
