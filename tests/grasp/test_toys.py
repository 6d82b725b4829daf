import numpy as np
import pytest

from grasp.errors import UnknownObjectError
from grasp.objects.mesh import part_areas, sample_cloud
from grasp.objects.toys import KINDS, make_object


@pytest.mark.parametrize("kind", KINDS)
def test_objects_are_labelled_closed_solids(kind):
    mesh, labels, names = make_object(kind, seed=1)
    assert labels.shape == (len(mesh.triangles),)
    assert set(np.unique(labels)) == set(range(len(names)))
    assert np.all(part_areas(mesh, labels, len(names)) > 0)
    comp, _, _ = mesh.cluster_connected_triangles()
    import open3d as o3d

    comp = np.asarray(comp)
    for c in range(comp.max() + 1):
        sub = o3d.geometry.TriangleMesh(mesh.vertices, o3d.utility.Vector3iVector(np.asarray(mesh.triangles)[comp == c]))
        sub.remove_unreferenced_vertices()
        assert sub.is_watertight() and sub.get_volume() > 0


def test_seed_changes_dimensions_and_sampling_is_deterministic():
    a, _, _ = make_object("mug", seed=0)
    b, _, _ = make_object("mug", seed=1)
    assert not np.allclose(np.ptp(np.asarray(a.vertices), 0), np.ptp(np.asarray(b.vertices), 0))
    p1, t1 = sample_cloud(a, 500, seed=3)
    p2, t2 = sample_cloud(a, 500, seed=3)
    assert np.array_equal(p1, p2) and np.array_equal(t1, t2)
    assert not np.array_equal(p1, sample_cloud(a, 500, seed=4)[0])


def test_unknown_kind():
    with pytest.raises(UnknownObjectError, match="choose one of"):
        make_object("teapot")
