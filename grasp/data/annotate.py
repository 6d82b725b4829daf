"""Simulated crowd annotators and agreement (Randolph's free-marginal multirater kappa).

Three annotators label every item, each with an independent error rate; the label is the
majority vote, as on Mechanical Turk in the paper. Stage 1 (is the task suitable for the
object?) encodes agreement in its labels (``True`` = 3 of 3, ``Weak True`` = 2 of 3 ...), so its
kappa can be computed from the released labels too.
"""
from __future__ import annotations

import numpy as np

N_ANNOTATORS = 3
STAGE2_ERROR = (0.06, 0.08, 0.10)  # per-annotator probability of flipping a clear-cut judgement
STAGE1_ERROR = 0.13  # tuned so Stage-1 kappa is near the paper's 0.65


def randolph_kappa(yes_votes: np.ndarray, n_raters: int, n_categories: int = 2) -> float:
    """Randolph's free-marginal kappa of binary items given the yes-count of each (statsmodels)."""
    from statsmodels.stats.inter_rater import fleiss_kappa

    yes = np.asarray(yes_votes, dtype=int)
    if yes.size == 0:
        return float("nan")
    table = np.stack([yes, n_raters - yes], axis=1)
    return float(fleiss_kappa(table, method="randolph"))


def stage2_votes(p_suitable: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``(n, 3)`` 0/1 votes: each annotator judges (a coin for ambiguous grasps), then errs."""
    p = np.asarray(p_suitable, float)[:, None]
    judged = rng.random((len(p), N_ANNOTATORS)) < p
    flips = rng.random((len(p), N_ANNOTATORS)) < np.asarray(STAGE2_ERROR)[None, :]
    return (judged ^ flips).astype(np.int8)


def stage2_label(votes: np.ndarray) -> np.ndarray:
    """Majority of the votes: 1 suitable, -1 not suitable."""
    return np.where(votes.sum(axis=1) * 2 > votes.shape[1], 1, -1)


def stage1_label(truth: bool, rng: np.random.Generator) -> str:
    """A Stage-1 label whose majority agrees with ``truth`` (the paper's Used-For table)."""
    while True:
        yes = int((rng.random(N_ANNOTATORS) < (1 - STAGE1_ERROR if truth else STAGE1_ERROR)).sum())
        if (yes >= 2) == truth:
            return {3: "True", 2: "Weak True", 1: "Weak False", 0: "False"}[yes]


STAGE1_YES = {"True": 3, "Weak True": 2, "Weak False": 1, "False": 0}
