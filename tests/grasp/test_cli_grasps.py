import json

import numpy as np
from click.testing import CliRunner

from cli.main import cli


def run(*args):
    return CliRunner().invoke(cli, ["grasps", *map(str, args)])


def test_sample_and_select(tmp_path, mug_npy):
    out = tmp_path / "g.npy"
    res = run("sample", mug_npy, "-n", 60, "--select", 12, "--seed", 1, "-o", out, "--quality-out", tmp_path / "q.npy", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["sampled"] == 60 and doc["saved"] == 12
    poses = np.load(out)
    assert poses.shape == (12, 4, 4) and np.load(tmp_path / "q.npy").shape == (12,)


def test_render_command(tmp_path, mug_npy):
    out = tmp_path / "g.npy"
    assert run("sample", mug_npy, "-n", 20, "-o", out).exit_code == 0
    np.save(tmp_path / "s.npy", np.linspace(0, 1, 20))
    res = run("render", mug_npy, out, "--scores", tmp_path / "s.npy", "-o", tmp_path / "v.png", "--backend", "matplotlib", "--size", 320, 240)
    assert res.exit_code == 0, res.output
    assert (tmp_path / "v.png").read_bytes()[:4] == b"\x89PNG"


def _one_line_error(res, text):
    assert res.exit_code != 0
    assert "Traceback" not in res.output
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert lines[-1].startswith("Error:") and text in lines[-1], res.output


def test_bad_inputs_give_one_line(tmp_path, mug_npy):
    _one_line_error(run("sample", tmp_path / "missing.npy", "-o", tmp_path / "g.npy"), "no such file")
    nan = tmp_path / "nan.npy"
    pts = np.load(mug_npy)
    pts[3] = np.nan
    np.save(nan, pts)
    _one_line_error(run("sample", nan, "-o", tmp_path / "g.npy"), "NaN")
    assert run("sample", nan, "-n", 5, "--drop-nan", "-o", tmp_path / "g.npy").exit_code == 0
    _one_line_error(run("sample", mug_npy, "--object", 0, "-o", tmp_path / "g.npy"), "--remove-plane")
    np.save(tmp_path / "bad.npy", np.zeros((3, 3)))
    _one_line_error(run("render", mug_npy, tmp_path / "bad.npy", "-o", tmp_path / "v.png"), "(K, 4, 4)")
    np.save(tmp_path / "s.npy", np.zeros(7))
    _one_line_error(run("render", mug_npy, tmp_path / "g.npy", "--scores", tmp_path / "s.npy", "-o", tmp_path / "v.png"), "scores for")
