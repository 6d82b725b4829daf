"""The geometry probe: features from the cloud and the pose only, deterministic fit and predict."""
from __future__ import annotations

import numpy as np
import pytest

from grasp.data.taskgrasp import load
from grasp.model.probe import FEATURES, GeometryProbe, object_features, principal_frame
from tests.data.conftest import write_miniature


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return load(write_miniature(tmp_path_factory.mktemp("probe") / "release") / "taskgrasp")


def test_principal_frame_is_right_handed_and_pose_invariant():
    rng = np.random.default_rng(0)
    cloud = rng.normal(size=(500, 3)) * [0.2, 0.05, 0.01] + [0.3, 0, 0]
    cloud[:50, 0] += 0.5  # a skewed long axis: its sign is fixed by the third moment
    axes, ext = principal_frame(cloud)
    assert np.linalg.det(axes) == pytest.approx(1.0) and ext[0] > ext[1] > ext[2]
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    pose = np.eye(4)
    pose[:3, 3] = cloud[0]
    f = object_features(cloud, pose[None])
    moved = pose.copy()
    moved[:3, :3], moved[:3, 3] = q, q @ pose[:3, 3]
    g = object_features(cloud @ q.T, moved[None])
    assert np.allclose(f[:, :3], g[:, :3], atol=1e-5) and np.allclose(f[:, 9:], g[:, 9:], atol=1e-5)


def test_probe_fits_and_predicts_deterministically(data):
    from grasp.data.splits import make_splits

    fold = make_splits(data, "instance", 4, seed=0)[0]
    a = GeometryProbe(data, set(data.synsets.values()), data.tasks, seed=0, max_iter=30).fit(fold["train"])
    b = GeometryProbe(data, set(data.synsets.values()), data.tasks, seed=0, max_iter=30).fit(fold["train"])
    pa, pb = a.predict(fold["test"]), b.predict(fold["test"])
    assert pa.shape == (len(fold["test"]),) and np.array_equal(pa, pb)
    assert ((pa >= 0) & (pa <= 1)).all() and len(set(pa.round(6))) > 1
    x = a.matrix(fold["test"])
    assert x.shape == (len(fold["test"]), len(FEATURES)) and not np.isnan(x[:, :-2]).any()
