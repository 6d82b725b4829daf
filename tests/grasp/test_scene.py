import numpy as np
import pytest

from grasp.errors import CloudError, CloudFileError
from grasp.scene import cluster, extract_object, load_cloud, pick_object, remove_plane, save_cloud, validate_cloud, voxel_downsample


def _table_scene(rng):
    table = np.column_stack([rng.uniform(-0.4, 0.4, 6000), rng.uniform(-0.4, 0.4, 6000), rng.normal(0, 0.0005, 6000)])
    big = rng.normal(size=(1500, 3))
    big = 0.05 * big / np.linalg.norm(big, axis=1, keepdims=True) + [0.15, 0.0, 0.06]
    small = rng.uniform(-0.02, 0.02, size=(600, 3)) + [-0.2, 0.1, 0.03]
    return np.vstack([table, big, small]), big, small


def test_table_removal_and_object_choice():
    rng = np.random.default_rng(0)
    scene, big, small = _table_scene(rng)
    rest, plane = remove_plane(scene, seed=0)
    assert plane is not None and abs(abs(plane[2]) - 1) < 1e-2
    assert len(rest) == pytest.approx(len(big) + len(small), abs=30)
    groups = cluster(rest, eps=0.02)
    assert [len(g) for g in groups][:2] == sorted([len(g) for g in groups][:2], reverse=True)
    largest = pick_object(rest, groups)
    assert np.allclose(largest[:, :3].mean(0), [0.15, 0, 0.06], atol=0.01)
    second = pick_object(rest, groups, index=1)
    assert np.allclose(second.mean(0), [-0.2, 0.1, 0.03], atol=0.01)
    boxed = pick_object(rest, groups, bbox=[-0.3, 0.0, 0.0, -0.1, 0.2, 0.1])
    assert len(boxed) == pytest.approx(len(small), abs=30)
    obj, info = extract_object(scene, voxel=0.004, eps=0.02)
    assert info.n_after_voxel < info.n_input and info.plane is not None and info.n_object == len(obj)
    with pytest.raises(CloudError, match="out of range"):
        pick_object(rest, groups, index=7)
    with pytest.raises(CloudError, match="inside the bounding box"):
        pick_object(rest, groups, bbox=[5, 5, 5, 6, 6, 6])


def test_table_plane_is_the_same_on_every_run():
    """RANSAC with the call's seed, then refits until the inliers settle: the plane, bit for bit,
    whatever the process did before (open3d's threaded RANSAC drew differently from run to run)."""
    from grasp.scene import ransac_plane, refine_plane

    rng = np.random.default_rng(3)
    scene, _, _ = _table_scene(rng)
    tilt = np.array([[1, 0, 0], [0, np.cos(0.2), -np.sin(0.2)], [0, np.sin(0.2), np.cos(0.2)]])
    scene = scene @ tilt.T + [0.0, 0.0, 0.7]
    runs = [remove_plane(scene, seed=0, keep_above=0.003) for _ in range(3)]
    for rest, plane in runs[1:]:
        assert np.array_equal(plane, runs[0][1]) and np.array_equal(rest, runs[0][0])
    plane = runs[0][1]
    assert np.allclose(plane[:3], tilt @ [0, 0, 1], atol=2e-3) and plane @ [0, 0, 0.7, 1] == pytest.approx(0, abs=2e-3)
    model, inliers = ransac_plane(scene, 0.005, 200, seed=1)
    assert len(inliers) >= 5900 and abs(model[:3] @ plane[:3]) > 0.999
    # refits from two different starts settle on the same plane
    a = refine_plane(scene, model, 0.005)
    b = refine_plane(scene, -(model + [0.0, 0.002, 0.0, 0.001]), 0.005)
    assert np.array_equal(a, -b) or np.array_equal(a, b)


def test_all_planar_cloud_is_rejected():
    rng = np.random.default_rng(1)
    flat = np.column_stack([rng.uniform(-0.3, 0.3, 3000), rng.uniform(-0.3, 0.3, 3000), np.zeros(3000)])
    with pytest.raises(CloudError, match="lie on one plane"):
        remove_plane(flat)


@pytest.mark.parametrize(
    "cloud, message",
    [
        (np.zeros((0, 3)), "empty"),
        (np.zeros((10, 3)), "at least"),
        (np.zeros((100, 4)), r"\(N, 3\) or \(N, 6\)"),
        (np.array([["a", "b", "c"]] * 60), "numeric"),
    ],
)
def test_validate_rejects(cloud, message):
    with pytest.raises(CloudError, match=message):
        validate_cloud(cloud)


def test_nan_rows_fail_or_drop():
    pts = np.random.default_rng(2).normal(size=(100, 3))
    pts[:5, 1] = np.nan
    with pytest.raises(CloudError, match="5 of 100 points"):
        validate_cloud(pts)
    assert len(validate_cloud(pts, drop_nonfinite=True)) == 95


@pytest.mark.parametrize("suffix", [".npy", ".xyz", ".ply", ".pcd"])
def test_file_roundtrip(tmp_path, suffix):
    rng = np.random.default_rng(3)
    cloud = np.hstack([rng.uniform(0, 0.1, (200, 3)), rng.integers(0, 256, (200, 3)).astype(float)])
    path = save_cloud(tmp_path / f"c{suffix}", cloud)
    back = load_cloud(path)
    assert back.shape == (200, 6)
    assert np.allclose(back[:, :3], cloud[:, :3], atol=1e-5)
    assert np.allclose(back[:, 3:], cloud[:, 3:], atol=1.0)


def test_bad_files(tmp_path):
    with pytest.raises(CloudFileError, match="no such file"):
        load_cloud(tmp_path / "missing.ply")
    with pytest.raises(CloudFileError, match="unknown cloud format"):
        load_cloud(tmp_path / "cloud.obj")
    junk = tmp_path / "junk.npy"
    junk.write_text("not numpy")
    with pytest.raises(CloudFileError, match="cannot read"):
        load_cloud(junk)
    empty = tmp_path / "empty.ply"
    empty.write_text("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n")
    with pytest.raises(CloudError):
        load_cloud(empty)


def test_voxel_downsample_keeps_colours():
    rng = np.random.default_rng(4)
    cloud = np.hstack([rng.uniform(0, 0.1, (5000, 3)), np.full((5000, 3), 200.0)])
    down = voxel_downsample(cloud, 0.01)
    assert down.shape[1] == 6 and len(down) <= 11**3 and np.allclose(down[:, 3:], 200.0)
    with pytest.raises(CloudError, match="positive"):
        voxel_downsample(cloud, 0.0)
