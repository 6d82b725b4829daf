"""``RunConfig.points``: how many object points each grasp's input holds (the default study's
`fast` runs take 128 of them); the crop keeps its share, impossible counts are refused."""
from __future__ import annotations

import pytest
import kg
from grasp.experiments.checkpoint import build
from grasp.experiments.config import STUDY_POINTS, RunConfig
from grasp.experiments.errors import RunError
from grasp.experiments.study import StudyConfig
from grasp.experiments.train import run
from kg.adjacency import adjacency
from tests.experiments.test_runs import cfg, mini  # noqa: F401  (mini: the miniature data fixture)


@pytest.fixture(scope="module")
def adj():
    return adjacency(kg.open(None).view("tasks+wordnet", 0.0), "tasks+wordnet", 0.0)


def test_points_set_the_encoder_and_keep_the_crops_share(adj):
    preset = build(RunConfig(), adj)[1].encoder
    fewer = build(RunConfig(points=128), adj)[1].encoder
    assert (preset.num_points, preset.local_points) == (256, 128)
    assert (fewer.num_points, fewer.local_points) == (128, 64)
    assert build(RunConfig(points=256), adj)[1].encoder == preset
    assert RunConfig().to_json().get("points", "left out") == "left out"  # older records keep their digests


def test_impossible_point_counts_are_refused(adj):
    assert build(RunConfig(points=2), adj)[1].encoder.local_points == 1  # one crop point, one global point
    with pytest.raises(RunError, match="needs at least that many points"):
        build(RunConfig(preset="cpu", points=64), adj)  # its PointNet++ samples 128 centroids
    with pytest.raises(RunError, match="points must be >= 2"):
        RunConfig(points=1).validate()


def test_a_run_with_fewer_points_records_them_and_encodes_that_many(mini, tmp_path):
    doc = run(cfg(mini, preset="fast", points=32), tmp_path / "r", progress=False)
    assert doc["config"]["points"] == 32
    assert (doc["model_config"]["encoder"]["num_points"], doc["model_config"]["encoder"]["local_points"]) == (32, 16)


def test_the_study_gives_its_points_to_the_trained_networks_only():
    plan = StudyConfig(folds=(0,)).plan()
    by_model = {}
    for r in plan:
        by_model.setdefault(r.model, set()).add(r.points)
    assert by_model["gcngrasp"] == by_model["sgn"] == by_model["sgn-we"] == {STUDY_POINTS["fast"]}
    assert by_model["random"] == by_model["probe"] == {None}
