"""The loader reads the released format, and reports every defect with its file and line."""
from __future__ import annotations

import os
import pickle

import numpy as np
import pytest

from grasp.data import splits, taskgrasp
from grasp.data.annotate import randolph_kappa
from grasp.data.taskgrasp import DataFormatError
from kg.safe_pickle import UnsafePickleError
from tests.data.conftest import N_GRASPS, OBJECTS, TASKS


def test_reads_the_release_layout(mini):
    d = taskgrasp.load(mini)
    assert d.objects == sorted(OBJECTS) and d.synsets["003_knife"] == "knife.n.01"
    assert taskgrasp.load(mini / "taskgrasp").root == d.root  # the inner folder works too
    pc = d.cloud("001_mug")
    assert pc.shape == (300, 6) and np.allclose(pc[:, :3].mean(axis=0), 0, atol=1e-5)
    assert d.grasps("001_mug").shape == (N_GRASPS, 4, 4)
    n_valid = sum(len(TASKS[s]) for s in OBJECTS.values()) * N_GRASPS
    assert len(d.samples(stage1_negatives=False)) == n_valid
    # lock is Stage-1 False for every object: all its grasps join as negatives
    assert len(d.samples()) == n_valid + len(OBJECTS) * N_GRASPS
    assert all(s.label == 0 for s in d.samples() if s.task == "lock")


def _rewrite(path, old, new):
    path.write_text(path.read_text().replace(old, new, 1))


@pytest.mark.parametrize("file,old,new,message", [
    ("task1_results.txt", "001_mug-pour-", "001_mug pour ", r"task1_results.txt:1: expected"),
    ("task1_results.txt", "001_mug-pour-", "001_mug-teleport-", r"task1_results.txt:1: unknown task 'teleport'"),
    ("task2_results.txt", "001_mug-0-pour:", "001_mug-x-pour:", r"task2_results.txt:1: expected"),
    ("task2_results.txt", "001_mug-0-pour:", "001_mug-0-fly:", r"task2_results.txt:1: unknown task 'fly'"),
    ("task2_results.txt", "001_mug-0-pour:", "999_ghost-0-pour:", r"object 999_ghost is not in misc.pkl"),
])
def test_malformed_lines_name_file_and_line(mini, file, old, new, message):
    _rewrite(mini / "taskgrasp" / file, old, new)
    with pytest.raises(DataFormatError, match=message):
        taskgrasp.load(mini)


def test_missing_pieces_are_named(mini):
    import shutil

    os.remove(mini / "taskgrasp" / "scans" / "003_knife" / "grasps" / "2" / "grasp.npy")
    d = taskgrasp.load(mini)
    with pytest.raises(DataFormatError, match="object 003_knife: missing grasp file"):
        d.grasps("003_knife")
    shutil.rmtree(mini / "taskgrasp" / "scans" / "005_spatula")
    with pytest.raises(DataFormatError, match="object 005_spatula: no folder"):
        taskgrasp.load(mini)
    with pytest.raises(DataFormatError, match="not a TaskGrasp folder"):
        taskgrasp.load(mini / "taskgrasp" / "scans")


class Evil:
    def __reduce__(self):
        return (os.system, ("true",))


def test_hostile_misc_pickle_is_refused(mini):
    (mini / "taskgrasp" / "misc.pkl").write_bytes(pickle.dumps(({}, {}, {}, {"001_mug": Evil()})))
    with pytest.raises(UnsafePickleError, match="refused to unpickle"):
        taskgrasp.load(mini)


def test_cloud_with_pickled_objects_is_refused(mini):
    path = mini / "taskgrasp" / "scans" / "001_mug" / "fused_pc_clean.npy"
    np.save(path, np.array([Evil()], dtype=object), allow_pickle=True)
    with pytest.raises(DataFormatError, match="not a plain numeric array"):
        taskgrasp.load(mini).cloud("001_mug")


@pytest.mark.parametrize("kind", ["instance", "class", "task"])
def test_splits_hold_every_category_out_once_and_round_trip(mini, kind):
    d = taskgrasp.load(mini)
    folds = splits.make_splits(d, kind, folds=4, seed=3)
    tested = [splits.category(s, kind, d) for f in folds for s in f["test"]]
    cats = {splits.category(s, kind, d) for s in d.samples(False)}
    per_fold = [{splits.category(s, kind, d) for s in f["test"]} for f in folds]
    assert set(tested) == cats and sum(len(c) for c in per_fold) == len(cats)  # each exactly once
    for f in folds:
        train = {splits.category(s, kind, d) for s in f["train"]}
        test = {splits.category(s, kind, d) for s in f["test"]}
        assert not train & test
        assert all((s.obj, s.grasp_id, s.task) in d.stage2 for s in f["test"])  # only stage-1-valid tested
    assert splits.make_splits(d, kind, folds=4, seed=3) == folds  # deterministic
    splits.write_splits(d, kind, folds=4, seed=3)
    back = splits.read_splits(d, kind)
    for a, b in zip(folds, back):
        for name in splits.SPLITS:
            assert sorted(a[name], key=str) == sorted(b[name], key=str)


def test_randolph_kappa():
    # 4 items, 3 raters: two unanimous, two split 2-1 -> P_o = (1 + 1 + 1/3 + 1/3) / 4 = 2/3
    assert randolph_kappa(np.array([3, 0, 2, 1]), 3) == pytest.approx((2 / 3 - 0.5) / 0.5)
    assert randolph_kappa(np.array([3, 3, 0]), 3) == pytest.approx(1.0)


def test_splits_and_grasps_are_read_once_and_handed_out_as_copies(mini):
    """A study's worker runs many models on one loaded dataset: the split files are parsed once
    while they are unchanged, and callers get their own lists and arrays."""
    d = taskgrasp.load(mini)
    splits.write_splits(d, "instance", folds=4, seed=3)
    first = splits.read_splits(d, "instance")
    first[0]["train"].clear()  # a caller's change stays its own
    again = splits.read_splits(d, "instance")
    base = d.root / "splits_final" / "i"
    assert again[0]["train"] and again == splits._read_splits(d, base, "instance", True)
    splits.write_splits(d, "instance", folds=4, seed=4)  # new files: read anew
    new = splits.read_splits(d, "instance")
    assert new == splits._read_splits(d, base, "instance", True) and new != again
    g = d.grasp("001_mug", 0)
    g[:] = 0
    assert not np.all(d.grasp("001_mug", 0) == 0)
