"""The generator interface and the calibrated feature model the built-in generators share.

A generator scores (class, task) pairs for the Used-For relation. The built-in ones compute a few
features per pair and map them to a probability with a logistic regression fitted on the graph's
own Used-For table (every class x task pair of classes and tasks that have Used-For edges; each
pair's features are computed with that pair's class -- or task -- left out, so the fit sees the
same situation as a new class). The query's own edges are never used: ``propose`` for a head
ignores that head's Used-For edges and only proposes edges the graph does not have yet.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from kg.errors import TogError
from kg.names import resolve
from kg.records import Edge, KGData
from kg.vocab import GENERATED_PREFIX


@dataclass
class Proposal:
    head: str
    relation: str  # "used_for" | "is_a"
    tail: str
    score: float | None  # calibrated confidence in [0, 1]; None when an imported row had no score
    evidence: str

    def to_edge(self, source: str) -> Edge:
        """The edge to store, e.g. ``p.to_edge("generated:embedding")``."""
        return Edge(self.head, self.relation, self.tail, source, self.score, self.evidence)

    def to_json(self) -> dict:
        return {"head": self.head, "relation": self.relation, "tail": self.tail,
                "score": None if self.score is None else round(self.score, 4), "evidence": self.evidence}


def used_for_table(data: KGData) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for e in data.edges.values():
        if e.relation == "used_for":
            out.setdefault(e.head, set()).add(e.tail)
    return out


def resolve_in(data: KGData, name: str, types: tuple[str, ...]) -> str:
    """The node ``name`` means among ``data``'s nodes of ``types`` (see :func:`kg.names.resolve`)."""
    return resolve(data.nodes, name, types)


class Generator:
    """Proposes Used-For edges. Subclasses set ``name`` and implement :meth:`propose`."""

    name = "base"

    @property
    def source(self) -> str:
        return GENERATED_PREFIX + self.name

    def propose(self, data: KGData, *, head: str | None = None, task: str | None = None, top_k: int | None = 10,
                min_score: float = 0.0) -> list[Proposal]:
        raise NotImplementedError


