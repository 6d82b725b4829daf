"""The `fast` recipe: gripper-frame crop + principal-frame context, PointNet encoder, FiLM fusion."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from grasp.model import build_model, preset
from grasp.model.base import model_inputs
from grasp.model.inputs import AUGMENTATIONS, augment_for, encode_for, gripper_crop
from grasp.model.pointnet import PointNetEncoder

CFG = preset("fast")


@pytest.fixture
def cloud():
    return torch.as_tensor(np.random.default_rng(0).normal(size=(600, 3)) * [0.1, 0.03, 0.02], dtype=torch.float32)


@pytest.fixture
def grasps():
    rng = np.random.default_rng(1)
    g = np.tile(np.eye(4), (5, 1, 1))
    g[:, :3, 3] = rng.normal(size=(5, 3)) * [0.08, 0.01, 0.01]
    return torch.as_tensor(g, dtype=torch.float32)


def test_the_crop_lies_about_the_grasp_centre_in_its_frame(cloud, grasps):
    crop = gripper_crop(cloud, grasps, 64)
    assert crop.shape == (5, 64, 3)
    assert float(crop.norm(dim=-1).max()) <= 0.08 + 1e-6  # the 8 cm ball, centred on the grasp


def test_encoding_shapes_and_kinds(cloud, grasps):
    enc = CFG.encoder
    p = encode_for(enc, cloud, grasps, seed=0)
    assert p.shape == (5, enc.num_points + 7, 3 + enc.in_features)
    kinds = p[0, :, -1]
    assert int((kinds == 1).sum()) == enc.local_points and int((kinds == 2).sum()) == 7
    assert torch.equal(p, encode_for(enc, cloud, grasps, seed=0))  # seeded
    assert torch.equal(p, encode_for(enc, cloud, grasps, seed=0, checked=True))  # a trainer's checked cloud
    a = augment_for(enc, p, AUGMENTATIONS["mild"], seed=3)
    assert a.shape == p.shape and torch.equal(a[..., 3:], p[..., 3:]) and not torch.equal(a, p)


@pytest.mark.parametrize("kind", ["gcngrasp", "sgn", "sgn-we"])
def test_fast_models_forward_and_backward(kind, adj, emb, cloud, grasps):
    torch.manual_seed(0)
    model = build_model(kind, CFG, adj, emb)
    assert isinstance(model.encoder, PointNetEncoder)
    pts = model_inputs(CFG, cloud, grasps, seed=0)  # the encoder's points and the support features
    t, c = model.node_indices("pour", "mug.n.04")
    logits = model(pts, t.expand(5), c.expand(5))
    assert logits.shape == (5,) and torch.isfinite(logits).all()
    model.loss(logits, torch.tensor([1, 0, 1, 0, 1])).backward()
    grads = [p.grad for p in model.encoder.parameters() if p.requires_grad]
    assert grads and all(g is not None and torch.isfinite(g).all() for g in grads)
    if kind == "gcngrasp":  # FiLM: the task changes the score of the same grasp
        assert model.cfg.fusion == "film" and model.gcn.layers[0].weight.grad is not None
        model.eval()
        other, _ = model.node_indices("cut", "mug.n.04")
        assert not torch.allclose(model(pts, t.expand(5), c.expand(5)), model(pts, other.expand(5), c.expand(5)))
    s = model.score(cloud.numpy(), grasps.numpy(), "pour", "mug")
    assert s.shape == (5,) and ((s >= 0) & (s <= 1)).all()


def test_pose_features_join_the_shape_embedding(adj, emb, cloud, grasps):
    from grasp.model.probe import POSE_FEATURES

    cfg = CFG.with_(pose_features=True, support_features=False)
    torch.manual_seed(0)
    model = build_model("gcngrasp", cfg, adj, emb)
    pts = model_inputs(cfg, cloud, grasps, seed=0)  # the encoder's points, then the probe's pose features
    assert pts.shape[-1] == 3 + cfg.encoder.in_features + POSE_FEATURES == model.in_channels
    t, c = model.node_indices("pour", "mug.n.04")
    logits = model(pts, t.expand(5), c.expand(5))
    model.loss(logits, torch.tensor([1, 0, 1, 0, 1])).backward()
    assert model.pose_mlp[1].weight.grad is not None and float(model.pose_mlp[1].weight.grad.abs().sum()) > 0
    model.eval()
    moved = pts.clone()
    moved[..., -POSE_FEATURES:] += 1.0  # the score reads the pose features
    assert not torch.allclose(model(pts, t.expand(5), c.expand(5)), model(moved, t.expand(5), c.expand(5)))
    assert model.score(cloud.numpy(), grasps.numpy(), "pour", "mug").shape == (5,)
    with pytest.raises(Exception, match="points must be"):
        model(pts[..., :-1], t.expand(5), c.expand(5))


def _yaw(deg: float) -> torch.Tensor:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return torch.tensor([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], dtype=torch.float32)


@pytest.mark.parametrize("context, invariant", [("principal", True), ("upright", True), ("object", False)])
def test_context_frames_and_their_invariance_to_the_objects_yaw(cloud, grasps, context, invariant):
    """Turning object and grasps together about the up axis leaves pose-invariant encodings as they
    are; the object frame (the data's own axes) moves with it."""
    from grasp.model.inputs import context_frame

    skewed = cloud.clone()
    skewed[:60, 0] += 0.15  # a long axis with a definite sign
    enc = CFG.encoder.__class__(**{**CFG.encoder.__dict__, "context": context,
                                   "local_shape": False})  # the descriptors' thinning grid turns (test_local_shape)
    mean, axes = context_frame(skewed, context)
    assert torch.allclose(axes.T @ axes, torch.eye(3), atol=1e-5) and float(torch.linalg.det(axes)) == pytest.approx(1)
    if context == "upright":
        assert torch.allclose(axes[:, 2], torch.tensor([0.0, 0.0, 1.0]))  # up stays up
    r = _yaw(70)
    moved = grasps.clone()
    moved[:, :3, :3], moved[:, :3, 3] = r @ grasps[:, :3, :3], grasps[:, :3, 3] @ r.T
    a = encode_for(enc, skewed, grasps, seed=0)
    b = encode_for(enc, skewed @ r.T, moved, seed=0)
    assert torch.allclose(a, b, atol=1e-4) == invariant


def test_an_unknown_context_is_one_error(cloud):
    from grasp.model.errors import InputError
    from grasp.model.inputs import context_frame

    with pytest.raises(InputError, match="context must be one of"):
        context_frame(cloud, "camera")


@pytest.mark.parametrize("context", ["principal", "gripper", "upright"])
@pytest.mark.parametrize("n_local", [128, 0])
@pytest.mark.parametrize("with_shape", [False, True])
def test_a_batch_of_several_objects_encodes_and_augments_as_each_grasp_alone(context, n_local, with_shape):
    """encode_gripper_batch / augment_gripper_batch (a trainer's batch) give the very bytes of the
    per-grasp functions, over clouds smaller and larger than the resampling."""
    from grasp.model.inputs import augment_gripper, augment_gripper_batch, context_frame, encode_gripper, \
        encode_gripper_batch

    rng = np.random.default_rng(2)
    clouds = [torch.as_tensor(rng.normal(size=(n, 3)) * [0.1, 0.03, 0.02], dtype=torch.float32) for n in (900, 60)]
    which = [0, 1, 0, 1, 1]
    poses = torch.as_tensor(np.tile(np.eye(4), (5, 1, 1)), dtype=torch.float32)
    q = torch.as_tensor(rng.normal(size=(5, 3, 3)), dtype=torch.float32)
    poses[:, :3, :3] = torch.linalg.qr(q)[0]
    poses[:, :3, 3] = torch.stack([clouds[o][i] for i, o in enumerate(which)])
    seeds = [7, 8, 9, 10, 11]
    frames = [context_frame(clouds[o], context) for o in which] if context != "gripper" else None
    crops = torch.cat([gripper_crop(clouds[o], poses[i:i + 1], n_local) for i, o in enumerate(which)]) if n_local \
        else None
    shapes = [torch.rand(len(c), 6, generator=torch.Generator().manual_seed(len(c))) for c in clouds] if with_shape \
        else None  # any per-point descriptors
    crop_shapes = None
    if with_shape and n_local:
        from grasp.model.inputs import gripper_crop_index

        crop_shapes = torch.cat([shapes[o][gripper_crop_index(clouds[o], poses[i:i + 1], n_local)]
                                 for i, o in enumerate(which)])  # (5, n_local, 6)
    one = torch.cat([encode_gripper(clouds[o], poses[i], 256, n_local, 0.25, seeds[i],
                                    crops[i:i + 1] if n_local else None, context, frames[i] if frames else None,
                                    checked=True, shape=shapes[o] if shapes else None,
                                    crop_shape=crop_shapes[i:i + 1] if crop_shapes is not None else None)
                     for i, o in enumerate(which)])
    batch = encode_gripper_batch([clouds[o] for o in which], poses, seeds, 256, n_local, 0.25, crops, frames,
                                 [shapes[o] for o in which] if shapes else None, crop_shapes)
    assert torch.equal(one, batch) and one.shape[-1] == 5 + (6 if with_shape else 0)
    for name in ("mild", "paper"):
        aug = AUGMENTATIONS[name]
        alone = torch.cat([augment_gripper(one[i:i + 1], aug, sd) for i, sd in enumerate(seeds)])
        together = augment_gripper_batch(batch, aug, seeds)
        assert torch.equal(alone, together) and not torch.equal(together, batch)


def test_pooling_the_runs_of_points_matches_slices_in_values_and_gradients():
    """PointNetEncoder pools each kind's run from one split: the bytes of slice + amax, ties included."""
    from grasp.model.pointnet import _run_max

    torch.manual_seed(0)
    h = torch.relu(torch.randn(4, 20, 6))
    h[:, 12] = h[:, 13]  # tied points (a duplicated point) inside one run
    blocks = {0: slice(0, 8), 2: slice(8, 11), 1: slice(11, 20)}
    w = torch.randn(4, 18)

    def grads(pool):
        x = h.clone().requires_grad_()
        out = torch.cat(pool(x), dim=-1)
        (out * w).sum().backward()
        return out, x.grad

    ref = grads(lambda x: [x[:, blocks[k]].amax(1) for k in range(3)])
    new = grads(lambda x: _run_max(x, blocks, 3))
    assert torch.equal(ref[0], new[0]) and torch.equal(ref[1], new[1])
