"""`tog infer` on generated captures: a synthetic object on a table plane in a random pose."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grasp.objects.catalog import make_instance
from grasp.objects.views import tabletop_scene

ROOT = Path(__file__).resolve().parents[2]
TOG = [sys.executable, "-m", "cli.main"]


def tog(*args):
    return subprocess.run(TOG + [str(a) for a in args], cwd=ROOT, capture_output=True, text=True)


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    from grasp.data import procedural
    from grasp.experiments.config import RunConfig
    from grasp.experiments.train import run

    base = tmp_path_factory.mktemp("infer")
    data = procedural.make(base / "ds", preset="tiny", progress=False)
    out = base / "run"
    run(RunConfig(model="gcngrasp", preset="tiny", split="instance", epochs=1, batch_size=8, train_samples=32,
                  data=str(data)), out, progress=False)
    return out


def scene(path: Path, synset="mug.n.04", seed=7, millimetres=False) -> tuple[Path, np.ndarray]:
    """An object on a 0.6 m table plane, turned and moved at random; returns the file and the pose."""
    cloud, pose = tabletop_scene(make_instance(synset, seed), seed=seed)
    if millimetres:
        cloud[:, :3] *= 1000
    np.save(path, cloud)
    return path, pose


def test_infer_end_to_end(trained, tmp_path):
    cloud, _ = scene(tmp_path / "scene.npy")
    out = tmp_path / "out"
    r = tog("infer", cloud, "--task", "pour", "--object", "mug", "--checkpoint", trained, "-o", out, "--quiet",
            "-n", "200", "--keep", "30")
    assert r.returncode == 0, r.stderr[-2000:]
    doc = json.loads((out / "grasps.json").read_text())
    assert doc["task"] == "pour" and doc["object_class"] == "mug.n.04" and doc["frame"] == "input"
    scores = [g["score"] for g in doc["grasps"]]
    assert len(scores) == 30 and scores == sorted(scores, reverse=True)
    poses = np.load(out / "grasps.npy")
    assert poses.shape == (30, 4, 4)
    pts = np.load(cloud)[:, :3]
    obj = pts[pts[:, 2] > 0.01]
    # every grasp sits on the object in the input frame (not on the table, not at the origin)
    d = np.linalg.norm(obj[None, :, :] - poses[:, None, :3, 3], axis=-1).min(axis=1)
    assert d.max() < 0.08
    assert (out / "view.png").stat().st_size > 5000
    assert doc["graph"]["nodes"] == 155 and set(doc["timings_s"]) >= {"load", "segmentation", "sampling", "scoring"}


def single_view(path: Path, synset="mug.n.04", seed=3) -> tuple[Path, np.ndarray]:
    """One camera's capture of an object on a table (the table's returns kept); returns the file and the camera."""
    from grasp.objects.views import cast_on_table

    mesh = make_instance(synset, seed).mesh
    verts = np.asarray(mesh.vertices).copy()
    verts[:, 2] -= verts[:, 2].min()
    pts, _, eyes = cast_on_table(verts, np.asarray(mesh.triangles), np.asarray(mesh.triangle_normals),
                                   np.random.default_rng(seed))
    near = np.linalg.norm(pts[:, :2] - verts[:, :2].mean(0), axis=1) < 0.3
    np.save(path, pts[near])
    return path, eyes[0]


def test_infer_with_the_camera_centre(trained, tmp_path):
    cloud, eye = single_view(tmp_path / "view.npy")
    runs = {}
    for name, extra in (("camera", ["--camera", *eye]), ("none", [])):
        out = tmp_path / name
        r = tog("infer", cloud, "--task", "pour", "--object", "mug", "--checkpoint", trained, "-o", out, "--quiet",
                "-n", "120", "--keep", "20", "--no-render", *extra)
        assert r.returncode == 0, r.stderr[-2000:]
        runs[name] = np.load(out / "grasps.npy")
    pts = np.load(cloud)
    obj = pts[pts[:, 2] > 0.005]
    for poses in runs.values():
        assert len(poses) == 20
        d = np.linalg.norm(obj[None, :, :] - poses[:, None, :3, 3], axis=-1).min(axis=1)
        assert d.max() < 0.08
    # the camera completes the hidden side and bounds the hands: other candidates than without it
    assert runs["camera"].shape != runs["none"].shape or not np.allclose(runs["camera"], runs["none"])


def test_bad_input_is_one_clear_line(trained, tmp_path):
    empty = tmp_path / "empty.npy"
    np.save(empty, np.zeros((0, 3)))
    nan = tmp_path / "nan.npy"
    arr = np.random.default_rng(0).normal(size=(500, 3)) * 0.05
    arr[3] = np.nan
    np.save(nan, arr)
    flat = tmp_path / "flat.npy"
    np.save(flat, np.c_[np.random.default_rng(0).uniform(-0.3, 0.3, (3000, 2)), np.zeros(3000)])
    mm, _ = scene(tmp_path / "mm.npy", millimetres=True)
    ok, _ = scene(tmp_path / "ok.npy")
    cases = [
        ([empty, "--task", "pour", "--object", "mug"], "empty"),
        ([nan, "--task", "pour", "--object", "mug"], "NaN"),
        ([flat, "--task", "pour", "--object", "mug"], ""),
        ([mm, "--task", "pour", "--object", "mug"], "millimetres"),
        ([ok, "--task", "teleport", "--object", "mug"], "unknown task"),
        ([ok, "--task", "pour", "--object", "corkscrew"], "kg add-class corkscrew"),
        ([ok, "--task", "pour", "--object", "mug", "--camera", "0", "nan", "0.5"], "three finite numbers"),
        ([ok, "--task", "pour", "--object", "mug", "--camera", "0", "0", "0.5", "--no-table"], "needs the table"),
    ]
    for args, expected in cases:
        r = tog("infer", *args, "--checkpoint", trained, "-o", tmp_path / "o", "--quiet", "--no-render")
        assert r.returncode != 0, args
        assert expected.lower() in r.stderr.lower(), (args, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_an_added_class_works_without_retraining(trained, tmp_path):
    my = tmp_path / "my.ttl"
    assert tog("--kg", my, "kg", "init").returncode == 0
    r = tog("--kg", my, "kg", "add-class", "beaker.n.02")
    assert r.returncode == 0, r.stderr
    cloud, _ = scene(tmp_path / "scene.npy", synset="cup.n.01")
    r = tog("--kg", my, "infer", cloud, "--task", "pour", "--object", "beaker.n.02", "--checkpoint", trained,
            "-o", tmp_path / "out", "--quiet", "-n", "150", "--keep", "20", "--no-render")
    assert r.returncode == 0, r.stderr[-2000:]
    doc = json.loads((tmp_path / "out" / "grasps.json").read_text())
    assert doc["object_class"] == "beaker.n.02" and doc["graph"]["nodes"] == 156


def test_loading_and_scoring_leave_autograd_on_and_training_unimported(trained):
    """Inference builds and loads the run's model without importing training or switching autograd off."""
    code = (
        "import sys, numpy as np, torch\n"
        "from grasp.infer import load_model\n"
        "model, cfg, adj, g = load_model(sys.argv[1])\n"
        "s = model.score(np.random.default_rng(0).normal(size=(300, 3)) * 0.05, np.eye(4)[None], 'pour', 'mug')\n"
        "print(torch.is_grad_enabled(), 'grasp.experiments.train' in sys.modules, s.shape, model.training)\n"
    )
    r = subprocess.run([sys.executable, "-c", code, str(trained)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["True", "False", "(1,)", "False"], r.stdout


def test_support_features_are_measured_against_the_table_not_the_inputs_z(tmp_path):
    """A capture in a camera frame (the table's normal along -y there): infer scores with the table's normal as up."""
    from grasp.data import procedural
    from grasp.experiments.config import RunConfig
    from grasp.experiments.train import run
    from grasp.infer import infer, load_model

    data = procedural.make(tmp_path / "ds", preset="tiny", progress=False)
    out = tmp_path / "run"
    run(RunConfig(model="gcngrasp", preset="tiny", split="instance", epochs=1, batch_size=8, train_samples=32,
                  data=str(data), support_features=True), out, progress=False)
    path, _ = scene(tmp_path / "scene.npy")
    pts = np.load(path)
    turn = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]).T  # up (+z) -> -y
    pts[:, :3] = pts[:, :3] @ turn.T
    res = infer(pts, "pour", "mug", run_dir=out, n_candidates=120, n_scored=20, progress=False)
    model = load_model(out)[0]
    assert model.cfg.support_features and not res.warnings
    up = model.score(res.object_cloud, res.poses, res.task, res.object_class, up=turn @ [0, 0, 1])
    z_up = model.score(res.object_cloud, res.poses, res.task, res.object_class)  # the input's +z: wrong here
    err_table, err_z = np.abs(res.scores - up).max(), np.abs(res.scores - z_up).max()
    assert err_table * 100 < err_z  # (a model of one tiny epoch reads them faintly: 1e-4 apart, 6e-8 from the table's)
