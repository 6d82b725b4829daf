"""The reachability search (the ceiling of part coverage): contact pairs, hands about them, the cheap
filters that must never drop what the checker accepts, and a part with a good grasp found."""
from pathlib import Path

import numpy as np
import pytest

from grasp.geometry import DEFAULT_HAND
from tests.helpers import load_script

ROOT = Path(__file__).resolve().parents[2]


def _box_scene(size):
    import open3d as o3d

    box = o3d.geometry.TriangleMesh.create_box(*size)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(box.vertices, np.float32)),
                        o3d.core.Tensor(np.asarray(box.triangles, np.uint32)))
    return scene


def test_contact_pairs_cross_the_solid_along_the_normal_and_respect_the_opening():
    from grasp.realobjects.reachability import contact_pairs

    scene = _box_scene((0.1, 0.02, 0.05))  # 2 cm thick along y, 10 cm along x
    pts = np.array([[0.05, 0.02, 0.025], [0.1, 0.01, 0.025]])  # on the +y face, on the +x face
    nrm = np.array([[0, 1.0, 0], [1.0, 0, 0]])
    c, c_opp, y = contact_pairs(scene, pts, nrm, opening=0.14, cos_mu=np.cos(np.radians(20)))
    assert len(c) == 2
    assert np.allclose(c_opp, [[0.05, 0.0, 0.025], [0.0, 0.01, 0.025]], atol=1e-4)
    assert np.allclose(y, nrm, atol=1e-6)  # from the opposite contact to the first
    narrow = contact_pairs(scene, pts, nrm, opening=0.05, cos_mu=np.cos(np.radians(20)))[0]
    assert np.allclose(narrow, pts[:1])  # 10 cm across: wider than a 5 cm opening


def test_hands_about_a_pair_close_along_its_axis_with_the_pair_between_the_jaws():
    from grasp.realobjects.reachability import DEPTHS, HEIGHTS, hands_about

    c, c_opp = np.array([[0.0, 0.01, 0.1]]), np.array([[0.0, -0.01, 0.1]])
    P = hands_about(c, c_opp, np.array([[0, 1.0, 0]]), n_angles=6)
    assert P.shape == (6 * len(DEPTHS) * len(HEIGHTS), 4, 4)
    R = P[:, :3, :3]
    assert np.allclose(np.einsum("kji,kjl->kil", R, R), np.eye(3), atol=1e-9) and np.allclose(np.linalg.det(R), 1.0)
    assert np.allclose(R[:, :, 1], [0, 1.0, 0])  # the closing axis
    local = np.einsum("kji,kj->ki", R, np.array([0, 0, 0.1]) - P[:, :3, 3])  # the midpoint in each hand
    assert np.allclose(np.unique(np.round(local[:, 0], 6)), np.unique(np.round(DEPTHS, 6)))
    assert np.allclose(local[:, 1], 0) and np.allclose(np.unique(np.round(-local[:, 2], 6)), sorted(HEIGHTS))


def test_the_cheap_filters_never_drop_a_grasp_the_checker_accepts(knife, knife_capture, knife_checker):
    from scipy.spatial.transform import Rotation

    from grasp.realobjects.reachability import _above_table, _free_of

    rng = np.random.default_rng(0)
    P = np.zeros((3000, 4, 4))
    P[:, :3, :3] = Rotation.random(3000, random_state=1).as_matrix()
    P[:, :3, 3] = rng.uniform(-0.12, 0.12, (3000, 3)) + [0, 0, 0.1]
    P[:, 3, 3] = 1.0
    above = _above_table(P, DEFAULT_HAND, knife_checker.retreat)
    exact = knife_checker.table_free(P)
    assert 0.05 < exact.mean() < 0.95 and not (exact & ~above).any()
    local = np.linalg.inv(knife_capture.object_pose)[None] @ P  # mesh frame
    mesh = knife_checker.mesh
    sub = mesh.points[rng.choice(len(mesh.points), 2000, replace=False)]
    free = knife_checker.check(P, knife_capture.object_pose).mesh_free
    assert free.any() and not free.all() and not (free & ~_free_of(sub, local, DEFAULT_HAND)).any()


def test_the_knife_handle_is_reachable_with_a_grasp_the_checker_counts_on_it(knife, knife_capture, knife_checker):
    from grasp.realobjects.capture import tabletop_capture
    from grasp.realobjects.reachability import part_reachability, same_resting

    reach = part_reachability(knife_checker, knife_capture.object_pose, n_points=80, budget=200)
    assert [r.part for r in reach] == list(knife.part_names)
    handle = reach[knife.part_names.index("handle")]
    assert handle.reachable and 0 < handle.checked <= 200 and handle.filtered <= handle.candidates
    res = knife_checker.check(handle.witness[None], knife_capture.object_pose)
    assert res.good[0] and res.held_part[0] == knife.part_names.index("handle")
    other = tabletop_capture(knife, seed=3).object_pose  # another turn and place on the table
    assert same_resting(knife_capture.object_pose, other)
    tilted = other.copy()
    tilted[:3, :3] = tilted[:3, :3] @ _turn_about_x(0.3)
    assert not same_resting(knife_capture.object_pose, tilted)


def _turn_about_x(a):
    """``(3, 3)`` rotation by ``a`` radians about x."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def test_parts_the_sampler_covers_count_as_reachable_and_the_misses_are_named():
    bench = load_script(ROOT / "bench" / "bench_real_objects.py")
    ceiling = {"parts": {"handle": {"reachable": True}, "blade": {"reachable": False}, "tip": {"reachable": False}}}
    rows = [{"parts_covered": ["handle"]}, {"parts_covered": ["handle", "blade"]}, {"parts_covered": []}]
    bench.add_reachable_coverage(rows, ceiling)
    assert ceiling["unreachable"] == ["tip"] and ceiling["search_missed"] == ["blade"]
    assert [r["coverage_reachable"] for r in rows] == pytest.approx([0.5, 1.0, 0.0])
