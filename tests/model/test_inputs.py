"""Input encoding (taskgrasp-format.md) and augmentation."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from grasp.model.errors import InputError, TogError
from grasp.model.inputs import (GRIPPER_POINTS, Augmentation, augment, encode, gripper_points,
                                random_rotations, resample)


def _pose(angle=0.3, t=(0.05, -0.02, 0.1)):
    c, s = np.cos(angle), np.sin(angle)
    g = np.eye(4)
    g[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    g[:3, 3] = t
    return g


def test_gripper_points_follow_the_pose():
    g = torch.tensor(_pose(), dtype=torch.float32)[None]
    pts = gripper_points(g)[0]
    expect = GRIPPER_POINTS @ g[0, :3, :3].T + g[0, :3, 3]
    torch.testing.assert_close(pts, expect)
    assert torch.allclose((pts[3] - pts[6]).norm(), torch.tensor(0.14))  # jaws 0.14 m apart
    torch.testing.assert_close(gripper_points(torch.eye(4)[None])[0], GRIPPER_POINTS)


def test_encode_layout_centre_and_scale():
    rng = np.random.default_rng(0)
    cloud = np.c_[rng.normal(size=(5000, 3)) * 0.05 + [1.0, 2.0, 3.0], rng.integers(0, 255, (5000, 3))]
    grasps = np.stack([_pose(0.1, (1.0, 2.0, 3.1)), _pose(1.0, (1.05, 2.0, 3.0))])
    enc = encode(cloud, grasps, n_points=256, seed=0)
    p = enc.points
    assert p.shape == (2, 263, 4)
    assert (p[:, :256, 3] == 0).all() and (p[:, 256:, 3] == 1).all()
    torch.testing.assert_close(p[..., :3].mean(1), torch.zeros(2, 3), atol=1e-6, rtol=0)
    torch.testing.assert_close(p[..., :3].norm(dim=-1).amax(1), torch.ones(2))
    # undoing the normalisation gives back the gripper points in the object frame
    raw = p[:, 256:, :3] * enc.scale[:, None, None] + enc.center[:, None]
    torch.testing.assert_close(raw, gripper_points(torch.tensor(grasps, dtype=torch.float32)), atol=1e-5, rtol=0)
    # the normalised grasp pose moves the control points onto the encoded ones
    torch.testing.assert_close(gripper_points(enc.grasps) * 1.0, (GRIPPER_POINTS @ enc.grasps[:, :3, :3].transpose(1, 2)) + enc.grasps[:, None, :3, 3])
    # both grasps share one resampled object cloud
    torch.testing.assert_close(p[0, :256, :3] * enc.scale[0] + enc.center[0], p[1, :256, :3] * enc.scale[1] + enc.center[1], atol=1e-5, rtol=0)


def test_resample_subset_and_duplicates():
    g = torch.Generator().manual_seed(0)
    x = torch.arange(10.0)[:, None]
    big = resample(x, 6, g)
    assert big.shape == (6, 1) and len(set(big.flatten().tolist())) == 6  # without replacement
    small = resample(x, 25, g)
    assert small.shape == (25, 1) and set(small.flatten().tolist()) == set(range(10))  # all kept


def test_encode_is_seeded():
    cloud = np.random.default_rng(1).random((500, 3))
    a = encode(cloud, _pose(), 128, seed=3).points
    b = encode(cloud, _pose(), 128, seed=3).points
    c = encode(cloud, _pose(), 128, seed=4).points
    assert torch.equal(a, b) and not torch.equal(a, c)


@pytest.mark.parametrize("bad", [
    dict(cloud=np.zeros((0, 3))), dict(cloud=np.zeros((10, 2))), dict(grasps=np.eye(3)),
    dict(grasps=np.zeros((0, 4, 4))), dict(cloud=np.full((5, 3), np.nan)), dict(cloud="mug"),
])
def test_encode_rejects_bad_input(bad):
    args = dict(cloud=np.random.rand(20, 3), grasps=np.eye(4)) | bad
    with pytest.raises(InputError) as e:
        encode(args["cloud"], args["grasps"], 16)
    assert isinstance(e.value, TogError)


def test_rotations_are_proper():
    g = torch.Generator().manual_seed(0)
    for mode in ("so3", "z", "none"):
        r = random_rotations(50, g, mode)
        torch.testing.assert_close(r @ r.transpose(1, 2), torch.eye(3).expand(50, 3, 3), atol=1e-5, rtol=0)
        torch.testing.assert_close(torch.linalg.det(r), torch.ones(50), atol=1e-5, rtol=0)
    assert (random_rotations(50, g, "z")[:, 2, 2] == 1).all()
    with pytest.raises(InputError):
        random_rotations(2, g, "xyz")


def test_augment_keeps_gripper_and_is_seeded():
    enc = encode(np.random.default_rng(0).random((400, 3)), np.stack([_pose(), _pose(2.0)]), 256, seed=0)
    p = enc.points
    rot_only = augment(p, Augmentation(jitter_sigma=0, dropout_max=0), seed=1)
    torch.testing.assert_close(rot_only[..., :3].norm(dim=-1), p[..., :3].norm(dim=-1), atol=1e-5, rtol=0)
    assert torch.equal(rot_only[..., 3], p[..., 3])
    full = augment(p, Augmentation(), seed=1)
    assert torch.equal(full, augment(p, Augmentation(), seed=1))
    assert not torch.equal(full, augment(p, Augmentation(), seed=2))
    torch.testing.assert_close(full[:, 256:], rot_only[:, 256:])  # gripper: rotated only
    moved = (full[:, :256, :3] - rot_only[:, :256, :3]).abs()
    assert moved.max() > 0  # object points jittered / dropped
    none = augment(p, Augmentation(rotate="none", jitter_sigma=0.0, dropout_max=0.0), seed=0)
    assert torch.equal(none, p)


def test_same_control_points_as_the_geometry_module():
    geometry = pytest.importorskip("grasp.geometry", reason="grasp.geometry (grasp-geometry issue) not present")
    poses = np.stack([_pose(0.3), _pose(1.2, (0.0, 0.1, -0.2))])
    ours = gripper_points(torch.tensor(poses, dtype=torch.float32)).numpy()
    np.testing.assert_allclose(ours, geometry.control_points(poses), atol=1e-6)
