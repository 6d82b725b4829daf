"""The default model's folder is named by what decides the model: a changed preset trains a new one."""
from __future__ import annotations

import os
from pathlib import Path

from grasp.infer import default_run_dir
from grasp.model import config


def test_the_default_run_folder_follows_the_model_preset(monkeypatch):
    first = default_run_dir()
    assert first == default_run_dir()  # stable
    assert Path(os.environ["TOG_CACHE_DIR"]) in first.parents and first.name.startswith("gcngrasp-default-")
    fast = config.PRESETS["fast"]
    monkeypatch.setitem(config.PRESETS, "fast", lambda: fast().with_(node_embed=32))
    assert default_run_dir() != first  # an old checkpoint of another architecture is never loaded
