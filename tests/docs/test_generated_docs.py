"""The README's dataset and study figures are the ones `make docs` wrote (scripts/make_docs.py)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import load_script

ROOT = Path(__file__).resolve().parents[2]


def _make_docs():
    return load_script(ROOT / "scripts" / "make_docs.py")


def test_a_block_is_replaced_and_nothing_else():
    md = _make_docs()
    text = "intro\n<!-- BEGIN GENERATED: t -->\nold\n<!-- END GENERATED: t -->\nafter\n"
    out = md.replace_block(text, "t", "new | table")
    assert out == "intro\n<!-- BEGIN GENERATED: t -->\nnew | table\n<!-- END GENERATED: t -->\nafter\n"
    assert md.read_block(out, "t") == "new | table\n"
    with pytest.raises(SystemExit, match="no block 'missing'"):
        md.replace_block(text, "missing", "x")


def test_the_readme_holds_what_make_docs_wrote():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_docs.py"), "--check"], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
