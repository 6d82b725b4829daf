"""The support features (grasp.model.support): where a grasp is against gravity."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from grasp.model import build_model, preset
from grasp.model.inputs import encode_for
from grasp.model.support import SUPPORT_FEATURES, support_features


def _box(rng) -> np.ndarray:
    return rng.uniform(0.0, 1.0, size=(2000, 3)) * [0.1, 0.05, 0.2]  # (N, 3) standing on z = 0, 0.2 m tall


def _pose(approach, closing, centre) -> np.ndarray:
    p = np.eye(4)
    x, y = np.asarray(approach, float), np.asarray(closing, float)
    p[:3, 0], p[:3, 1], p[:3, 2], p[:3, 3] = x, y, np.cross(x, y), centre
    return p


def test_a_grasp_from_above_at_the_top_and_one_from_the_side_at_the_foot():
    cloud = _box(np.random.default_rng(0))
    top = _pose([0, 0, -1], [1, 0, 0], [0.05, 0.025, cloud[:, 2].max()])
    foot = _pose([0, 1, 0], [0, 0, -1], [0.05, 0.0, cloud[:, 2].min()])
    f = support_features(cloud, np.stack([top, foot]))
    assert f.shape == (2, len(SUPPORT_FEATURES)) and f.dtype == np.float32
    np.testing.assert_allclose(f[0], [1.0, -1.0, 0.0, np.ptp(cloud[:, 2])], atol=1e-6)
    np.testing.assert_allclose(f[1], [0.0, 0.0, 1.0, np.ptp(cloud[:, 2])], atol=1e-6)


def test_they_depend_on_up_only_not_on_the_frame_or_the_yaw():
    rng = np.random.default_rng(1)
    cloud = _box(rng)
    poses = np.stack([_pose([0, 0, -1], [1, 0, 0], [0.05, 0.02, 0.15]), _pose([1, 0, 0], [0, 1, 0], [0.0, 0.02, 0.05])])
    f = support_features(cloud, poses)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rot = q * np.sign(np.linalg.det(q))  # a proper rotation: the capture's camera frame
    moved = poses.copy()
    moved[:, :3, :3] = rot @ poses[:, :3, :3]
    moved[:, :3, 3] = poses[:, :3, 3] @ rot.T + [0.3, -0.2, 0.9]
    np.testing.assert_allclose(support_features(cloud @ rot.T + [0.3, -0.2, 0.9], moved, up=rot @ [0, 0, 1]), f,
                               atol=1e-5)
    yaw = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # a quarter turn on the table
    turned = poses.copy()
    turned[:, :3, :3], turned[:, :3, 3] = yaw @ poses[:, :3, :3], poses[:, :3, 3] @ yaw.T
    np.testing.assert_allclose(support_features(cloud @ yaw.T, turned), f, atol=1e-5)
    assert not np.allclose(support_features(cloud, poses, up=(1, 0, 0)), f)  # another up, other features
    with pytest.raises(ValueError, match="up must be"):
        support_features(cloud, poses, up=(0, 0, 0))


def test_the_score_reads_them_through_up(adj, emb):
    cfg = preset("fast").with_(support_features=True)
    cloud = _box(np.random.default_rng(2)) - [0.05, 0.025, 0.1]
    poses = np.stack([_pose([0, 0, -1], [1, 0, 0], [0.0, 0.0, z]) for z in (-0.08, 0.0, 0.08)])
    torch.manual_seed(0)
    model = build_model("gcngrasp", cfg, adj, emb)
    assert model.in_channels == 3 + cfg.encoder.in_features + len(SUPPORT_FEATURES)
    both = build_model("gcngrasp", cfg.with_(pose_features=True), adj, emb)
    assert both.in_channels == model.in_channels + 14
    pts = encode_for(cfg.encoder, cloud, poses, seed=0)  # without them
    with pytest.raises(Exception, match="points must be"):  # the features are part of the input
        t, c = model.node_indices("pour", "mug.n.04")
        model(pts, t.expand(3), c.expand(3))
    up = model.score(cloud, poses, "pour", "mug.n.04")
    assert up.shape == (3,) and np.array_equal(up, model.score(cloud, poses, "pour", "mug.n.04", up=(0, 0, 2)))
    assert not np.allclose(up, model.score(cloud, poses, "pour", "mug.n.04", up=(0, 0, -1)))  # upside down


def test_a_capture_without_a_table_takes_its_z_as_up():
    from grasp.candidates import Candidates

    c = Candidates(object_cloud=np.zeros((1, 3)), poses=np.zeros((0, 4, 4)), sampled=None, kept=np.zeros(0, int),
                   plane=None, info=None)
    assert np.array_equal(c.up, [0.0, 0.0, 1.0])
    c.plane = np.array([0.0, 0.0, -2.0, 0.5])  # the objects below a table seen upside down
    assert np.array_equal(c.up, [0.0, 0.0, -1.0])
