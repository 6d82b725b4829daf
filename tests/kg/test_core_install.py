"""The core install (kg + cli + service, no grasp extra) in a fresh venv answers `tog kg affords`.

Real pip, real dependencies (from the configured index; pip's own cache makes a second run cheap).
Skipped only when pip cannot reach any package index.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("kg", "cli", "grasp", "service", "ontologies")  # what pyproject's package list ships

pytestmark = pytest.mark.slow


def _run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def test_core_install_runs_kg_queries_without_torch(tmp_path):
    # a copy of the sources, so that the build writes nothing into the working tree
    src = tmp_path / "src"
    src.mkdir()
    for name in SOURCES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env["TOG_CACHE_DIR"] = str(tmp_path / "cache")
    venv = tmp_path / "venv"
    r = _run([sys.executable, "-m", "venv", venv], env=env)
    assert r.returncode == 0, r.stderr
    py = venv / "bin" / "python"
    probe = _run([py, "-m", "pip", "download", "--no-deps", "-q", "-d", tmp_path / "probe", "click"], env=env)
    if probe.returncode != 0:
        pytest.skip("pip cannot reach a package index: " + (probe.stderr.strip().splitlines() or ["?"])[-1])
    r = _run([py, "-m", "pip", "install", "-q", "--no-compile", src], env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]

    # the core pulled in none of the grasp extra
    r = _run([py, "-c", "import importlib.util as u; print([m for m in ('torch', 'open3d', 'sentence_transformers')"
                        " if u.find_spec(m)])"], env=env, cwd=tmp_path)
    assert r.stdout.strip() == "[]", r.stdout + r.stderr
    tog = venv / "bin" / "tog"
    for _ in range(2):  # the first run compiles the records cache, the second reads it
        r = _run([tog, "kg", "affords", "mug.n.04"], env=env, cwd=tmp_path)
        assert (r.returncode, r.stdout) == (0, "drink, handover, pour, scoop\n"), r.stderr
    r = _run([tog, "kg", "used-for", "scoop"], env=env, cwd=tmp_path)
    assert r.returncode == 0 and "mug.n.04" in r.stdout.split(), r.stderr
