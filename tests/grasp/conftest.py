"""Shared synthetic objects for the grasp tests (built once per session, small clouds)."""
import numpy as np
import pytest


@pytest.fixture(scope="session")
def mug():
    from grasp.objects.mesh import sample_cloud
    from grasp.objects.toys import make_object

    mesh, labels, names = make_object("mug", seed=0)
    pts, tri = sample_cloud(mesh, 4096, seed=0)
    return mesh, labels, names, pts, tri


@pytest.fixture(scope="session")
def mug_grasps(mug):
    from grasp.sampler import sample_grasps

    return sample_grasps(mug[3], n=150, seed=0)


@pytest.fixture(scope="session")
def mug_npy(tmp_path_factory, mug):
    path = tmp_path_factory.mktemp("clouds") / "mug.npy"
    np.save(path, mug[3])
    return path
