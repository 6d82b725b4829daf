import numpy as np
import pytest

from grasp.errors import CloudError, NoGraspsError
from grasp.geometry import is_valid_pose, positions
from grasp.mesh_checks import MeshChecker
from grasp.sampler import sample_grasps, select

# the mesh checks below use the facet rule, the stricter of the two (grasp.mesh_checks): the
# procedural meshes are smooth and their parts thick, so it is the sampler's answer it judges


def test_shapes_quality_and_unpacking(mug_grasps):
    poses, quality = mug_grasps
    assert poses.shape == (150, 4, 4) and quality.shape == (150,)
    assert is_valid_pose(poses).all()
    assert np.all((quality >= 0) & (quality <= 1))
    assert set(mug_grasps.timings) >= {"normals", "frames", "collision", "antipodal", "total"}


def test_deterministic_per_seed(mug):
    a = sample_grasps(mug[3], n=40, seed=5)
    b = sample_grasps(mug[3], n=40, seed=5)
    c = sample_grasps(mug[3], n=40, seed=6)
    assert np.array_equal(a.poses, b.poses)
    assert not np.array_equal(a.poses, c.poses)


def test_grasps_hold_the_object_and_pass_the_mesh_check(mug, mug_grasps):
    mesh, labels, names, pts, _ = mug
    result = MeshChecker(mesh, labels, n_surface=60_000, rule="facet").check(mug_grasps.poses)
    assert result.collision_free.mean() >= 0.95
    assert result.antipodal.mean() >= 0.85
    # grasp centres lie within reach of the object's surface, not far away
    d = np.linalg.norm(positions(mug_grasps.poses)[:, None] - pts[None], axis=2).min(1)
    assert d.max() < 0.07


def test_thin_blade_gets_grasps():
    from grasp.objects.mesh import sample_cloud
    from grasp.objects.toys import make_object

    mesh, labels, names = make_object("knife", seed=0)
    pts, tri = sample_cloud(mesh, 4096, seed=0)
    res = sample_grasps(pts, n=300, seed=0)
    part = MeshChecker(mesh, labels, n_surface=60_000).check(res.poses).contact_part
    assert (part == names.index("blade")).sum() >= 10


def test_select_spreads_grasps(mug_grasps):
    poses = mug_grasps.poses
    idx = select(poses, 10)
    assert len(idx) == 10 == len(set(idx.tolist()))
    pos = positions(poses)

    def min_gap(ii):
        d = np.linalg.norm(pos[ii][:, None] - pos[ii][None], axis=2)
        return d[np.triu_indices(len(ii), 1)].min()

    rand = np.random.default_rng(0).choice(len(poses), 10, replace=False)
    assert min_gap(idx) > min_gap(rand)
    assert len(select(poses, 1000)) == len(poses)


def test_bad_clouds_raise_clear_errors(mug):
    pts = mug[3]
    with pytest.raises(CloudError, match="NaN"):
        sample_grasps(np.vstack([pts, [[np.nan, 0, 0]]]), n=5)
    with pytest.raises(CloudError, match="at least"):
        sample_grasps(pts[:10], n=5)
    with pytest.raises(CloudError, match=r"\(N, 3\)"):
        sample_grasps(pts[:, :2], n=5)
    with pytest.raises(CloudError, match="metres"):
        sample_grasps(pts * 1000, n=5)
    with pytest.raises(ValueError):
        sample_grasps(pts, n=0)


def test_rgb_columns_accepted(mug):
    pts = mug[3]
    rgb = np.hstack([pts, np.full((len(pts), 3), 128.0)])
    assert np.array_equal(sample_grasps(rgb, n=10, seed=1).poses, sample_grasps(pts, n=10, seed=1).poses)


def test_object_too_big_for_the_hand_has_no_grasps():
    # a solid 40 cm cube: wider than the 14 cm opening everywhere
    from grasp.objects.mesh import sample_cloud
    import open3d as o3d

    cube = o3d.geometry.TriangleMesh.create_box(0.4, 0.4, 0.4)
    pts, _ = sample_cloud(cube, 3000, seed=0)
    with pytest.raises(NoGraspsError):
        sample_grasps(pts, n=20, seed=0)


