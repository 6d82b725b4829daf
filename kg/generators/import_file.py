"""Edges from COMET / COMET-ATOMIC-2020 output files: TSV or JSONL, resolved against a graph.

TSV: ``head<TAB>relation<TAB>tail[<TAB>score]`` (a first line ``head relation tail ...`` is a
header; ``#`` lines and blank lines are skipped). JSONL: one object per line with ``head``,
``relation`` and ``tail`` (or ``tails`` / ``generations``: a list, with an optional parallel
``scores`` list) and optional ``score``.

Relations: ``UsedFor`` and ``ObjectUse`` -> ``used_for``; ``IsA`` -> ``is_a``; any other relation is
reported. Heads (and Is-A tails) resolve to the graph's classes and concepts by synset name, label or
lemma (``a knife``, ``knives``); Used-For tails resolve to tasks by name or label, or, for a phrase
such as ``to cut bread``, by the task verb it starts with (or the only task verb it contains).
Nothing is dropped silently: every row that does not give a proposal is returned as an
:class:`Unresolved` with its line number and the reason.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

from kg.errors import TogError
from kg.generators.base import Proposal
from kg.records import KGData
from kg.vocab import task_name

RELATION_MAP = {"usedfor": "used_for", "objectuse": "used_for", "used_for": "used_for", "isa": "is_a", "is_a": "is_a"}
ARTICLES = ("a ", "an ", "the ", "some ", "to ")
STOP = {"a", "an", "the", "to", "of", "for", "and", "or", "with", "in", "on", "it", "something", "be", "used", "use",
        "can", "some", "your", "one", "things", "thing"}


@dataclass
class Unresolved:
    line: int  # 1-based line number in the file
    text: str  # the row as read (truncated)
    reason: str

    def to_json(self) -> dict:
        return {"line": self.line, "text": self.text, "reason": self.reason}

    def __str__(self) -> str:
        return f"line {self.line}: {self.reason}: {self.text}"


class ImportFormatError(TogError):
    pass


class _Resolver:
    def __init__(self, data: KGData):
        self.data = data
        self.hier = {n: nd for n, nd in data.nodes.items() if nd.type in ("class", "concept")}
        self.tasks = {n: nd for n, nd in data.nodes.items() if nd.type == "task"}
        self.by_lemma: dict[str, set[str]] = {}
        for n, nd in self.hier.items():
            for key in {n.split(".")[0].lower(), task_name(nd.label)}:
                self.by_lemma.setdefault(key, set()).add(n)
        self.task_by_key: dict[str, str] = {}
        for n, nd in self.tasks.items():
            self.task_by_key[n] = n
            self.task_by_key[task_name(nd.label)] = n

    @staticmethod
    def _norm(text: str) -> str:
        t = " ".join(text.strip().lower().replace("_", " ").split())
        changed = True
        while changed:
            changed = False
            for a in ARTICLES:
                if t.startswith(a):
                    t, changed = t[len(a):], True
        return t.strip(" .!?")

    def _morph(self, word: str, pos: str) -> str | None:
        try:
            from kg import wordnet

            return wordnet.wordnet().morphy(word, pos)
        except TogError:
            return None

    def object(self, text: str) -> tuple[str | None, str]:
        raw = text.strip()
        if raw in self.hier:
            return raw, ""
        t = self._norm(raw)
        if not t:
            return None, "empty head"
        keys = [task_name(t)]
        m = self._morph(task_name(t), "n")
        if m:
            keys.append(m)
        for k in keys:
            hits = self.by_lemma.get(k, set())
            if len(hits) == 1:
                return next(iter(hits)), ""
            if len(hits) > 1:
                return None, f"ambiguous object {raw!r}: " + ", ".join(sorted(hits))
        if re.match(r"^.+\.n\.\d+$", raw):
            return None, f"{raw} is not a class or concept of the graph (add it with `kg add-class {raw}` first)"
        return None, f"no class or concept of the graph matches {raw!r}"

    def task(self, text: str) -> tuple[str | None, str]:
        raw = text.strip()
        if raw in self.tasks:
            return raw, ""
        t = self._norm(raw)
        if not t:
            return None, "empty tail"
        if task_name(t) in self.task_by_key:
            return self.task_by_key[task_name(t)], ""
        words = re.findall(r"[a-z]+", t)
        lemmas = [self._morph(w, "v") or w for w in words]
        # the phrase starts with a task verb (longest first: "pick up the cup" -> pick_up)
        for n in (3, 2, 1):
            for seq in (words[:n], lemmas[:n]):
                if len(seq) == n and "_".join(seq) in self.task_by_key:
                    return self.task_by_key["_".join(seq)], ""
        found = []
        for i in range(len(words)):
            if words[i] in STOP:
                continue
            for n in (2, 1):
                for seq in (words[i:i + n], lemmas[i:i + n]):
                    key = "_".join(seq)
                    if len(seq) == n and key in self.task_by_key and self.task_by_key[key] not in found:
                        found.append(self.task_by_key[key])
        if len(found) == 1:
            return found[0], ""
        if len(found) > 1:
            return None, f"tail {raw!r} matches several tasks: " + ", ".join(found)
        return None, f"no task of the graph matches {raw!r} (add it with `kg add-task` first)"


def _rows(path: Path):
    """(line number, head, relation, tail, score or None, text) or (line number, None, reason, text)."""
    text = path.read_text(encoding="utf-8", errors="replace")
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")), "")
    jsonl = path.suffix.lower() in (".jsonl", ".json", ".ndjson") or first.lstrip().startswith("{")
    for i, line in enumerate(lines, 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        short = s if len(s) <= 120 else s[:117] + "..."
        if jsonl:
            try:
                obj = json.loads(s)
            except ValueError as exc:
                yield i, None, f"malformed JSON ({exc.msg})", short
                continue
            if not isinstance(obj, dict):
                yield i, None, "malformed: expected a JSON object", short
                continue
            head, rel = obj.get("head"), obj.get("relation")
            tails = obj.get("tail", obj.get("tails", obj.get("generations")))
            if not isinstance(head, str) or not isinstance(rel, str) or tails is None:
                yield i, None, "malformed: needs string fields head, relation and tail (or tails/generations)", short
                continue
            if isinstance(tails, str):
                tails, scores = [tails], [obj.get("score")]
            elif isinstance(tails, list):
                scores = obj.get("scores") or [obj.get("score")] * len(tails)
                if not isinstance(scores, list) or len(scores) != len(tails):
                    yield i, None, "malformed: scores must be a list as long as the tails", short
                    continue
            else:
                yield i, None, "malformed: tail must be a string or a list", short
                continue
            for tl, sc in zip(tails, scores):
                if not isinstance(tl, str):
                    yield i, None, f"malformed: tail {tl!r} is not a string", short
                    continue
                yield i, head, rel, tl, sc, short
        else:
            parts = [p.strip() for p in line.rstrip("\r\n").split("\t")]
            if i == 1 and [p.lower() for p in parts[:3]] == ["head", "relation", "tail"]:
                continue  # header
            if len(parts) not in (3, 4) or not all(parts[:3]):
                yield i, None, "malformed: expected head<TAB>relation<TAB>tail[<TAB>score]", short
                continue
            yield i, parts[0], parts[1], parts[2], (parts[3] if len(parts) == 4 else None), short


def _score(value) -> tuple[float | None, str]:
    if value is None or value == "":
        return None, ""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None, f"score {value!r} is not a number"
    if not math.isfinite(v) or not 0.0 <= v <= 1.0:
        return None, f"score {value!r} outside [0, 1] (convert log-probabilities first)"
    return v, ""


def read_edges(path: str | Path, data: KGData) -> tuple[list[Proposal], list[Unresolved]]:
    """Proposals (Used-For and Is-A, resolved to the graph's nodes) and every row that gave none.

    Duplicate rows of one edge merge into one proposal with the highest score; their line numbers
    are all in its evidence. A missing score gives ``score=None``.
    """
    path = Path(path)
    if not path.is_file():
        raise ImportFormatError(f"no such file: {path}")
    res = _Resolver(data)
    unresolved: list[Unresolved] = []
    merged: dict[tuple, Proposal] = {}
    lines_of: dict[tuple, list[int]] = {}
    for row in _rows(path):
        if row[1] is None:
            unresolved.append(Unresolved(row[0], row[3], row[2]))
            continue
        i, head, rel_raw, tail, sc, short = row
        rel = RELATION_MAP.get(re.sub(r"[\s-]", "", rel_raw).lower())
        if rel is None:
            unresolved.append(Unresolved(i, short, f"relation {rel_raw!r} not imported (only UsedFor, ObjectUse, IsA)"))
            continue
        score, why = _score(sc)
        if why:
            unresolved.append(Unresolved(i, short, why))
            continue
        h, why = res.object(head)
        if h is None:
            unresolved.append(Unresolved(i, short, why))
            continue
        t, why = res.task(tail) if rel == "used_for" else res.object(tail)
        if t is None:
            unresolved.append(Unresolved(i, short, why))
            continue
        if rel == "is_a" and t == h:
            unresolved.append(Unresolved(i, short, f"{h} cannot be a kind of itself"))
            continue
        key = (h, rel, t)
        lines_of.setdefault(key, []).append(i)
        old = merged.get(key)
        if old is None or (score is not None and (old.score is None or score > old.score)):
            merged[key] = Proposal(h, rel, t, score, "")
    out = []
    for key, p in merged.items():
        ls = lines_of[key]
        p.evidence = f"import:{path.name}:" + ",".join(map(str, ls))
        out.append(p)
    out.sort(key=lambda p: (min(lines_of[(p.head, p.relation, p.tail)]), p.head, p.tail))
    return out, unresolved
