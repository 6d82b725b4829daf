"""The YCB fixture: part labels, meshes, captures, scene checks."""
import json

import numpy as np
import pytest

from grasp.realobjects import DEVELOPMENT_SET
from grasp.realobjects.regions import RegionError, label_points, parse_parts
from grasp.realobjects.ycb import PARTS_FILE, labelled_objects


def test_the_parts_file_labels_exactly_the_development_set():
    assert set(labelled_objects()) == set(DEVELOPMENT_SET)
    doc = json.loads(PARTS_FILE.read_text())
    for name, spec in doc["objects"].items():
        parts = parse_parts(spec["parts"], where=name)
        assert len(parts) >= 2 and sum(p.is_rest for p in parts) == 1


def test_regions_label_points_first_part_first():
    parts = parse_parts([
        {"name": "cap", "role": "working", "regions": [{"sphere": {"centre": [0, 0, 1], "radius": 0.5}}]},
        {"name": "rod", "role": "handle", "regions": [{"cylinder": {"from": [0, 0, 0], "to": [0, 0, 1], "radius": 0.2}}]},
        {"name": "top", "role": "opening", "regions": [{"all": [{"halfspace": {"normal": [0, 0, 1], "offset": 0.5}},
                                                                 {"box": {"min": [None, 0, None]}}]}]},
        {"name": "rest", "role": "body", "rest": True},
    ])
    pts = np.array([[0, 0, 1.2], [0, 0.1, 0.2], [0, 0.9, 0.9], [0, -0.9, 0.9], [0, 0.9, 0.1]])
    assert label_points(pts, parts).tolist() == [0, 1, 2, 3, 3]


@pytest.mark.parametrize("spec, message", [
    ([{"name": "a", "role": "body", "rest": True}, {"name": "b", "role": "body", "rest": True}], "exactly one part"),
    ([{"name": "a", "role": "blade", "rest": True}], "role must be one of"),
    ([{"name": "a", "role": "body", "regions": [{"cone": {}}]}, {"name": "r", "role": "body", "rest": True}], "unknown region kind"),
    ([{"name": "a", "role": "body", "regions": [{"box": {"min": [0, 0, 0], "max": [0, 1, 1]}}]},
      {"name": "r", "role": "body", "rest": True}], "below max"),
    ([{"name": "a", "role": "body", "regions": [{"sphere": {"centre": [0, 0], "radius": 1}}]},
      {"name": "r", "role": "body", "rest": True}], "list of 3 numbers"),
])
def test_bad_part_specs_are_one_clear_error(spec, message):
    with pytest.raises(RegionError, match=message):
        parse_parts(spec)


def test_the_mesh_is_clean_metric_labelled_and_rests_on_the_table(knife):
    assert knife.labelled and knife.part_names == ("handle", "blade")
    v = np.asarray(knife.mesh.vertices)
    assert 0.15 < np.ptp(v[:, 0]) < 0.3  # metres
    assert knife.mesh.is_watertight()
    area = np.bincount(knife.triangle_labels, minlength=2)
    assert (area > 1000).all()
    R, prob = knife.resting_poses
    assert R.shape[1:] == (3, 3) and np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-6)
    assert prob[0] >= prob[-1] and R[knife.upright, 2, 2] > 0.9  # the scan's pose is (nearly) a resting pose


def test_a_capture_sees_the_object_and_the_table_from_one_camera(knife, knife_capture):
    from grasp.realobjects.capture import tabletop_capture

    cap = knife_capture
    assert cap.cloud.shape[1] == 3 and len(cap.cloud) == len(cap.labels)
    table = cap.labels < 0
    assert table.sum() > 10 * (~table).sum() > 0
    assert np.abs(cap.cloud[table, 2]).max() < 0.006  # ~1 mm noise
    assert (cap.parts_seen(2) > 200).all()  # handle and blade both in view
    dist = np.linalg.norm(cap.object_cloud.mean(0) - cap.cameras[0])
    assert 0.45 < dist < 0.65
    elevation = np.degrees(np.arcsin((cap.cameras[0][2] - cap.object_cloud[:, 2].mean()) / dist))
    assert 35 < elevation < 70
    again = tabletop_capture(knife, seed=0)
    assert np.array_equal(again.cloud, cap.cloud)
    two = tabletop_capture(knife, seed=0, n_views=2)
    assert len(two.cameras) == 2 and len(two.object_cloud) > len(cap.object_cloud)
    with pytest.raises(ValueError, match="n_views"):
        tabletop_capture(knife, n_views=3)


def test_the_scene_checker_rejects_hands_in_the_table_or_the_object(knife, knife_capture, knife_checker):
    from grasp.geometry import pose_from_axes

    T = knife_capture.object_pose
    handle = (np.asarray(knife.mesh.vertices)[:, 0] > 0.03)
    centre = (np.asarray(knife.mesh.vertices)[handle] @ T[:3, :3].T + T[:3, 3]).mean(0)
    axis = T[:3, :3] @ [1.0, 0, 0]  # the knife's length
    across = np.cross([0, 0, 1.0], axis)
    top = np.r_[centre[:2], 0.04]  # from above, the finger tips 10 mm over the table
    down = pose_from_axes(top, [0, 0, -1.0], across)
    through = pose_from_axes(top - [0, 0, 0.02], [0, 0, -1.0], across)  # tips 10 mm into the table
    along = pose_from_axes(top + 0.07 * axis, [0, 0, -1.0], axis)  # one finger on the handle
    res = knife_checker.check(np.stack([down, through, along]), T)
    assert res.table_free.tolist() == [True, False, True]
    assert res.mesh_free[0] and not res.mesh_free[2]
    assert res.held_part[0] == 0  # the handle
