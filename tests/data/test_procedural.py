"""The embedded procedural TaskGrasp: real format, deterministic, resumable, statistics."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grasp.data import procedural, splits, stats, taskgrasp
from grasp.data.rules import ROLES
from tests.helpers import HeldJob

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    return procedural.make(tmp_path_factory.mktemp("tiny") / "ds", preset="tiny", seed=0, progress=False)


def test_written_in_the_release_format(tiny):
    d = taskgrasp.load(tiny)
    assert len(d.objects) == 6 and all(o[:3].isdigit() and o[3] == "_" for o in d.objects)
    for obj in d.objects:
        scan = tiny / "taskgrasp" / "scans" / obj
        pc = np.load(scan / "fused_pc_clean.npy")
        assert pc.shape[1] == 6 and 3000 <= len(pc) <= 25000 and np.isfinite(pc).all()
        assert np.load(scan / "fused_grasps_clean.npy").shape[1:] == (4, 4)
        assert d.grasps(obj).shape == (25, 4, 4)
        side = tiny / "synthetic" / obj
        assert (side / "mesh.ply").is_file() and len(np.load(side / "point_parts.npy")) == len(pc)
    # grasps are in the mean-centred frame: near the centred cloud
    obj = d.objects[0]
    assert np.abs(d.grasps(obj)[:, :3, 3]).max() < 0.4
    for kind in ("instance", "class", "task"):
        assert len(splits.read_splits(d, kind)) == 4
    import json

    record = json.loads((tiny / "synthetic" / "dataset.json").read_text())
    assert record["generator_digest"] == procedural.generator_digest("tiny", 0) and record["grasps"] == 150


def test_labels_follow_the_part_rules(tiny):
    import json

    d = taskgrasp.load(tiny)
    rec = json.loads((tiny / "synthetic" / "000_mug" / "parts.json").read_text())
    assert set(rec["part_roles"]) <= set(ROLES)
    # majority labels agree with the noiseless rule on most clear-cut grasps
    from grasp.data import rules

    agree = n = 0
    for key, lab in rec["stage2"].items():
        gid, task = key.split("-", 1)
        h = rec["held"][int(gid)]
        p = rules.suitability(rules.intent(task), rules.HeldParts(h["share"], h["working_distance"],
                                                                  frozenset(rec["part_roles"])))
        if p in (0.0, 1.0):
            n += 1
            agree += (lab == 1) == (p == 1.0)
    assert n > 50 and agree / n > 0.9


def test_statistics(tiny):
    s = stats.compute(taskgrasp.load(tiny))
    assert s["objects"] == 6 and s["grasps"] == 150
    assert 0.3 < s["kappa_stage2"] < 0.9 and 0.3 < s["kappa_stage1"] < 0.95
    assert s["task_agreement"]["min"] <= s["task_agreement"]["median"] <= s["task_agreement"]["max"]
    png = stats.histogram(s, tiny / "hist.png")
    assert png.stat().st_size > 1000


def _labels(root: Path) -> tuple[str, str]:
    return ((root / "taskgrasp" / "task1_results.txt").read_text(), (root / "taskgrasp" / "task2_results.txt").read_text())


def test_kill_9_then_resume_gives_the_same_dataset(tiny, tmp_path):
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "cli.main", "data", "make", "--preset", "tiny", "--out", str(out), "--quiet", "--workers", "1"]
    HeldJob(cmd, "object", 2, cwd=ROOT).kill()  # killed right after the second object was built
    assert len(list((out / "synthetic").glob("*/parts.json"))) == 2
    assert not (out / "taskgrasp" / "task2_results.txt").exists()
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-1500:]
    assert _labels(out) == _labels(tiny)  # deterministic, and the resumed build equals a clean one
    assert not list((out / "taskgrasp" / "scans").glob(".*.tmp"))


def test_data_commands(tiny, tmp_path):
    import json

    from click.testing import CliRunner

    from cli.main import cli

    def run(*args):
        r = CliRunner().invoke(cli, [str(a) for a in args])
        return r.exit_code, r.output

    code, out = run("data", "stats", tiny, "--json", "--hist", tmp_path / "h.png")
    assert code == 0 and json.loads(out)["objects"] == 6 and (tmp_path / "h.png").is_file()
    d = taskgrasp.load(tiny)
    obj, task = next((o, t) for (o, t), v in sorted(d.stage1.items()) if "True" in v)
    code, out = run("data", "show", obj, "--task", task, "--data", tiny, "-o", tmp_path / "s.png")
    assert code == 0 and (tmp_path / "s.png").stat().st_size > 1000, out
    code, out = run("data", "show", "999_nothing", "--task", task, "--data", tiny, "-o", tmp_path / "x.png")
    assert code == 1 and "unknown object" in out
    code, out = run("data", "split", tiny, "--kind", "class", "--json")
    assert code == 0 and len(json.loads(out)["class"]) == 4


def test_ceilings_of_the_part_rule(tiny, tmp_path, capsys):
    from grasp.data.rules import intent
    from grasp.experiments import ceiling

    d = taskgrasp.load(tiny)
    rows = ceiling.ceilings(d, "task")
    assert len(rows) == 5 and rows.pop()["fold"] == "pooled"
    sim = ceiling.similarities(d, "graph")
    for fold, r in zip(splits.read_splits(d, "task", stage1_negatives=False), rows):
        assert r["truth"]["intent_right"] == 1.0
        known = sorted({s.task for s in fold["train"]})
        test_tasks = sorted({s.task for s in fold["test"]})
        chosen = ceiling.intents(test_tasks, known, "graph", sim)
        for t in test_tasks:  # the intent of the known task with the most shared graph neighbours
            best = max(sim[(t, k)] for k in known)
            assert chosen[t] in {intent(k) for k in known if sim[(t, k)] == best}
        right = sum(chosen[t] == intent(t) for t in test_tasks) / len(test_tasks)
        assert r["graph"]["intent_right"] == right
        if right == 1.0:  # the same intents: the same scores
            assert np.isclose(r["graph"]["within_task"], r["truth"]["within_task"], equal_nan=True)
    assert ceiling.main(["--data", str(tiny), "--split", "instance"]) == 0
    assert "truth" in capsys.readouterr().out
    drawn = ceiling.ceilings(d, "task", split_seed=3)  # another fold assignment: other test tasks
    assert drawn[-1]["fold"] == "pooled" and all(r["truth"]["intent_right"] == 1.0 for r in drawn[:-1])
    assert [{s.task for s in f["test"]} for f in splits.folds_of(d, "task", 3)] != \
        [{s.task for s in f["test"]} for f in splits.read_splits(d, "task")]

    from tests.data.conftest import write_miniature

    bare = write_miniature(tmp_path / "release")  # the released format: no side information
    assert ceiling.main(["--data", str(bare)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "side information" in err[0]
