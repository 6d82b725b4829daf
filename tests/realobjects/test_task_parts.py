"""The task list of bench/bench_task_parts.py names parts, classes and tasks that exist."""
from __future__ import annotations

import json
from pathlib import Path

import kg
from grasp.realobjects import DEVELOPMENT_SET, ONTOLOGY_CLASSES
from tests.helpers import load_script

ROOT = Path(__file__).resolve().parents[2]


def test_every_case_names_real_parts_classes_and_tasks():
    table = load_script(ROOT / "bench" / "bench_task_parts.py").TASK_PARTS
    assert set(table) == set(DEVELOPMENT_SET) == set(ONTOLOGY_CLASSES)  # the development set only: the others are for acceptance
    parts = json.loads((ROOT / "grasp" / "realobjects" / "parts.json").read_text())["objects"]
    g = kg.open(None)
    for name, tasks in table.items():
        cls = ONTOLOGY_CLASSES[name]
        names = {p["name"] for p in parts[name]["parts"]}
        assert g.resolve(cls, ("class",)) == cls, name
        for task, right in tasks.items():
            assert g.resolve(task, ("task",)) == task, (name, task)
            assert right and set(right) <= names, (name, task, right)
            assert set(right) != names or len(tasks) > 1, (name, task)  # a case where any part is right tells nothing
