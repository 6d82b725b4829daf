"""Simulated multi-view captures of synthetic objects."""
import numpy as np
import pytest

from grasp.objects.catalog import CATALOG, FAMILIES, make_instance
from grasp.objects.mesh import part_areas
from grasp.objects.views import camera_poses, fused_cloud, render

# one class per family (plus a tiny object)
SAMPLE = ("mug.n.04", "cereal_bowl.n.01", "ladle.n.01", "knife.n.01", "tongs.n.01", "bottle.n.01", "book.n.02", "rolling_pin.n.01", "fork.n.01")


@pytest.fixture(scope="module")
def clouds():
    out = {}
    for s in SAMPLE:
        obj = make_instance(s, 0)
        out[s] = (obj, *fused_cloud(obj, seed=0))
    return out


def test_sample_spans_every_family():
    assert {CATALOG[s].family for s in SAMPLE} == set(FAMILIES)


def test_fused_clouds_look_like_scans(clouds):
    for s, (obj, cloud, labels) in clouds.items():
        assert cloud.ndim == 2 and cloud.shape[1] == 6, s
        assert 5_000 <= len(cloud) <= 20_000, f"{s}: {len(cloud)} points"
        assert labels.shape == (len(cloud),) and labels.dtype.kind == "i"
        assert np.isfinite(cloud).all(), s
        assert cloud[:, 3:].min() >= 0 and cloud[:, 3:].max() <= 255, s
        assert labels.min() >= 0 and labels.max() < len(obj.part_names), s
        # every part with a sizeable share of the surface is seen
        share = part_areas(obj.mesh, obj.triangle_labels, len(obj.part_names))
        share = share / share.sum()
        seen = set(np.unique(labels).tolist())
        assert {i for i, a in enumerate(share) if a > 0.05} <= seen, (s, obj.part_names, seen)
        # points lie on the object (within noise) inside its bounding box
        v = np.asarray(obj.mesh.vertices)
        assert np.all(cloud[:, :3] > v.min(0) - 0.01) and np.all(cloud[:, :3] < v.max(0) + 0.01), s


def test_colours_follow_parts(clouds):
    obj, cloud, labels = clouds["knife.n.01"]
    for lab in np.unique(labels):
        mean = cloud[labels == lab, 3:].mean(0)
        ref = np.asarray(obj.colours[lab], float)
        assert np.all(mean <= ref + 12) and np.all(mean >= 0.5 * ref - 12), (obj.part_names[lab], mean, ref)


def test_nothing_is_seen_from_below():
    obj = make_instance("book.n.02", 0)
    cloud, _ = fused_cloud(obj, noise=0.0, seed=1)
    v = np.asarray(obj.mesh.vertices)
    lo, hi = v.min(0), v.max(0)
    inner = np.all((cloud[:, :2] > lo[:2] + 0.01) & (cloud[:, :2] < hi[:2] - 0.01), axis=1)
    assert not np.any(inner & (cloud[:, 2] < 0.001))
    for eye, R in camera_poses(np.zeros(3), 0.1, 6, np.random.default_rng(0)):
        assert eye[2] > 0.1 and R[2, 2] < 0  # above the object, looking down


def test_deterministic_by_seed_and_noise():
    obj = make_instance("spatula.n.02", 1)
    a, la = fused_cloud(obj, seed=3)
    b, lb = fused_cloud(obj, seed=3)
    assert np.array_equal(a, b) and np.array_equal(la, lb)
    c, _ = fused_cloud(obj, seed=4)
    assert a.shape != c.shape or not np.allclose(a, c)
    with pytest.raises(ValueError):
        fused_cloud(obj, n_views=0)


def test_render_picture():
    img = render(make_instance("hammer.n.02", 0), size=64)
    assert img.shape == (64, 64, 3) and img.dtype == np.uint8
    assert (img < 250).any(axis=2).mean() > 0.03  # the object covers part of the picture
