"""The shared basics: the atomic writer and the cache-folder rule."""
from __future__ import annotations

from pathlib import Path

import pytest

from kg.files import TMP_MARK, atomic_open, atomic_write, cache_dir


def test_atomic_write_text_and_bytes(tmp_path):
    f = tmp_path / "deep" / "er" / "x.txt"
    assert atomic_write(f, "héllo\n") == f
    assert f.read_text(encoding="utf-8") == "héllo\n"
    atomic_write(f, b"\x00\x01")
    assert f.read_bytes() == b"\x00\x01"
    assert [p.name for p in f.parent.iterdir()] == ["x.txt"]


def test_a_failed_write_leaves_the_old_file_and_no_temp_file(tmp_path):
    f = tmp_path / "x.json"
    atomic_write(f, "old")
    with pytest.raises(RuntimeError):
        with atomic_open(f, "w") as fh:
            fh.write("half of the new")
            raise RuntimeError("writer crashed")
    assert f.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir() if TMP_MARK in p.name] == []
    with pytest.raises(ValueError):
        with atomic_open(f, "a"):
            pass


def test_cache_folder_rule(monkeypatch, tmp_path):
    monkeypatch.setenv("TOG_CACHE_DIR", str(tmp_path / "t"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir("embeddings") == tmp_path / "t" / "embeddings"
    monkeypatch.delenv("TOG_CACHE_DIR")
    assert cache_dir() == tmp_path / "xdg" / "tog"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir("kg") == tmp_path / "home" / ".cache" / "tog" / "kg"


def test_the_grasp_embeddings_follow_the_same_rule(monkeypatch, tmp_path):
    pytest.importorskip("torch")
    from grasp.model.embeddings import default_cache_dir

    monkeypatch.delenv("TOG_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert default_cache_dir() == Path(tmp_path) / "tog" / "embeddings"
