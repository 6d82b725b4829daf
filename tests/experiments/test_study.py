"""Studies: the run grid, resume without redoing finished runs, the paper's table layouts."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from grasp.experiments.config import RunConfig
from grasp.experiments.report import write_report
from grasp.experiments.study import RANDOM_SEEDS, StudyConfig, run_study
from grasp.experiments.train import read_predictions
from tests.data.conftest import write_miniature
from kg.files import TMP_MARK
from tests.helpers import HeldJob

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def mini(tmp_path_factory) -> Path:
    return write_miniature(tmp_path_factory.mktemp("study") / "release")


def small(mini, **kw) -> StudyConfig:
    run = RunConfig(preset="tiny", epochs=1, batch_size=8, train_samples=16, data=str(mini))
    base = dict(models=("gcngrasp", "sgn", "random"), variants=("tasks+wordnet", "wordnet"), splits=("instance",),
                ablation_splits=("instance",), folds=(0, 1, 2, 3), members=1, run=run)
    base.update(kw)
    return StudyConfig(**base)


def test_plan_is_the_grid():
    plan = StudyConfig(splits=("task", "class"), ablation_splits=("task",)).plan()
    # gcngrasp x 3 variants on the ablation split (task) and 1 elsewhere, sgn, sgn-we, random x 5 seeds, probe
    per_split = 1 * 4 + 1 * 4 + RANDOM_SEEDS * 4 + 1 * 4
    assert len(plan) == 2 * per_split + (3 + 1) * 4 and len({r.name for r in plan}) == len(plan)
    assert {r.variant for r in plan if r.split == "class"} == {"tasks+wordnet"}
    both = StudyConfig(splits=("task", "class"), ablation_splits=("task", "class")).plan()
    assert len(both) == 2 * (per_split + 3 * 4)
    default = StudyConfig().plan()
    assert {r.split for r in default} == {"instance", "task"} and {r.model for r in default} >= {"probe", "gcngrasp"}
    assert {r.variant for r in default if r.split == "instance"} == {"tasks+wordnet"}
    assert len({r.variant for r in default if r.split == "task" and r.model == "gcngrasp"}) == 3
    assert all(r.preset == "fast" and r.patience and r.epochs for r in default)


def test_study_tables_and_charts(mini, tmp_path):
    out = tmp_path / "study"
    run_study(small(mini), out, progress=False)
    rep = write_report(out)
    md = rep["markdown"]
    assert "Table 2, held-out instance" in md and "Table 3, knowledge-graph ablation" in md
    assert "| GCNGrasp | *" in md  # the held-out metric is marked
    assert "| wordnet | 155 | 106 |" in md and "| tasks+wordnet | 155 | 799 |" in md
    assert "within-task grasp AUC" in md and "same-grasp task AUC" in md
    rows = list(csv.DictReader((out / "table2.csv").open()))
    assert {r["model"] for r in rows} == {"Random", "SGN", "GCNGrasp"}
    for r in rows:  # the discrimination figures with their CIs, beside mAP
        assert 0.0 <= float(r["within_task"]) <= 1.0 and len(json.loads(r["within_task_ci"])) == 2
        assert r["same_grasp"] and r["same_grasp_spread"]
    assert (out / "ap_per_class.png").stat().st_size > 1000 and (out / "tables.json").is_file()
    res = json.loads((out / "results.json").read_text())["results"]
    rnd = next(r for r in res if r["model"] == "random")
    assert rnd["seeds"] == list(range(RANDOM_SEEDS)) and rnd["folds"] == [0, 1, 2, 3]
    assert all(len(r["graph"]["digest"]) == 64 and r["heldout_edges"] == "all" for r in res)


def test_a_study_over_seeds_averages_every_learned_model_over_them(mini, tmp_path):
    from grasp.experiments.metrics import summary

    study = small(mini, models=("gcngrasp", "random"), variants=("tasks+wordnet",), folds=(0, 1), seeds=(0, 3))
    plan = study.plan()
    assert sorted((r.fold, r.seed) for r in plan if r.model == "gcngrasp") == [(0, 0), (0, 3), (1, 0), (1, 3)]
    assert {r.seed for r in plan if r.model == "random"} == set(range(RANDOM_SEEDS))
    out = tmp_path / "study"
    run_study(study, out, progress=False)
    row = next(r for r in json.loads((out / "results.json").read_text())["results"] if r["model"] == "gcngrasp")
    assert row["seeds"] == [0, 3] and row["folds"] == [0, 1]
    per_seed = [summary([p for f in (0, 1) for p in read_predictions(
        out / "runs" / f"gcngrasp__tasks-wordnet__instance__fold{f}__s{seed}" / "predictions.tsv")])["mAP"]["instance"]["mAP"]
        for seed in (0, 3)]
    assert row["instance"]["mAP"] == pytest.approx(sum(per_seed) / 2)
    assert "Mean over folds and 2 seeds" in write_report(out)["markdown"]
    one = tmp_path / "one"  # one seed: the tables say what they always said
    run_study(small(mini, models=("gcngrasp", "random"), variants=("tasks+wordnet",), folds=(0,)), one, progress=False)
    assert "Mean over folds (Random: over 5 seeds), ± spread (std over folds;" in write_report(one)["markdown"]


def test_an_ensemble_gets_a_row_beside_its_member_0_the_single_model(mini, tmp_path):
    study = small(mini, models=("gcngrasp", "random"), variants=("tasks+wordnet", "wordnet"), folds=(0, 1), members=2,
                  ensemble_splits=("instance",))
    plan = study.plan()
    assert sorted((r.variant, r.members) for r in plan if r.model == "gcngrasp") == \
        [("tasks+wordnet", 2), ("tasks+wordnet", 2), ("wordnet", 1), ("wordnet", 1)]
    assert all(r.members == 1 for r in plan if r.model == "random")
    out = tmp_path / "study"
    run_study(study, out, progress=False)
    single = tmp_path / "single"  # the same study without ensembles
    run_study(small(mini, models=("gcngrasp", "random"), variants=("tasks+wordnet", "wordnet"), folds=(0, 1)), single,
              progress=False)
    write_report(out), write_report(single)
    t2 = {r["model"]: r for r in json.loads((out / "tables.json").read_text())["table2"]}
    ref = {r["model"]: r for r in json.loads((single / "tables.json").read_text())["table2"]}
    assert set(t2) == {"Random", "GCNGrasp", "GCNGrasp, ensemble of 2"} and set(ref) == {"Random", "GCNGrasp"}
    assert t2["GCNGrasp"] == ref["GCNGrasp"]  # member 0 is the single model, byte for byte
    assert t2["GCNGrasp, ensemble of 2"]["paper"] == [None, None, None]
    assert t2["GCNGrasp, ensemble of 2"]["within_task"] != t2["GCNGrasp"]["within_task"]
    t3 = json.loads((out / "tables.json").read_text())["table3"]
    assert t3 == json.loads((single / "tables.json").read_text())["table3"]  # variants compared as single models
    assert len(list(out.glob("runs/*/metrics.json"))) == 2 + 2 + 2 * RANDOM_SEEDS


def test_ablate_refuses_a_bad_seed_list(tmp_path):
    r = subprocess.run([sys.executable, "-m", "cli.main", "ablate", "--seeds", "2-1", "-o", str(tmp_path / "x")],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and "a seed range must go up" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()


def test_killed_study_resumes_without_redoing_finished_runs(mini, tmp_path):
    out = tmp_path / "study"
    cmd = [sys.executable, "-m", "cli.main", "ablate", "--models", "gcngrasp,random", "--variants", "tasks+wordnet",
           "--splits", "instance", "--folds", "0-3", "--preset", "tiny", "--epochs", "1", "--batch-size", "8",
           "--train-samples", "16", "--data", str(mini), "--quiet", "--jobs", "1", "-o", str(out)]
    HeldJob(cmd, "run", 2, cwd=ROOT).kill()  # killed right after the second run's metrics were written
    done = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/metrics.json")}
    assert len(done) == 2
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "Table 2, held-out instance" in r.stdout
    assert len(list(out.glob("runs/*/metrics.json"))) == 4 + 4 * RANDOM_SEEDS
    assert all(p.stat().st_mtime_ns == m for p, m in done.items())  # finished runs were not redone
    assert not list(out.glob(f"runs/*/.*{TMP_MARK}*"))  # no half-written file left behind


def test_parallel_runs_give_the_same_results_as_one_after_another(mini, tmp_path):
    import torch

    study = small(mini, models=("gcngrasp", "sgn"), variants=("tasks+wordnet",), folds=(0, 1))
    threads = torch.get_num_threads()
    one = run_study(study, tmp_path / "one", progress=False, jobs=1)
    assert torch.get_num_threads() == threads  # a run restores the caller's thread count
    two = run_study(study, tmp_path / "two", progress=False, jobs=2)
    for cfg in study.plan():
        a, b = (read_predictions(tmp_path / x / "runs" / cfg.name / "predictions.tsv") for x in ("one", "two"))
        assert [r["score"] for r in a] == [r["score"] for r in b], cfg.name
    assert [r["instance"] for r in one["results"]] == [r["instance"] for r in two["results"]]


def test_a_folder_of_an_earlier_study_with_other_settings_is_refused(mini, tmp_path):
    from dataclasses import replace

    from grasp.experiments.errors import RunError

    study = small(mini, models=("random",), folds=(0,))
    run_study(study, tmp_path / "s", progress=False)
    other = replace(study, run=replace(study.run, eval_points_seed=7))
    with pytest.raises(RunError, match="holds a run of other settings"):
        run_study(other, tmp_path / "s", progress=False)


def test_a_study_on_another_fold_assignment_tests_other_categories(mini, tmp_path):
    from dataclasses import replace

    from grasp.data import splits
    from grasp.data.taskgrasp import load
    from grasp.experiments.errors import RunError

    data = load(mini)
    written = splits.folds_of(data, "instance", 0)
    assert [sorted({s.obj for s in f["test"]}) for f in written] == \
        [sorted({s.obj for s in f["test"]}) for f in splits.make_splits(data, "instance", 4, seed=0)]  # none written
    drawn = splits.folds_of(data, "instance", 2)
    tests = [{s.obj for s in f["test"]} for f in drawn]
    assert tests != [{s.obj for s in f["test"]} for f in written]  # another assignment ...
    assert sorted(o for t in tests for o in t) == sorted({s.obj for f in written for s in f["test"]})  # ... each once
    base = small(mini, models=("gcngrasp", "random"), variants=("tasks+wordnet",), folds=(0,))
    assert "split_seed" not in base.run.to_json()  # the default's digests and names are what they were
    other = replace(base, run=replace(base.run, split_seed=2))
    assert all("__k2__fold" in r.name for r in other.plan())
    out = tmp_path / "study"
    run_study(other, out, progress=False)
    res = json.loads((out / "results.json").read_text())["results"]
    assert {r["split_seed"] for r in res} == {2}
    row = next(r for r in res if r["model"] == "gcngrasp")
    objs = {p["obj"] for p in read_predictions(out / "runs" / other.plan()[0].name / "predictions.tsv")}
    assert objs == tests[0]  # fold 0 of the drawn assignment was tested
    assert row["folds"] == [0] and "Folds drawn anew with split seed 2" in write_report(out)["markdown"]
    import shutil

    from grasp.experiments.study import aggregate

    # a run of the written splits in the same folder: its results must not be pooled with these
    shutil.copytree(out / "runs" / other.plan()[0].name, out / "runs" / "written")
    doc = json.loads((out / "runs" / "written" / "metrics.json").read_text())
    del doc["config"]["split_seed"]
    (out / "runs" / "written" / "metrics.json").write_text(json.dumps(doc))
    with pytest.raises(RunError, match="split seeds 0 and 2: one fold assignment per study folder"):
        aggregate(out)


def test_a_transfer_choice_reaches_gcngrasp_only():
    from dataclasses import replace

    from grasp.experiments.errors import RunError

    study = StudyConfig(splits=("task",), run=replace(RunConfig(), transfer="graph+text"))
    plan = study.plan()
    assert {r.transfer for r in plan if r.model == "gcngrasp"} == {"graph+text"}
    assert {r.transfer for r in plan if r.model != "gcngrasp"} == {None}
    assert "transfer" not in RunConfig().to_json() and RunConfig(transfer="graph").to_json()["transfer"] == "graph"
    with pytest.raises(RunError, match="for gcngrasp only"):
        RunConfig(model="sgn", transfer="graph").validate()
    with pytest.raises(RunError, match="transfer must be one of"):
        RunConfig(transfer="nearest").validate()
