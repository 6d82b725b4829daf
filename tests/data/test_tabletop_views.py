"""The tabletop option of the procedural dataset: one robot camera over a table (not the default)."""
from __future__ import annotations

import json

import numpy as np

from grasp.data import procedural


def test_a_tabletop_view_sees_one_side_and_nothing_at_the_table():
    from grasp.objects.catalog import make_instance
    from grasp.objects.views import fused_cloud, tabletop_view

    obj = make_instance("bottle.n.01", 3)  # a solid: its back is hidden from one camera
    cloud, labels, eyes = tabletop_view(obj, seed=3)
    assert cloud.shape[1] == 6 and len(labels) == len(cloud) and eyes.shape == (1, 3)
    assert set(np.unique(labels)) <= set(range(len(obj.part_names)))
    z0 = np.asarray(obj.mesh.vertices)[:, 2].min()
    assert cloud[:, 2].min() > z0 + 0.003  # the segmentation took the table and what touches it
    assert 0.45 < np.linalg.norm(eyes[0] - cloud[:, :3].mean(0)) < 0.7
    # one side: the side facing away from the camera is missing, unlike in the fused scan
    fused, _ = fused_cloud(obj, seed=3)
    away = eyes[0, :2] - cloud[:, :2].mean(0)
    away /= np.linalg.norm(away)
    centre = fused[:, :2].mean(0)
    back = lambda c: np.mean((c[:, :2] - centre) @ away < -0.02)  # noqa: E731
    assert back(cloud) < 0.5 * back(fused)
    again = tabletop_view(obj, seed=3)
    assert np.array_equal(again[0], cloud)


def test_the_tabletop_presets_build_like_the_robot_and_are_not_the_default(tmp_path):
    assert procedural.PRESETS["default"].views == "fused" and procedural.PRESETS["tabletop"].views == "tabletop"
    assert procedural.generator_digest("tabletop") != procedural.generator_digest("default")
    plan = procedural.object_plan(procedural.PRESETS["tiny-tabletop"], 0)[1]  # the knife
    (tmp_path / "taskgrasp" / "scans").mkdir(parents=True)
    (tmp_path / "synthetic").mkdir()
    rec = procedural.build_object(plan, tmp_path, 80, "tabletop")
    assert rec["views"] == "tabletop" and len(rec["held"]) >= 10
    scan = tmp_path / "taskgrasp" / "scans" / plan.name
    grasps = np.load(scan / "fused_grasps_clean.npy")
    mean = np.array(json.loads((tmp_path / "synthetic" / plan.name / "parts.json").read_text())["mean_removed"])
    from grasp.objects.catalog import make_instance
    from grasp.realobjects.checks import hand_corners

    z_table = np.asarray(make_instance(plan.synset, plan.seed).mesh.vertices)[:, 2].min() - mean[2]
    corners = np.einsum("kij,nj->kni", grasps[:, :3, :3].astype(float), hand_corners()) + grasps[:, None, :3, 3]
    assert corners[..., 2].min() >= z_table  # every hand above the table


def test_an_object_no_hand_reaches_from_the_table_is_left_out_and_recorded(tmp_path, monkeypatch):
    """A book lying flat (wider than the hand, too flat to pinch) has no grasp from the table: the
    tabletop presets leave it out, say so in dataset.json, and a resumed build does not retry it."""
    import grasp.sampler
    import pytest
    from grasp.errors import NoGraspsError
    from kg.errors import TogError

    plan = procedural.object_plan(procedural.PRESETS["tiny-tabletop"], 0)[1]  # the knife
    (tmp_path / "taskgrasp" / "scans").mkdir(parents=True)
    (tmp_path / "synthetic").mkdir()

    def nothing(*args, **kwargs):
        raise NoGraspsError("no collision-free antipodal grasp found")

    monkeypatch.setattr(grasp.sampler, "sample_grasps", nothing)
    rec = procedural.build_object(plan, tmp_path, 80, "tabletop")
    assert rec["name"] == plan.name and "sampler found no grasp" in rec["skipped"]
    assert procedural._done(tmp_path, plan.name) == rec  # kept: a resumed build does not retry it
    assert not (tmp_path / "taskgrasp" / "scans" / plan.name).exists()
    with pytest.raises(TogError, match="found no grasp"):  # the paper's fused scans: still an error
        procedural.build_object(plan, tmp_path, 80, "fused")

    records = [{"name": "000_mug", "synset": "mug.n.04", "held": [], "stage1": {}, "stage2": {}, "votes": []}]
    procedural.write_labels(tmp_path, records, procedural.PRESETS["tiny-tabletop"], 0, "d" * 64, {plan.name: rec["skipped"]})
    doc = json.loads((tmp_path / "synthetic" / "dataset.json").read_text())
    assert doc["objects"] == 1 and doc["skipped"] == {plan.name: rec["skipped"]}
