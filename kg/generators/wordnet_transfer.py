"""``wordnet``: transfer Used-For edges from taxonomic neighbours in WordNet 3.0.

A class's candidate tasks are voted by the k classes nearest to it in WordNet (Wu-Palmer
similarity: siblings under a low common hypernym weigh most); a task's candidate classes are
voted through the tasks nearest to it (Wu-Palmer between the best verb senses of the task
words). Scores are calibrated like every :class:`~kg.generators.base.FeatureGenerator`.
Nodes that are not WordNet synsets get similarity 0 (no evidence).
"""
from __future__ import annotations

import numpy as np

from kg.errors import TogError
from kg.generators.base import FeatureGenerator
from kg.records import KGData

_SIM: dict[tuple[str, str], float] = {}
_VSIM: dict[tuple[str, str], float] = {}


def class_sim(a: str, b: str) -> float:
    """Wu-Palmer similarity of two noun synset names (0 when one is not a synset)."""
    if a == b:
        return 1.0
    key = (a, b) if a < b else (b, a)
    if key not in _SIM:
        from kg import wordnet

        try:
            s = wordnet.synset(a).wup_similarity(wordnet.synset(b)) or 0.0
        except TogError:
            s = 0.0
        _SIM[key] = float(s)
    return _SIM[key]


def _verb_synsets(task: str):
    from kg import wordnet

    wn = wordnet.wordnet()
    ss = wn.synsets(task, pos="v")
    if not ss and "_" in task:
        ss = wn.synsets(task.split("_")[0], pos="v")
    return ss[:4]  # the most frequent senses


def task_sim(a: str, b: str) -> float:
    """Best Wu-Palmer similarity between the (4 most frequent) verb senses of two task names."""
    if a == b:
        return 1.0
    key = (a, b) if a < b else (b, a)
    if key not in _VSIM:
        best = 0.0
        for x in _verb_synsets(a):
            for y in _verb_synsets(b):
                best = max(best, x.wup_similarity(y) or 0.0)
        _VSIM[key] = float(best)
    return _VSIM[key]


class WordNetTransferGenerator(FeatureGenerator):
    name = "wordnet"

    def class_similarity(self, data: KGData, a, b):
        return np.array([[class_sim(x, y) for y in b] for x in a]).reshape(len(a), len(b))

    def task_similarity(self, data: KGData, a, b):
        return np.array([[task_sim(x, y) for y in b] for x in a]).reshape(len(a), len(b))

    def explain(self, data, head, task, feats, mode):
        from kg.generators.base import used_for_table

        table = used_for_table(data)
        if mode == "head":
            votes = sorted(((class_sim(head, c), c) for c, ts in table.items() if task in ts and c != head), reverse=True)[:3]
            via = ", ".join(f"{c} (wup {s:.2f})" for s, c in votes)
            return f"nearest classes used for {task}: {via or 'none'}; " + super().explain(data, head, task, feats, mode)
        votes = sorted(((task_sim(task, t), t) for t in table.get(head, ()) if t != task), reverse=True)[:3]
        via = ", ".join(f"{t} (wup {s:.2f})" for s, t in votes)
        return f"{head}'s tasks nearest to {task}: {via or 'none'}; " + super().explain(data, head, task, feats, mode)