def test_stage_timings_account_for_the_total(mug_grasps):
    from grasp.sampler import STAGES

    t = mug_grasps.timings
    assert set(STAGES) <= set(t)
    assert abs(sum(t[s] for s in STAGES) - t["total"]) < 0.02 * t["total"] + 1e-3


def test_refined_normals_keep_the_face_of_a_thin_plate():
    # a 2 mm plate: plain k-NN normals mix both faces, the refined ones stay on +-z
    from scipy.spatial import cKDTree

    from grasp.sampler import estimate_normals, refine_normals
    from grasp.objects.mesh import sample_cloud
    import open3d as o3d

    plate = o3d.geometry.TriangleMesh.create_box(0.08, 0.05, 0.002)
    pts, tri = sample_cloud(plate, 3000, seed=0)
    tn = np.asarray(plate.compute_triangle_normals().triangle_normals)[tri]
    big = np.abs(tn[:, 2]) > 0.99  # points on the two large faces
    refined = refine_normals(pts, estimate_normals(pts, 20), cKDTree(pts))
    err = np.degrees(np.arccos(np.clip(np.abs(np.sum(refined * tn, axis=1)), 0, 1)))[big]
    assert np.median(err) < 5.0


def test_bad_config_rejected():
    from grasp.sampler import SamplerConfig

    with pytest.raises(ValueError):
        SamplerConfig(hand_axes=("sideways",))
    with pytest.raises(ValueError):
        SamplerConfig(batch_seeds=0)
    with pytest.raises(ValueError):
        SamplerConfig(palm_margin=-0.001)
    with pytest.raises(ValueError, match="screen_stride"):
        SamplerConfig(screen_stride=0)


def test_projection_matches_matmul():
    # the sampler projects clouds without BLAS (a threaded BLAS stalls on a loaded machine)
    from grasp.sampler.ragged import project as _project

    rng = np.random.default_rng(0)
    axes = rng.normal(size=(7, 3)).astype(np.float32)
    pts = rng.normal(size=(500, 3)).astype(np.float32)
    assert np.allclose(_project(axes, np.ascontiguousarray(pts.T)), axes @ pts.T, atol=1e-5)


def test_saucepan_grasps_clear_the_rim():
    # a pan's palm face meets its rim and its wall-bottom corner between the cloud's points: the
    # wider palm and height margins keep >= 95% of the grasps collision-free and antipodal
    from grasp.objects.catalog import make_instance
    from grasp.objects.mesh import sample_cloud

    obj = make_instance("saucepan.n.01", 0)
    pts, _ = sample_cloud(obj.mesh, 4096, seed=0)
    res = sample_grasps(pts, n=600, seed=0)
    check = MeshChecker(obj.mesh, obj.triangle_labels, n_surface=100_000, seed=0, rule="facet").check(res.poses)
    assert check.good.mean() >= 0.95
    assert np.all(np.bincount(check.contact_part[check.contact_part >= 0], minlength=len(obj.part_names)) > 0)


def test_mug_handle_gets_grasps():
    # the handle is a 5-6.5 mm tube in front of the body: the deepest hand closes on the body, the
    # shallower ones (SamplerConfig.shallow_tips) and coverage-first seeds must reach the handle
    from grasp.objects.mesh import sample_cloud
    from grasp.objects.toys import make_object

    mesh, labels, names = make_object("mug", seed=1)
    pts, _ = sample_cloud(mesh, 4096, seed=1)
    res = sample_grasps(pts, n=600, seed=1)
    check = MeshChecker(mesh, labels, n_surface=60_000, rule="facet").check(res.poses)
    on_handle = check.contact_part == names.index("handle")
    assert on_handle.sum() >= 5
    assert check.good[on_handle].mean() >= 0.9
    assert check.good.mean() >= 0.95
