"""POST /v1/grasps on a real service with a small trained model: the ranked grasps `tog infer` writes."""
from __future__ import annotations

import json
import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest

from tests.service.helpers import ROOT, TogServer

PARAMS = "task=pour&object=mug&candidates=120&keep=20&seed=3"


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    from grasp.data import procedural
    from grasp.experiments.config import RunConfig
    from grasp.experiments.train import run

    base = tmp_path_factory.mktemp("serve-grasps")
    data = procedural.make(base / "ds", preset="tiny", progress=False)
    out = base / "run"
    run(RunConfig(model="gcngrasp", preset="tiny", split="instance", epochs=1, batch_size=8, train_samples=32,
                  data=str(data)), out, progress=False)
    return out


@pytest.fixture(scope="module")
def capture(tmp_path_factory) -> Path:
    from grasp.objects.catalog import make_instance
    from grasp.objects.views import tabletop_scene

    cloud, _ = tabletop_scene(make_instance("mug.n.04", 7), seed=7)
    path = tmp_path_factory.mktemp("capture") / "scene.npy"
    np.save(path, cloud)
    return path


def _multipart(field: str, filename: str, payload: bytes, fields: dict) -> tuple[bytes, str]:
    boundary = uuid.uuid4().hex
    parts = [f"--{boundary}\r\nContent-Disposition: form-data; name=\"{k}\"\r\n\r\n{v}\r\n".encode()
             for k, v in fields.items()]
    parts.append(f"--{boundary}\r\nContent-Disposition: form-data; name=\"{field}\"; filename=\"{filename}\"\r\n"
                 "Content-Type: application/octet-stream\r\n\r\n".encode() + payload + b"\r\n")
    return b"".join(parts) + f"--{boundary}--\r\n".encode(), f"multipart/form-data; boundary={boundary}"


def test_grasps_equal_what_tog_infer_writes(trained, capture, tmp_path):
    out = tmp_path / "infer"
    r = subprocess.run([sys.executable, "-m", "cli.main", "infer", str(capture), "--task", "pour", "--object", "mug",
                        "--checkpoint", str(trained), "-n", "120", "--keep", "20", "--seed", "3", "--no-render",
                        "--quiet", "-o", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    expected = json.loads((out / "grasps.json").read_text())
    s = TogServer(None, "--checkpoint", str(trained), "--max-cloud", str(50 << 20))
    try:
        status, headers, body = s.request("POST", f"/v1/grasps?{PARAMS}", capture.read_bytes(),
                                          headers={"Content-Type": "application/x-npy"}, timeout=600)
        assert status == 200, body[:2000]
        doc = json.loads(body)
        assert (doc["task"], doc["object_class"], doc["frame"]) == ("pour", "mug.n.04", "input")
        assert len(doc["grasps"]) == 20 and [g["rank"] for g in doc["grasps"]] == list(range(1, 21))
        assert np.allclose([g["score"] for g in doc["grasps"]], [g["score"] for g in expected["grasps"]], atol=1e-6)
        assert np.allclose([g["pose"] for g in doc["grasps"]], [g["pose"] for g in expected["grasps"]], atol=1e-6)
        assert doc["graph"]["version"] == s.version() and doc["graph"]["digest"] == expected["graph"]["digest"]
        # the same cloud as a .ply file in a multipart form
        from grasp.scene import save_cloud

        ply = tmp_path / "scene.ply"
        save_cloud(ply, np.load(capture))
        body, ctype = _multipart("cloud", "scene.ply", ply.read_bytes(),
                                 {"task": "pour", "object": "mug.n.04"})
        status, _, raw = s.request("POST", "/v1/grasps?candidates=120&keep=20&seed=3", body,
                                   headers={"Content-Type": ctype}, timeout=600)
        assert status == 200, raw[:2000]
        assert json.loads(raw)["grasps"][0]["rank"] == 1
        # bad input
        assert s.request("POST", f"/v1/grasps?{PARAMS}", b"not a cloud",
                         headers={"Content-Type": "application/x-npy"})[0] in (400, 422)
        status, _, raw = s.request("POST", "/v1/grasps?task=pour&object=teapot", capture.read_bytes(),
                                   headers={"Content-Type": "application/x-npy"}, timeout=600)
        assert status == 422 and "add-class" in json.loads(raw)["error"]
        assert s.request("POST", f"/v1/grasps?{PARAMS}", b"x", headers={"Content-Type": "image/png"})[0] == 415
        assert "/tmp/tog-grasps" not in s.output()
    finally:
        s.stop()


def test_cloud_limit_is_413(trained, capture):
    s = TogServer(None, "--checkpoint", str(trained), "--max-cloud", "1000")
    try:
        status, _, raw = s.request("POST", f"/v1/grasps?{PARAMS}", capture.read_bytes(),
                                   headers={"Content-Type": "application/x-npy"})
        assert status == 413 and "1000 bytes" in json.loads(raw)["error"]
    finally:
        s.stop()
