import numpy as np
import pytest

from grasp.geometry import DEFAULT_HAND, HandGeometry, as_poses, control_points, invert_poses, is_valid_pose, pose_from_axes, to_gripper_frame, transform_points

TASKGRASP_POINTS = [(-0.10, 0, 0), (-0.03, 0, 0), (-0.03, 0.07, 0), (0.03, 0.07, 0), (-0.03, 0.07, 0), (-0.03, -0.07, 0), (0.03, -0.07, 0)]


def test_default_hand_gives_taskgrasp_control_points():
    assert np.allclose(DEFAULT_HAND.control_points(), TASKGRASP_POINTS)
    assert DEFAULT_HAND.opening == pytest.approx(0.14)


def test_boxes_bound_fingers_and_palm():
    left, right, palm = DEFAULT_HAND.boxes()
    assert left.contains(np.array([[0.0, -0.075, 0.0]]))[0] and not left.contains(np.array([[0.0, 0.0, 0.0]]))[0]
    assert right.contains(np.array([[0.029, 0.071, 0.009]]))[0]
    assert palm.contains(np.array([[-0.05, 0.0, 0.0]]))[0] and not palm.contains(np.array([[0.0, 0.0, 0.0]]))[0]
    assert DEFAULT_HAND.closing_region().contains(np.array([[0.0, 0.0, 0.0]]))[0]


def test_bad_hand_rejected():
    with pytest.raises(ValueError, match="opening"):
        HandGeometry(opening=-1)


def test_pose_roundtrip_and_validity():
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    poses = pose_from_axes(rng.normal(size=(5, 3)), x, y)
    assert is_valid_pose(poses).all()
    assert np.allclose(poses[:, :3, 0], x / np.linalg.norm(x, axis=1, keepdims=True))
    pts = rng.normal(size=(7, 3))
    back = transform_points(invert_poses(poses[0]), transform_points(poses[0], pts))
    assert np.allclose(back, pts)
    assert np.allclose(to_gripper_frame(poses[0], transform_points(poses[0], pts)), pts)
    cp = control_points(poses)
    assert cp.shape == (5, 7, 3)
    bad = poses.copy()
    bad[0, :3, :3] *= 2
    assert not is_valid_pose(bad)[0]


def test_as_poses_shapes():
    assert as_poses(np.eye(4)).shape == (1, 4, 4)
    with pytest.raises(ValueError, match=r"\(K, 4, 4\)"):
        as_poses(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="NaN"):
        as_poses(np.full((1, 4, 4), np.nan))
