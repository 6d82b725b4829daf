"""Deep ensembles (``RunConfig.members``): members are the single runs of their seeds, the
ensemble scores with the mean of their logits, resumes, and loads for inference."""
from __future__ import annotations

import json
import math
import subprocess

import pytest
import torch

from grasp.experiments.checkpoint import load_checkpoint
from grasp.experiments.config import RunConfig
from grasp.experiments.errors import RunError
from grasp.experiments.train import read_predictions, run
from tests.experiments.test_runs import TOG, ROOT, cfg, mini  # noqa: F401  (mini: the miniature data fixture)
from tests.helpers import HeldJob


def _logit(p: float) -> float:
    return math.log(p / (1 - p))


def test_members_are_the_single_runs_and_the_score_is_their_mean_logit(mini, tmp_path):
    ens = run(cfg(mini, members=2, seed=3), tmp_path / "ens", progress=False)
    singles = [run(cfg(mini, seed=s), tmp_path / f"s{s}", progress=False) for s in (3, 4)]
    for k, single in enumerate(singles):  # member k is the run of seed + k, byte for byte
        member = json.loads((tmp_path / "ens" / "members" / str(k) / "metrics.json").read_text())
        assert member["metrics"] == single["metrics"] and member["config"]["seed"] == 3 + k
        assert ens["train"]["members"][k]["within_task"] == single["discrimination"]["within_task"]["auc"]
    rows = read_predictions(tmp_path / "ens" / "predictions.tsv")
    a, b = (read_predictions(tmp_path / f"s{s}" / "predictions.tsv") for s in (3, 4))
    assert [(r["obj"], r["grasp"], r["task"]) for r in rows] == [(r["obj"], r["grasp"], r["task"]) for r in a]
    for r, x, y in zip(rows, a, b):  # predictions.tsv rounds to 6 decimals
        want = 1 / (1 + math.exp(-(_logit(x["score"]) + _logit(y["score"])) / 2))
        assert abs(r["score"] - want) < 2e-5
    assert ens["train"]["epochs"] == sum(m["epochs"] for m in ens["train"]["members"])
    assert RunConfig.read(tmp_path / "ens").members == 2 and "__x2__" in RunConfig.read(tmp_path / "ens").name
    assert "members" not in RunConfig().to_json()  # single runs keep their records and names


def test_an_ensemble_killed_after_its_first_member_resumes_to_the_same_result(mini, tmp_path):
    cmd = lambda out: TOG + ["train", "--model", "gcngrasp", "--split", "instance", "--preset", "tiny", "--epochs", "2",  # noqa: E731
                             "--batch-size", "8", "--train-samples", "48", "--members", "2", "--data", str(mini),
                             "--quiet", "-o", str(out)]
    ref = tmp_path / "ref"
    r = subprocess.run(cmd(ref), cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "member seed 0" in r.stdout and "member seed 1" in r.stdout
    out = tmp_path / "cut"
    HeldJob(cmd(out), "member", 1, cwd=ROOT).kill()  # killed right after member 0 finished
    assert (out / "members" / "0" / "metrics.json").is_file() and not (out / "members" / "1" / "metrics.json").exists()
    first = (out / "members" / "0" / "metrics.json").stat().st_mtime_ns
    r = subprocess.run(cmd(out), cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "members" / "0" / "metrics.json").stat().st_mtime_ns == first  # not trained again
    assert read_predictions(out / "predictions.tsv") == read_predictions(ref / "predictions.tsv")
    a, b = (json.loads((x / "metrics.json").read_text()) for x in (ref, out))
    assert a["metrics"] == b["metrics"] and a["discrimination"] == b["discrimination"]


def test_an_ensemble_checkpoint_loads_for_inference(mini, tmp_path):
    import numpy as np

    from grasp.infer import load_model
    from grasp.model.ensemble import Ensemble

    run(cfg(mini, members=2), tmp_path / "ens", progress=False)
    model, rc, _, _ = load_model(tmp_path / "ens")
    assert isinstance(model, Ensemble) and len(model.members) == 2 and rc.members == 2 and model.kind == "gcngrasp"
    one, _, _, _ = load_model(tmp_path / "ens" / "members" / "1")
    state = load_checkpoint(tmp_path / "ens" / "members" / "1" / "checkpoint.pt")["model"]
    for k, v in model.members[1].state_dict().items():
        if isinstance(v, torch.Tensor):
            assert torch.equal(v, state[k]), k
    rng = np.random.default_rng(0)
    cloud = rng.normal(size=(400, 3)) * [0.05, 0.03, 0.02]
    grasps = np.tile(np.eye(4), (5, 1, 1))
    grasps[:, :3, 3] = rng.normal(size=(5, 3)) * 0.02
    syn = next(n for n in model.node_names if n.endswith(".n.04") or n.endswith(".n.01"))
    both = model.score(cloud, grasps, "pour", syn)
    m0, m1 = (model.members[k].score(cloud, grasps, "pour", syn) for k in (0, 1))
    want = 1 / (1 + np.exp(-(np.log(m0 / (1 - m0)) + np.log(m1 / (1 - m1))) / 2))
    assert np.allclose(both, want, atol=1e-5) and not np.allclose(m0, m1)
    assert np.allclose(m1, one.score(cloud, grasps, "pour", syn))


@pytest.mark.parametrize("model", ["random", "probe"])
def test_an_ensemble_of_what_does_not_train_is_refused(mini, tmp_path, model):
    with pytest.raises(RunError, match="members"):
        run(cfg(mini, model=model, members=2), tmp_path / "r", progress=False)
    r = subprocess.run(TOG + ["train", "--model", model, "--members", "2", "--split", "instance", "--data", str(mini),
                              "--quiet", "-o", str(tmp_path / "c")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0 and "members" in r.stderr and "Traceback" not in r.stderr
