import numpy as np
import open3d as o3d
import pytest

from grasp.geometry import pose_from_axes
from grasp.mesh_checks import MeshChecker


@pytest.fixture(scope="module")
def rod_checker():
    # a 3 cm thick vertical cylinder, 20 cm tall, centred at the origin
    rod = o3d.geometry.TriangleMesh.create_cylinder(0.015, 0.2, resolution=64, split=8)
    return MeshChecker(rod, n_surface=40_000)


def test_side_grasp_around_a_rod_is_good(rod_checker):
    pose = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])  # fingers either side
    res = rod_checker.check(pose)
    assert res.collision_free[0] and res.antipodal[0] and res.contact_part[0] == 0


def test_hand_through_the_rod_collides(rod_checker):
    pose = pose_from_axes([0.0, 0.07, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])  # a finger inside the rod
    assert not rod_checker.check(pose).collision_free[0]
    pose = pose_from_axes([0.06, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])  # palm inside the rod
    assert not rod_checker.check(pose).collision_free[0]


def test_tilted_closing_is_not_antipodal(rod_checker):
    # closing axis 45 degrees off the rod's cross-section: contact normals leave the 20 degree cone
    pose = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0])
    res = rod_checker.check(pose)
    assert not res.antipodal[0] and not res.antipodal_facet[0] and not res.antipodal_mean[0]


def test_empty_hand_is_not_antipodal(rod_checker):
    pose = pose_from_axes([0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    res = rod_checker.check(pose)
    assert res.collision_free[0] and not res.antipodal[0] and res.contact_part[0] == -1


def test_box_faces_and_edges():
    box = o3d.geometry.TriangleMesh.create_box(0.03, 0.03, 0.2).translate([-0.015, -0.015, -0.1])
    checker = MeshChecker(box, n_surface=40_000)
    square = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    diagonal = pose_from_axes([0.0, 0.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0])
    tilted = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0])  # 45 degrees off the faces
    res = checker.check(np.stack([square, diagonal, tilted]))
    # across the diagonal each pad's band holds two faces whose normals are 45 degrees off: the
    # facet rule refuses it; by the mean rule it hangs on how the samples fall on the two faces
    # (a rigid pad on an edge has its own normal for the contact's), so it is not asserted
    assert res.antipodal_facet.tolist() == [True, False, False]
    assert res.antipodal_mean[[0, 2]].tolist() == [True, False]
    assert res.antipodal.tolist() == res.antipodal_mean.tolist() and res.rule == "mean"
    assert MeshChecker(box, n_surface=40_000, rule="facet").check(diagonal).antipodal.tolist() == [False]
    with pytest.raises(ValueError, match="unknown antipodal rule"):
        MeshChecker(box, rule="nope")


def test_the_facet_rule_refuses_every_thin_edge():
    # a smooth rod of radius r closed on exactly across: the first-touch band (0.25 mm deep)
    # spans acos(1 - 0.25 / r) either side of the extreme, more than twice the 20 degree cone
    # under r = 1.07 mm; the mean normal is the closing axis whatever r
    straight = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    tilted = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, np.tan(np.radians(30.0))])
    for radius, facet in ((0.0008, False), (0.0015, True)):
        rod = o3d.geometry.TriangleMesh.create_cylinder(radius, 0.2, resolution=256, split=8)
        res = MeshChecker(rod, n_surface=int(rod.get_surface_area() / 1e-8)).check(np.stack([straight, tilted]))
        assert res.antipodal_facet.tolist() == [facet, False], radius
        assert res.antipodal_mean.tolist() == [True, False], radius


def test_the_mean_normal_rule_forgives_scattered_facets_but_not_a_tilt(rod_checker):
    straight = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    tilted = pose_from_axes([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0])
    smooth = rod_checker.check(np.stack([straight, tilted]))
    assert smooth.antipodal_facet.tolist() == [True, False] and smooth.antipodal_mean.tolist() == [True, False]
    # the same rod with its vertices jittered along the radius, as a scan resolves a thin edge:
    # facet normals scatter by tens of degrees about the radial direction
    rod = o3d.geometry.TriangleMesh.create_cylinder(0.015, 0.2, resolution=96, split=80)
    v = np.asarray(rod.vertices)
    side = np.abs(np.abs(v[:, 2]) - 0.1) > 1e-9
    radial = np.zeros_like(v)
    radial[:, :2] = v[:, :2] / np.maximum(np.linalg.norm(v[:, :2], axis=1, keepdims=True), 1e-12)
    v[side] += radial[side] * np.random.default_rng(0).normal(0.0, 0.0005, side.sum())[:, None]
    rod.vertices = o3d.utility.Vector3dVector(v)
    rough = MeshChecker(rod, n_surface=40_000).check(np.stack([straight, tilted]))
    assert not rough.antipodal_facet[0] and rough.antipodal_mean[0]
    assert not rough.antipodal_mean[1]
