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


def test_the_default_model_trains_on_every_task_and_class(tmp_path):
    """A user may ask the default model for any task: its split holds out grasps only."""
    from grasp.data import splits, taskgrasp
    from grasp.infer import default_run_config
    from tests.data.conftest import write_miniature

    cfg = default_run_config()
    data = taskgrasp.load(write_miniature(tmp_path / "release"))
    fold = splits.make_splits(data, cfg.split, 4, seed=0)[cfg.fold]
    seen_tasks = {s.task for s in fold["train"]}
    seen_classes = {data.synsets[s.obj] for s in fold["train"]}
    tested = fold["test"] + fold["val"]
    assert tested and {s.task for s in tested} <= seen_tasks
    assert {data.synsets[s.obj] for s in tested} <= seen_classes
    assert {s.obj for s in tested} <= {s.obj for s in fold["train"]}
    assert not {(s.obj, s.grasp_id) for s in fold["test"]} & {(s.obj, s.grasp_id) for s in fold["train"]}