class FeatureGenerator(Generator):
    """Generators whose score is a logistic map of per-pair features (see module doc).

    Subclasses give similarities; the features of a (class, task) pair are
      head mode (suggest tasks for a class):  [text(class, task)], vote of the k classes most
          similar to the class that are used for the task, the task's share of classes;
      task mode (suggest classes for a task): [text(class, task)], vote of the k tasks most
          similar to the task that the class is used for, the class's share of tasks.
    A pair's own class (head mode) or task (task mode) never votes for it.
    """

    k = 8

    def pair_similarity(self, data: KGData, heads: list[str], tasks: list[str]) -> np.ndarray | None:
        return None

    def class_similarity(self, data: KGData, a: list[str], b: list[str]) -> np.ndarray:
        raise NotImplementedError

    def task_similarity(self, data: KGData, a: list[str], b: list[str]) -> np.ndarray:
        raise NotImplementedError

    def feature_names(self, mode: str) -> list[str]:
        out = ["text"] if type(self).pair_similarity is not FeatureGenerator.pair_similarity else []
        return out + (["similar_classes", "task_share"] if mode == "head" else ["similar_tasks", "class_share"])

    def features(self, data: KGData, heads: list[str], tasks: list[str], mode: str) -> np.ndarray:
        table = used_for_table(data)
        feats = []
        p = self.pair_similarity(data, heads, tasks)
        if p is not None:
            feats.append(p)
        if mode == "head":
            known = sorted(c for c in table if data.nodes.get(c) is not None and data.nodes[c].type == "class")
            Y = np.array([[1.0 if t in table[c] else 0.0 for t in tasks] for c in known]).reshape(len(known), len(tasks))
            S = self.class_similarity(data, heads, known) if known else np.zeros((len(heads), 0))
            same = np.array([[h == c for c in known] for h in heads], dtype=bool).reshape(len(heads), len(known))
            W = _topk_weights(S, same, self.k)
            feats.append(W @ Y)
            n_other = len(known) - same.sum(1, keepdims=True)
            own = same.astype(float) @ Y  # the head's own row, when it is among the known classes
            feats.append((Y.sum(0, keepdims=True) - own) / np.maximum(n_other, 1))
        else:
            known = sorted({t for ts in table.values() for t in ts})
            Y = np.array([[1.0 if t in table.get(c, ()) else 0.0 for t in known] for c in heads]).reshape(len(heads), len(known))
            S = self.task_similarity(data, tasks, known) if known else np.zeros((len(tasks), 0))
            same = np.array([[t == m for m in known] for t in tasks], dtype=bool).reshape(len(tasks), len(known))
            W = _topk_weights(S, same, self.k)
            feats.append(Y @ W.T)
            n_other = len(known) - same.sum(1)[None, :]
            own = Y @ same.T.astype(float)
            feats.append((Y.sum(1, keepdims=True) - own) / np.maximum(n_other, 1))
        return np.stack(feats, axis=-1)

    def explain(self, data: KGData, head: str, task: str, feats: np.ndarray, mode: str) -> str:
        return ", ".join(f"{n}={v:.2f}" for n, v in zip(self.feature_names(mode), feats))

    # ---------------------------------------------------------------- the shared machinery
    def propose(self, data: KGData, *, head: str | None = None, task: str | None = None, top_k: int | None = 10,
                min_score: float = 0.0) -> list[Proposal]:
        if (head is None) == (task is None):
            raise TogError("propose needs exactly one of head= (a class) or task=")
        table = used_for_table(data)
        classes = sorted(n for n, nd in data.nodes.items() if nd.type == "class")
        tasks = sorted(n for n, nd in data.nodes.items() if nd.type == "task")
        if head is not None:
            h = resolve_in(data, head, ("class", "concept"))
            mode, cand_heads, cand_tasks = "head", [h], [t for t in tasks if t not in table.get(h, set())]
            q = self._without(data, head=h)
        else:
            t = resolve_in(data, task, ("task",))
            mode, cand_heads, cand_tasks = "task", [c for c in classes if t not in table.get(c, set())], [t]
            q = self._without(data, task=t)
        if not cand_heads or not cand_tasks:
            return []
        model = self._fit(q, mode)
        f = self.features(q, cand_heads, cand_tasks, mode)
        scores = model(f.reshape(-1, f.shape[-1])).reshape(len(cand_heads), len(cand_tasks))
        order = sorted(((float(scores[i, j]), c, tk, i, j) for i, c in enumerate(cand_heads)
                        for j, tk in enumerate(cand_tasks)), key=lambda r: (-r[0], r[1], r[2]))
        out = []
        for s, c, tk, i, j in order:
            if s < min_score or (top_k is not None and len(out) >= top_k):
                break
            out.append(Proposal(c, "used_for", tk, s, f"{self.name}: " + self.explain(q, c, tk, f[i, j], mode)))
        return out

    @staticmethod
    def _without(data: KGData, head: str | None = None, task: str | None = None) -> KGData:
        out = KGData(data.nodes, dict(data.edges))
        for k, e in list(out.edges.items()):
            if e.relation == "used_for" and (e.head == head or e.tail == task):
                del out.edges[k]
        return out

    _fits: dict = {}

    def _fit(self, q: KGData, mode: str):
        """Logistic map features -> P(edge), fitted on every pair of q's classes and tasks that have edges."""
        table = used_for_table(q)
        rows = sorted(c for c in table if q.nodes.get(c) is not None and q.nodes[c].type == "class")
        cols = sorted({t for c in rows for t in table[c]})
        key = hashlib.sha1(repr((self.name, mode, sorted((c, sorted(table[c])) for c in rows))).encode()).hexdigest()
        if key in self._fits:
            return self._fits[key]
        if not rows or not cols:
            model = lambda Z: np.zeros(len(Z))  # noqa: E731  nothing known: no evidence for anything
        else:
            y = np.array([[1.0 if t in table[c] else 0.0 for t in cols] for c in rows])
            f = self.features(q, rows, cols, mode)
            model = _logistic(f.reshape(-1, f.shape[-1]), y.reshape(-1))
        if len(self._fits) > 256:
            self._fits.clear()
        self._fits[key] = model
        return model


def _logistic(X: np.ndarray, y: np.ndarray):
    """A calibrated map (sklearn's LogisticRegression on standardised features)."""
    from sklearn.linear_model import LogisticRegression

    if y.min() == y.max():
        p = float(y.mean())
        return lambda Z: np.full(len(Z), p)
    mu, sd = X.mean(0), X.std(0) + 1e-9
    lr = LogisticRegression(C=1.0, max_iter=1000)
    lr.fit((X - mu) / sd, y)
    return lambda Z: lr.predict_proba((Z - mu) / sd)[:, 1]


def _topk_weights(S: np.ndarray, same: np.ndarray, k: int) -> np.ndarray:
    """Row-normalised weights on each row's k most similar columns (``same`` columns excluded)."""
    W = np.zeros_like(S, dtype=float)
    if S.size == 0:
        return W
    s = np.where(same, -np.inf, S.astype(float))
    kk = min(k, s.shape[1])
    idx = np.argsort(-s, axis=1)[:, :kk]
    w = np.take_along_axis(s, idx, 1)
    w = np.where(np.isfinite(w), np.clip(w, 0.0, None), 0.0)
    np.put_along_axis(W, idx, w, 1)
    den = W.sum(1, keepdims=True)
    return np.divide(W, den, out=np.zeros_like(W), where=den > 0)
