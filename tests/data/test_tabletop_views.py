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
