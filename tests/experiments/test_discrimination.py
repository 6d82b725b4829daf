"""The discrimination AUCs on hand-made rows whose answers are known."""
from __future__ import annotations

import math

import pytest

from grasp.experiments.discrimination import discrimination, group_aucs, pooled


def row(obj, grasp, task, label, score):
    return {"obj": obj, "grasp": grasp, "task": task, "synset": "x.n.01", "label": label, "score": score}


def test_within_task_ranks_grasps_and_counts_ties_half():
    rows = [row("a", 0, "cut", 1, 0.9), row("a", 1, "cut", 0, 0.2), row("a", 2, "cut", 0, 0.9),  # pairs: 1, 0.5
            row("b", 0, "cut", 1, 0.1), row("b", 1, "cut", 0, 0.8)]                              # pair: 0
    per = group_aucs(rows)
    assert per["within_task"] == {"a": [0.75], "b": [0.0]}
    d = discrimination(rows, n_boot=200, seed=1)
    assert d["within_task"]["auc"] == pytest.approx(0.375) and d["within_task"]["groups"] == 2
    lo, hi = d["within_task"]["ci"]
    assert 0.0 <= lo <= 0.375 <= hi <= 0.75


def test_a_task_blind_model_scores_exactly_half_on_same_grasp():
    rows = []
    for g in range(4):
        s = 0.1 * g  # the score depends on the grasp only
        rows += [row("a", g, "cut", int(g % 2 == 0), s), row("a", g, "pour", int(g % 2 == 1), s)]
    d = discrimination(rows, n_boot=50)
    assert d["same_grasp"]["auc"] == 0.5 and d["same_grasp"]["groups"] == 4
    assert d["within_task"]["auc"] == 0.5  # cut: grasps 0, 2 (0.0, 0.2) against 1, 3 (0.1, 0.3)


def test_same_grasp_pairs_a_suitable_task_with_an_unsuitable_one():
    rows = [row("a", 0, "cut", 1, 0.7), row("a", 0, "pour", 0, 0.3), row("a", 0, "stir", 0, 0.8),  # 1 of 2 pairs
            row("a", 1, "cut", 1, 0.5)]  # no negative: no group
    d = discrimination(rows, n_boot=0)
    assert d["same_grasp"]["auc"] == 0.5 and d["same_grasp"]["groups"] == 1
    assert all(math.isnan(x) for x in d["same_grasp"]["ci"])
    assert math.isnan(d["within_task"]["auc"]) and d["within_task"]["groups"] == 0  # every task has one label


def test_the_bootstrap_is_seeded_and_pooled_folds_never_compare_across_runs():
    rows = [row(o, g, "cut", g % 2, (g * 7 + len(o)) % 5 / 5) for o in ("a", "bb", "ccc", "dddd") for g in range(4)]
    a, b = discrimination(rows, seed=3)["within_task"], discrimination(rows, seed=3)["within_task"]
    assert a == b and a["ci"][0] < a["ci"][1]
    fold1 = [row("a", 0, "cut", 1, 0.9), row("a", 0, "pour", 0, 0.1)]
    fold2 = [row("a", 0, "stir", 1, 0.4), row("a", 0, "scoop", 0, 0.5)]
    assert pooled([fold1, fold2], n_boot=0)["same_grasp"]["auc"] == 0.5  # 1 in fold 1, 0 in fold 2
    assert discrimination(fold1 + fold2, n_boot=0)["same_grasp"]["auc"] == 0.75  # what pooling rows would say
