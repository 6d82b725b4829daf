"""The procedural dataset's cache is keyed by a digest of what produced it."""
from __future__ import annotations

import ast
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from grasp.data import generator_identity as gi
from grasp.data import procedural
from kg.errors import TogError

ROOT = Path(__file__).resolve().parents[2]
PARAMS = {"format": 1, "preset": "tiny", "seed": 0}
VERSIONS = {"numpy": "1"}


def _digest(root: Path) -> str:
    return gi.generator_digest(PARAMS, root=root, versions=VERSIONS)


def test_the_generator_modules_are_followed_through_imports():
    mods = gi.generator_modules()
    assert "grasp.data.procedural" in mods and "grasp.data.rules" in mods and "grasp.data.annotate" in mods
    assert any("sampler" in m for m in mods) and any("views" in m for m in mods)
    # training and models do not make the data
    assert not [m for m in mods if m.startswith(("grasp.model", "grasp.experiments"))]


def test_every_module_a_build_runs_is_covered():
    code = (
        "import sys, tempfile\nfrom pathlib import Path\nfrom grasp.data import procedural\n"
        "plan = procedural.object_plan(procedural.PRESETS['tiny'], 0)[0]\n"
        "out = Path(tempfile.mkdtemp())\n"
        "(out / 'taskgrasp' / 'scans').mkdir(parents=True); (out / 'synthetic').mkdir()\n"
        "procedural.build_object(plan, out, 100)\n"
        "print(sorted(m for m in sys.modules if m == 'grasp' or m.startswith('grasp.')))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    ran = set(ast.literal_eval(r.stdout.strip().splitlines()[-1]))
    assert ran and ran <= set(gi.generator_modules()), sorted(ran - set(gi.generator_modules()))


def test_the_digest_changes_with_generator_code_and_only_with_it(tmp_path):
    copy = tmp_path / "src"
    shutil.copytree(ROOT / "grasp", copy / "grasp", ignore=shutil.ignore_patterns("__pycache__"))
    base = _digest(copy)
    assert base == _digest(ROOT)  # the digest is of contents, not of where they lie
    model_file = next((copy / "grasp" / "model").glob("*.py"))
    model_file.write_text(model_file.read_text() + "\n# a change to the models\n")
    assert _digest(copy) == base
    sampler = gi.generator_modules(copy)
    name = next(m for m in sampler if "sampler" in m)
    sampler[name].write_text(sampler[name].read_text() + "\n# a change to the sampler\n")
    assert _digest(copy) != base
    assert gi.generator_digest({**PARAMS, "seed": 1}, root=ROOT, versions=VERSIONS) != _digest(ROOT)
    assert gi.generator_digest(PARAMS, root=ROOT, versions={"numpy": "2"}) != _digest(ROOT)


def test_the_cache_folder_is_named_by_the_digest():
    d = procedural.default_dir("tiny", 0)
    assert d.name.endswith(procedural.generator_digest("tiny", 0)[:16])
    assert procedural.default_dir("tiny", 1) != d and procedural.default_dir("default", 0) != d


def test_a_folder_built_by_other_code_is_not_resumed(tmp_path):
    out = tmp_path / "ds"
    (out / "synthetic").mkdir(parents=True)
    (out / "synthetic" / "generator.json").write_text(json.dumps({"digest": "0" * 64}))
    with pytest.raises(TogError, match="built by other generator code"):
        procedural.make(out, preset="tiny", progress=False)
