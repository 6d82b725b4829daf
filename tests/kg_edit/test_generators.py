from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from kg import generators, wordnet
from kg.errors import TogError, UnknownNodeError
from kg.generators.base import FeatureGenerator, Proposal, used_for_table
from kg.records import Node


@pytest.fixture(scope="module")
def with_cleaver(shipped):
    d = shipped.copy()
    d.add_node(Node("cleaver.n.01", "class", "cleaver", "user", gloss=wordnet.gloss("cleaver.n.01")))
    nodes, edges = wordnet.attach("cleaver.n.01", d)
    for n in nodes:
        d.add_node(n)
    for e in edges:
        d.add_edge(e)
    return d


def test_registry():
    assert [generators.get(n).name for n in generators.NAMES] == ["embedding", "wordnet", "both"]
    with pytest.raises(generators.UnknownGeneratorError, match="choose one of"):
        generators.get("comet")


def test_kg_import_does_not_import_torch():
    code = "import kg, kg.wordnet, kg.generators, kg.generators.embedding, kg.generators.both, sys; print('torch' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "False", r.stderr


@pytest.mark.parametrize("method", ["embedding", "wordnet", "both"])
def test_cut_ranks_high_for_cleaver(with_cleaver, method):
    before = dict(with_cleaver.edges)
    ps = generators.get(method).propose(with_cleaver, head="cleaver.n.01", top_k=10)
    assert with_cleaver.edges == before  # generators never write
    assert len(ps) == 10 and all(isinstance(p, Proposal) for p in ps)
    tails = [p.tail for p in ps]
    assert "cut" in tails and {"cut", "slice"} & set(tails[:5]), tails
    assert all(0.0 <= p.score <= 1.0 for p in ps)
    assert [p.score for p in ps] == sorted((p.score for p in ps), reverse=True)
    assert all(p.head == "cleaver.n.01" and p.relation == "used_for" and p.evidence.startswith(method) for p in ps)
    # far-fetched tasks stay low
    allp = {p.tail: p.score for p in generators.get(method).propose(with_cleaver, head="cleaver.n.01", top_k=None)}
    assert allp["cut"] > allp["pour"] and allp["cut"] > allp["drink"]


def test_task_direction_and_filters(shipped):
    g = generators.get("both")
    ps = g.propose(shipped, task="pour", top_k=None)
    known = {c for c, ts in used_for_table(shipped).items() if "pour" in ts}
    assert ps and not ({p.head for p in ps} & known)  # only edges the graph lacks
    assert all(p.tail == "pour" for p in ps)
    hi = g.propose(shipped, task="pour", top_k=None, min_score=0.5)
    assert all(p.score >= 0.5 for p in hi) and len(hi) < len(ps)
    assert g.propose(shipped, task="pick up", top_k=3)[0].tail == "pick_up"
    e = ps[0].to_edge(g.source)
    assert e.source == "generated:both" and e.score == ps[0].score and e.generated


def test_held_out_task_recovers_its_classes(shipped):
    # remove 'pour' entirely and ask which classes could pour: the removed classes must rank high
    rest = FeatureGenerator._without(shipped, task="pour")
    gold = {c for c, ts in used_for_table(shipped).items() if "pour" in ts}
    ps = generators.get("embedding").propose(rest, task="pour", top_k=10)
    hits = sum(p.head in gold for p in ps)
    assert hits >= 6, [p.head for p in ps]


def test_scores_are_calibrated_on_the_known_table(shipped):
    """Mean predicted probability for a held-out class matches the base rate of Used-For edges."""
    table = used_for_table(shipped)
    classes = sorted(table)[::8]
    g = generators.get("wordnet")
    preds, ys = [], []
    for c in classes:
        rest = FeatureGenerator._without(shipped, head=c)
        for p in g.propose(rest, head=c, top_k=None):
            preds.append(p.score)
            ys.append(p.tail in table[c])
    base = np.mean(ys)
    assert abs(np.mean(preds) - base) < 0.06
    preds, ys = np.array(preds), np.array(ys)
    assert ys[preds >= 0.5].mean() > ys[preds < 0.2].mean() + 0.3


def test_bad_queries(shipped):
    g = generators.get("wordnet")
    with pytest.raises(TogError, match="exactly one"):
        g.propose(shipped)
    with pytest.raises(TogError, match="exactly one"):
        g.propose(shipped, head="mug.n.04", task="pour")
    with pytest.raises(UnknownNodeError):
        g.propose(shipped, task="fly")


def test_embedding_cache_avoids_the_model(shipped, tmp_path, monkeypatch):
    from kg.generators.embedding import TextEmbedder

    te = TextEmbedder(tmp_path / "e.npz")
    v = te.embed(["used to cut", "knife: edge tool"])
    assert v.shape == (2, 384) and np.allclose(np.linalg.norm(v, axis=1), 1, atol=1e-4)
    assert float(v[0] @ v[1]) > 0.3
    te2 = TextEmbedder(tmp_path / "e.npz")
    monkeypatch.setattr(te2, "model", lambda: (_ for _ in ()).throw(AssertionError("model loaded")))
    assert np.allclose(te2.embed(["knife: edge tool"]), v[1:])
