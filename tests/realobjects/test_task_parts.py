"""The task list of bench/bench_task_parts.py names parts, classes and tasks that exist."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import kg
from grasp.realobjects import DEVELOPMENT_SET

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_task_parts", ROOT / "bench" / "bench_task_parts.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_case_names_real_parts_classes_and_tasks():
    table = _bench().TASK_PARTS
    assert set(table) == set(DEVELOPMENT_SET)  # the development set only: the others are for acceptance
    parts = json.loads((ROOT / "grasp" / "realobjects" / "parts.json").read_text())["objects"]
    g = kg.open(None)
    for name, (cls, tasks) in table.items():
        names = {p["name"] for p in parts[name]["parts"]}
        assert g.resolve(cls, ("class",)) == cls, name
        for task, right in tasks.items():
            assert g.resolve(task, ("task",)) == task, (name, task)
            assert right and set(right) <= names, (name, task, right)
            assert set(right) != names or len(tasks) > 1, (name, task)  # a case where any part is right tells nothing
