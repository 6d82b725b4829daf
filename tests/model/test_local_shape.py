"""Local shape descriptors (grasp.model.local_shape) and the inputs that carry them."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from grasp.data import splits, taskgrasp
from grasp.experiments.config import RunConfig
from grasp.experiments.errors import RunError
from grasp.experiments.samples import Inputs, group_items
from grasp.experiments.train import build, build_graph
from grasp.model.base import append_features, grasp_features
from grasp.model.inputs import AUGMENTATIONS, augment_for, encode_for
from grasp.model.local_shape import CHANNELS, VOXEL, local_shape
from tests.data.conftest import write_miniature


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_a_rod_is_long_and_thin_a_plate_is_wide_and_flat():
    rng = np.random.default_rng(0)
    rod = np.c_[rng.uniform(-0.1, 0.1, 4000), rng.normal(0, 0.002, (4000, 2))]  # 20 cm along x, 4 mm thick
    plate = np.c_[rng.uniform(-0.1, 0.1, (8000, 2)), rng.normal(0, 0.0005, 8000)]
    r, p = local_shape(rod).numpy(), local_shape(plate).numpy()
    assert r.shape == (4000, CHANNELS) and r.dtype == np.float32
    assert np.median(r[:, 3]) > 4 * np.median(r[:, 4])  # large scale: one long axis, two short
    assert np.median(p[:, 4]) > 0.5 * np.median(p[:, 3]) and np.median(p[:, 5]) < 0.2 * np.median(p[:, 4])  # two, one
    assert (np.diff(r[:, :3], axis=1) <= 1e-6).all()  # largest first


def test_descriptors_do_not_depend_on_the_pose_or_the_density():
    rng = np.random.default_rng(1)
    pts = np.c_[rng.uniform(-0.05, 0.05, 6000), rng.uniform(-0.02, 0.02, 6000), rng.normal(0, 0.004, 6000)]
    a = local_shape(pts).numpy()
    moved = pts @ _rotation(3).T + np.array([0.3, -0.2, 0.5])
    b = local_shape(moved).numpy()
    assert np.median(np.abs(a - b)) < 0.05  # cm: the same surface, a voxel grid in other axes
    half = local_shape(pts[::3]).numpy()  # a third of the points: the thinned cloud is nearly the same
    assert np.median(np.abs(a[::3] - half)) < 0.1 * np.median(np.abs(a)) + VOXEL / 0.01 * 0.1
    assert local_shape(np.zeros((0, 3))).shape == (0, CHANNELS)


def _reference(xyz: np.ndarray) -> np.ndarray:
    """The descriptors computed the plain way: one neighbour query per scale, the covariance summed
    point by point (what local_shape computes with one query and batched products)."""
    import open3d as o3d
    from scipy.spatial import cKDTree

    from grasp.model.local_shape import SCALES, UNIT

    thin = np.asarray(o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz)).voxel_down_sample(VOXEL).points)
    tree, out = cKDTree(thin), []
    for k in SCALES:
        idx = tree.query(thin, k=min(k, len(thin)))[1]
        nb = thin[idx] - thin[idx].mean(axis=1, keepdims=True)
        cov = np.einsum("tki,tkj->tij", nb, nb) / idx.shape[1]
        out.append(np.sqrt(np.clip(np.linalg.eigvalsh(cov)[:, ::-1], 0, None)) / UNIT)
    return np.concatenate(out, axis=1)[tree.query(xyz, k=1)[1]]


@pytest.mark.parametrize("n", [5000, 60])  # 60 points: fewer thinned points than the large scale's neighbours
def test_descriptors_equal_the_plain_computation(n):
    rng = np.random.default_rng(n)
    pts = np.c_[rng.uniform(-0.06, 0.06, n), rng.normal(0, 0.01, (n, 2))]
    np.testing.assert_allclose(local_shape(pts).numpy(), _reference(pts), rtol=1e-5, atol=1e-6)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    release = write_miniature(tmp_path_factory.mktemp("shape") / "release")
    data = taskgrasp.load(release)
    cfg = RunConfig(split="instance", fold=0, data=str(release), local_shape=True)
    fold = splits.make_splits(data, "instance", 4, seed=0)[0]
    adj = build_graph(cfg, data, fold)[0]
    model, mcfg = build(cfg, adj)
    plain, pcfg = build(RunConfig(split="instance", fold=0, data=str(release), local_shape=False), adj)
    assert mcfg.encoder.local_shape and mcfg.encoder.in_features == pcfg.encoder.in_features + CHANNELS
    return data, model, plain, group_items(fold["train"])[:10]


@pytest.mark.parametrize("augment", [False, True])
def test_a_batch_carries_each_items_descriptors(setup, augment):
    data, model, plain, items = setup
    inputs = Inputs(data, model)
    seeds = [30 + i for i in range(len(items))]
    pts = inputs.batch(items, seeds, augment)[0]
    base = Inputs(data, plain).batch(items, seeds, augment)[0]
    enc = model.cfg.encoder
    assert pts.shape[-1] == model.in_channels == base.shape[-1] + CHANNELS
    assert torch.equal(pts[..., :3], base[..., :3]) and torch.equal(pts[..., 3 + CHANNELS:], base[..., 3:])
    for i, (it, sd) in enumerate(zip(items, seeds)):
        cloud, pose = data.cloud(it.obj), data.grasp(it.obj, it.grasp_id)
        p = encode_for(enc, cloud, pose, sd, crop=inputs.crop(it.obj, it.grasp_id), frame=inputs.frame(it.obj),
                       shape=inputs.local_shape(it.obj), crop_shape=inputs.crop_shape(it.obj, it.grasp_id))
        q = encode_for(enc, cloud, pose, sd)  # everything computed from the cloud, as at inference
        ctx = p[0, :, -1] != 1  # the context and gripper points (the crop of one grasp draws its own ball sample)
        assert torch.allclose(p[0, ctx], q[0, ctx], atol=1e-6)
        if augment:
            p = augment_for(enc, p, AUGMENTATIONS[model.cfg.augment], sd + 1)
        f = grasp_features(model.cfg, cloud, pose)
        assert torch.equal(pts[i:i + 1], p if f is None else append_features(p, f))
    kind, shape = pts[..., 4 + CHANNELS], pts[..., 3:3 + CHANNELS]
    assert (shape[kind == 2] == 0).all() and (shape[kind != 2] > 0).any()


def test_scores_and_bad_settings(setup):
    data, model, plain, items = setup
    it = items[0]
    s = model.score(data.cloud(it.obj), data.grasps(it.obj)[:3], "pour", "mug.n.04")
    assert s.shape == (3,) and np.isfinite(s).all()
    with pytest.raises(RunError, match="gripper-frame"):
        build(RunConfig(preset="tiny", split="instance", data="x", local_shape=True), None)
