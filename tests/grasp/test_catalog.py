"""The shape catalog: every TaskGrasp class builds valid, part-labelled, varied instances."""
import numpy as np
import pytest

from grasp.objects.catalog import CATALOG, FAMILIES, ROLES, classes, draw_params, make_instance
from grasp.errors import UnknownObjectError

SEEDS = (0, 1)


@pytest.fixture(scope="module")
def built():
    return {(s, k): make_instance(s, k) for s in classes() for k in SEEDS}


def _components(mesh):
    import open3d as o3d

    comp, _, _ = mesh.cluster_connected_triangles()
    comp = np.asarray(comp)
    tris = np.asarray(mesh.triangles)
    for c in range(comp.max() + 1):
        sub = o3d.geometry.TriangleMesh(mesh.vertices, o3d.utility.Vector3iVector(tris[comp == c]))
        sub.remove_unreferenced_vertices()
        yield comp == c, sub


def test_catalog_covers_exactly_the_ontology_classes():
    import kg

    nodes = kg.open().data().nodes
    ontology = {n for n, x in nodes.items() if x.type == "class"}
    assert len(ontology) == 75
    assert set(CATALOG) == ontology
    assert {e.family for e in CATALOG.values()} == set(FAMILIES)


def test_every_class_builds_labelled_closed_solids(built):
    for (s, k), obj in built.items():
        mesh, lab = obj.mesh, obj.triangle_labels
        n = len(obj.part_names)
        assert lab.shape == (len(mesh.triangles),) and n == len(obj.part_roles) == len(obj.colours), s
        assert set(obj.part_roles) <= set(ROLES), s
        assert len(set(obj.part_names)) == n, s
        assert np.all(np.bincount(lab, minlength=n) > 0), f"{s}#{k}: a part without triangles"
        assert all(len(c) == 3 and all(0 <= x <= 255 for x in c) for c in obj.colours), s
        v, t = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
        assert np.isfinite(v).all(), s
        area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
        assert area.min() > 1e-10, f"{s}#{k}: degenerate triangles"
        assert abs(v[:, 2].min()) < 1e-9, f"{s}#{k}: not resting on z = 0"
        ext = v.max(0) - v.min(0)
        assert 0.04 < ext.max() < 0.5, f"{s}#{k}: implausible size {ext}"
        for _, sub in _components(mesh):
            assert sub.is_edge_manifold(allow_boundary_edges=False) and sub.is_vertex_manifold(), f"{s}#{k}"
            assert sub.is_watertight() and sub.get_volume() > 0, f"{s}#{k}: a component is not a closed solid"


def test_handles_fit_the_gripper(built):
    """Every handle part has a component thinner than the 0.14 m opening (most are 1-3 cm)."""
    for (s, k), obj in built.items():
        handles = obj.parts_with_role("handle")
        if not handles:
            continue
        v, t = np.asarray(obj.mesh.vertices), np.asarray(obj.mesh.triangles)
        thin = []
        for mask, _ in _components(obj.mesh):
            sel = mask & np.isin(obj.triangle_labels, handles)
            if sel.any():
                p = v[np.unique(t[sel])]
                p = p - p.mean(0)
                thin.append(np.ptp(p @ np.linalg.svd(p, full_matrices=False)[2].T, axis=0).min())
        assert min(thin) < 0.12, f"{s}#{k}: handle {min(thin):.3f} m thick"


def test_instances_of_a_class_differ_and_classes_differ(built):
    for s in classes():
        a, b = built[(s, 0)], built[(s, 1)]
        assert a.params != b.params, s
        ea, eb = (np.ptp(np.asarray(o.mesh.vertices), 0) for o in (a, b))
        assert not np.allclose(ea, eb, atol=1e-4), s
    sig = {}
    for s in classes():
        o = built[(s, 0)]
        key = (o.builder, o.part_names, tuple(np.round(np.ptp(np.asarray(o.mesh.vertices), 0), 3)))
        assert key not in sig, f"{s} looks exactly like {sig.get(key)}"
        sig[key] = s
    mug, knife = built[("mug.n.04", 0)], built[("knife.n.01", 0)]
    assert mug.family != knife.family and mug.part_names != knife.part_names


def test_deterministic_and_unknown_class():
    a, b = make_instance("ladle.n.01", 5), make_instance("ladle.n.01", 5)
    assert np.array_equal(np.asarray(a.mesh.vertices), np.asarray(b.mesh.vertices))
    assert a.colours == b.colours and a.params == b.params == draw_params("ladle.n.01", 5)
    with pytest.raises(UnknownObjectError, match="no synthetic shape.*mug.n.04"):
        make_instance("mug.n.09", 0)
    with pytest.raises(UnknownObjectError, match="75 classes"):
        make_instance("teapot.n.01", 0)


def test_importing_the_catalog_is_cheap():
    import subprocess
    import sys

    code = "import sys, grasp.objects.catalog; print('open3d' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
