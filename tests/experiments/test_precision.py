"""Training in bfloat16 (``RunConfig.precision``): the steps run under autocast, what is kept and
scored stays float32, the runs stay deterministic, and studies train in bf16 only the networks."""
from __future__ import annotations

import pytest
import torch

from grasp.experiments.checkpoint import load_checkpoint
from grasp.experiments.config import PRECISIONS, RunConfig
from grasp.experiments.errors import RunError
from grasp.experiments.study import StudyConfig, study_precision
from grasp.experiments.train import read_predictions, run
from tests.experiments.test_runs import cfg, mini  # noqa: F401  (mini: the miniature data fixture)


def _scores(path) -> list[float]:
    return [r["score"] for r in read_predictions(path / "predictions.tsv")]


@pytest.mark.parametrize("preset", ["tiny", "fast"])  # the paper's graph fusion (its GCN kept in fp32), and FiLM
def test_bf16_trains_deterministically_and_keeps_float32_weights(mini, tmp_path, preset):
    a = run(cfg(mini, preset=preset, precision="bf16"), tmp_path / "a", progress=False)
    b = run(cfg(mini, preset=preset, precision="bf16"), tmp_path / "b", progress=False)
    single = run(cfg(mini, preset=preset), tmp_path / "fp32", progress=False)
    assert _scores(tmp_path / "a") == _scores(tmp_path / "b") and a["metrics"] == b["metrics"]
    assert _scores(tmp_path / "a") != _scores(tmp_path / "fp32")  # the steps did run in another arithmetic
    assert a["config"]["precision"] == "bf16" and "precision" not in single["config"]  # fp32 records unchanged
    state = load_checkpoint(tmp_path / "a" / "checkpoint.pt")["model"]
    floats = [v for v in state.values() if torch.is_tensor(v) and torch.is_floating_point(v)]
    assert floats and all(v.dtype == torch.float32 for v in floats)


def test_an_unknown_precision_is_refused():
    with pytest.raises(RunError, match="precision must be one of fp32, bf16"):
        RunConfig(precision="fp16").validate()


def test_a_study_trains_its_networks_in_its_precision_and_nothing_else():
    plan = StudyConfig(folds=(0,), run=RunConfig(epochs=1, precision="bf16")).plan()
    by_model = {}
    for r in plan:
        by_model.setdefault(r.model, set()).add(r.precision)
    assert by_model["gcngrasp"] == by_model["sgn"] == by_model["sgn-we"] == {"bf16"}
    assert by_model["random"] == by_model["probe"] == {"fp32"}  # nothing to train: their records stay as they were
    assert study_precision() in PRECISIONS and StudyConfig().run.precision == study_precision()
