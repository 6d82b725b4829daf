"""Error translation: project errors and a user's OS errors are one line; bugs keep their traceback."""
from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from cli.common import handle_errors
from cli.main import cli
from kg.errors import TogError

ROOT = Path(__file__).resolve().parents[2]
TOG = [sys.executable, "-m", "cli.main"]


def tog(*args, **env):
    return subprocess.run(TOG + [str(a) for a in args], cwd=ROOT, capture_output=True, text=True,
                          env=dict(os.environ, **env))


def failing(exc: BaseException) -> click.Command:
    """A command of the real ``tog`` group whose body raises ``exc`` (as a library call would)."""

    @click.command("fails")
    @handle_errors
    def fails():
        raise exc

    return fails


def invoke(exc: BaseException, *root_args: str, env=None):
    cli.add_command(failing(exc))
    try:
        return CliRunner().invoke(cli, [*root_args, "fails"], env=env)
    finally:
        cli.commands.pop("fails")


def one_line(result, text: str) -> None:
    assert result.exit_code == 1, (result.exit_code, result.output, result.exception)
    lines = result.output.strip().splitlines()
    assert lines == [f"Error: {text}"], result.output


def test_project_errors_are_one_line():
    one_line(invoke(TogError("bad input")), "bad input")


@pytest.mark.parametrize("exc, text", [
    (FileNotFoundError(errno.ENOENT, "No such file or directory", "/data/missing.npy"),
     "/data/missing.npy: No such file or directory"),
    (PermissionError(errno.EACCES, "Permission denied", "/root/out"), "/root/out: Permission denied"),
    (IsADirectoryError(errno.EISDIR, "Is a directory", "/tmp"), "/tmp: Is a directory"),
    (NotADirectoryError(errno.ENOTDIR, "Not a directory", "/etc/passwd/x"), "/etc/passwd/x: Not a directory"),
    (OSError(errno.ENOSPC, "No space left on device", "/full/disk.bin"), "/full/disk.bin: No space left on device"),
    (FileExistsError(errno.EEXIST, "File exists", "a.tmp", None, "b.ttl"), "a.tmp -> b.ttl: File exists"),
])
def test_a_users_os_errors_are_one_line_with_the_path(exc, text):
    one_line(invoke(exc), text)


@pytest.mark.parametrize("exc", [ValueError("a bug"), KeyError("k"), TypeError("t"), RuntimeError("r"),
                                 OSError(errno.EIO, "Input/output error"), ConnectionResetError("peer")])
def test_other_errors_propagate_as_the_bugs_they_are(exc):
    r = invoke(exc)
    assert r.exception is exc and r.exit_code == 1 and "Error:" not in r.output


@pytest.mark.parametrize("root_args, env", [(["--debug"], None), ([], {"TOG_DEBUG": "1"})])
def test_debug_shows_the_traceback_then_the_line(root_args, env):
    r = invoke(TogError("bad input"), *root_args, env=env)
    assert r.exit_code == 1 and "Traceback (most recent call last)" in r.output
    assert 'raise exc' in r.output and r.output.strip().splitlines()[-1] == "Error: bad input"


def test_debug_off_by_env_zero():
    one_line(invoke(TogError("bad input"), env={"TOG_DEBUG": "0"}), "bad input")


def test_end_to_end_one_line_and_debug_traceback(tmp_path):
    r = tog("kg", "affords", "mugg")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1 and lines[0].startswith("Error: unknown") and "mug.n.04" in lines[0]
    for r in (tog("--debug", "kg", "affords", "mugg"), tog("kg", "affords", "mugg", TOG_DEBUG="1")):
        assert r.returncode == 1 and "Traceback" in r.stderr and "UnknownNodeError" in r.stderr
        assert r.stderr.strip().splitlines()[-1].startswith("Error: unknown")
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    r = tog("kg", "export", "-o", blocker / "g.ttl")  # the folder to write into is a file
    assert r.returncode == 1 and r.stderr.strip().splitlines() == [f"Error: {blocker}: File exists"], r.stderr


def test_bad_run_folders_are_one_line(tmp_path):
    cases = {"not json": "not readable JSON", "[1, 2]": "not a run configuration",
             json.dumps({"epochs": "two"}): "epochs must be int", json.dumps({"model": "sgn_we"}): "unknown model"}
    for i, (text, expected) in enumerate(cases.items()):
        run = tmp_path / f"run{i}"
        run.mkdir()
        (run / "config.json").write_text(text)
        r = CliRunner().invoke(cli, ["eval", str(run)])
        assert r.exit_code == 1 and isinstance(r.exception, SystemExit), r.exception
        assert expected in r.output and len(r.output.strip().splitlines()) == 1, r.output
    r = CliRunner().invoke(cli, ["eval", str(tmp_path)])
    assert r.exit_code == 1 and "not a run folder (no config.json)" in r.output


def test_bad_option_values_are_usage_errors_not_tracebacks(tmp_path):
    for args in (["ablate", "--folds", "x-y", "-o", tmp_path], ["train", "--lr", "-1", "-o", tmp_path / "r"],
                 ["grasps", "render", tmp_path, tmp_path, "-o", tmp_path / "v.png", "--size", "0", "0"],
                 ["data", "stats", tmp_path, "--hist", tmp_path / "h.xyz"]):
        r = CliRunner().invoke(cli, [str(a) for a in args])
        assert r.exit_code == 2 and isinstance(r.exception, SystemExit) and "Error: Invalid value" in r.output, r.output


@pytest.mark.parametrize("module, args", [
    ("torch", ["train", "--preset", "tiny", "-o", "{tmp}/run"]),
    ("open3d", ["grasps", "sample", "{tmp}/cloud.npy", "-o", "{tmp}/g.npy"]),
])
def test_a_missing_optional_dependency_is_one_line(tmp_path, module, args):
    """As in a core install (kg + cli, no torch or open3d): the command names the extra to install."""
    import numpy as np

    np.save(tmp_path / "cloud.npy", np.random.default_rng(0).normal(size=(200, 3)) * 0.05)
    argv = [a.format(tmp=tmp_path) for a in args]
    code = (f"import sys; sys.modules[{module!r}] = None  # `import {module}` now fails as if not installed\n"
            f"from cli.main import main; main({argv!r})")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert r.stderr.strip().splitlines() == [
        f"Error: tog {' '.join(args[:2 if args[0] == 'grasps' else 1])} needs {module}, an optional dependency: "
        "pip install 'tog[grasp]'"]
