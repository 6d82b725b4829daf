"""A trainer's inputs (grasp.experiments.samples.Inputs): a batch encodes as its items one by one."""
from __future__ import annotations

from pathlib import Path

import pytest
import torch

from grasp.data import splits, taskgrasp
from grasp.experiments.config import RunConfig
from grasp.experiments.samples import Inputs, group_items
from grasp.experiments.train import build, build_graph
from grasp.model.base import append_features, grasp_features
from grasp.model.inputs import AUGMENTATIONS, augment_for, encode_for
from tests.data.conftest import write_miniature


@pytest.fixture(scope="module")
def release(tmp_path_factory) -> Path:
    return write_miniature(tmp_path_factory.mktemp("inputs") / "release")


@pytest.fixture(scope="module", params=["fast", "tiny"])  # the gripper frame; the paper's object frame
def setup(release, request):
    data = taskgrasp.load(release)
    cfg = RunConfig(preset=request.param, split="instance", fold=0, data=str(release))
    fold = splits.make_splits(data, "instance", 4, seed=0)[0]
    model, _ = build(cfg, build_graph(cfg, data, fold)[0])
    return data, model, group_items(fold["train"])[:12]


@pytest.mark.parametrize("augment", [True, False])
def test_a_batch_holds_each_items_own_encoding(setup, augment):
    data, model, items = setup
    inputs = Inputs(data, model)
    seeds = [100 + i for i in range(len(items))]
    pts = inputs.batch(items, seeds, augment)[0]
    enc = model.cfg.encoder
    for i, (it, sd) in enumerate(zip(items, seeds)):
        shape = dict(shape=inputs.local_shape(it.obj), crop_shape=inputs.crop_shape(it.obj, it.grasp_id)) \
            if enc.local_shape else {}
        p = encode_for(enc, data.cloud(it.obj), data.grasp(it.obj, it.grasp_id), sd,
                       crop=inputs.crop(it.obj, it.grasp_id), frame=inputs.frame(it.obj), **shape)  # as a trainer shares them
        if augment:
            p = augment_for(enc, p, AUGMENTATIONS[model.cfg.augment], sd + 1)
        f = grasp_features(model.cfg, data.cloud(it.obj), data.grasp(it.obj, it.grasp_id))  # what score() appends
        assert torch.equal(pts[i:i + 1], p if f is None else append_features(p, f))
    assert pts.shape[-1] == model.in_channels  # fast: with the support features (grasp.model.support)


def test_unaugmented_inputs_are_encoded_once_and_reused_unchanged(setup):
    data, model, items = setup
    inputs = Inputs(data, model)
    first = inputs.batch(items[:8], [5] * 8, False)[0].clone()
    again = inputs.batch(items[4:], [5] * 8, False)[0]  # half seen before, half new
    fresh = Inputs(data, model).batch(items[4:], [5] * 8, False)[0]
    assert torch.equal(again, fresh) and torch.equal(first[4:], again[:4])
    assert len(inputs._unaugmented) == 12
    other_seed = inputs.batch(items[:2], [6, 6], False)[0]
    assert not torch.equal(other_seed, first[:2])  # the seed is part of the key

