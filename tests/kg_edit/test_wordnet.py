from __future__ import annotations

import math
import os
import subprocess
import sys
import time

import pytest

from kg import wordnet as W
from kg.errors import AmbiguousNameError, TogError, UnknownNodeError
from kg.records import Node


def test_install_layout_and_idempotent(wordnet_data):
    d = wordnet_data / "corpora" / "wordnet"
    assert d.parent.parent == wordnet_data and str(wordnet_data).startswith(os.environ["TOG_NLTK_DATA"])
    lex = (d / "lexnames").read_text().splitlines()
    assert len(lex) == 45 and lex[3] == "03\tnoun.Tops\t1" and lex[44] == "44\tadj.ppl\t3"
    assert (d / "data.noun").stat().st_size == (W.DEBIAN_DIR / "data.noun").stat().st_size
    before = (d / "data.noun").stat().st_mtime_ns
    t = time.time()
    assert W.install() == wordnet_data
    assert time.time() - t < 1.0
    assert (d / "data.noun").stat().st_mtime_ns == before  # not copied again


def test_reader_is_wordnet_30_from_the_installed_copy(wordnet_data):
    wn = W.wordnet()
    assert wn.get_version() == "3.0"
    assert str(wordnet_data) in str(wn.root)
    path = [s.name() for s in wn.synset("mug.n.04").hypernym_paths()[0]]
    assert path[0] == "entity.n.01" and "drinking_vessel.n.01" in path and path[-1] == "mug.n.04"


def test_missing_wordnet_is_one_clear_line(tmp_path, monkeypatch):
    monkeypatch.setenv("TOG_NLTK_DATA", str(tmp_path / "empty"))
    with pytest.raises(W.WordNetMissingError) as ei:
        W.wordnet()
    msg = str(ei.value)
    assert "\n" not in msg and "make setup" in msg and "python -m kg.wordnet --install" in msg
    assert isinstance(ei.value, TogError)


def test_cli_install(tmp_path):
    env = dict(os.environ, TOG_NLTK_DATA=str(tmp_path))
    r = subprocess.run([sys.executable, "-m", "kg.wordnet", "--install"], env=env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "nltk_data" / "corpora" / "wordnet" / "lexnames").is_file()


def test_resolve_synset_names_and_lemmas():
    assert W.resolve_synset("cleaver") == "cleaver.n.01"
    assert W.resolve_synset("cleaver.n.01") == "cleaver.n.01"
    assert W.resolve_synset("corkscrew") == "corkscrew.n.01"  # spiral.n.01 also has the lemma
    assert W.resolve_synset("Rolling Pin") == "rolling_pin.n.01"


def test_ambiguous_lemma_lists_candidates_with_glosses():
    with pytest.raises(AmbiguousNameError) as ei:
        W.resolve_synset("knife")
    e = ei.value
    assert e.candidates == ["knife.n.01", "knife.n.02"]
    assert "edge tool" in e.glosses[0] and "weapon" in e.glosses[1]
    assert "knife.n.01 (edge tool" in str(e) and "\n" not in str(e)


def test_unknown_and_non_noun_synsets():
    with pytest.raises(UnknownNodeError) as ei:
        W.resolve_synset("cleaver.n.07")
    assert "cleaver.n.01" in ei.value.suggestions
    with pytest.raises(UnknownNodeError):
        W.resolve_synset("qwzxcvbnm")
    with pytest.raises(TogError) as ei:
        W.resolve_synset("cut.v.01")
    assert "verb synset" in str(ei.value) and "noun" in str(ei.value)
    with pytest.raises(TogError) as ei:
        W.resolve_synset("quickly")
    assert "no noun sense" in str(ei.value)


def test_gloss_and_label():
    assert W.gloss("cleaver.n.01").startswith("a butcher's knife")
    assert W.label("beer_mug.n.01") == "beer mug"


def test_information_content_semcor():
    ic = W.information_content()
    assert set(ic) >= {"n", "v"}
    assert W.ic_of("entity.n.01") == pytest.approx(0.0, abs=1e-9)
    # propagation: a hypernym never has less probability mass than its hyponym
    assert W.ic_of("artifact.n.01") < W.ic_of("container.n.01") < W.ic_of("vessel.n.03") < W.ic_of("mug.n.04")
    assert 2.5 < W.ic_of("instrumentality.n.03") < 3.0  # just under the release's threshold with SemCor
    wn = W.wordnet()
    res = wn.synset("mug.n.04").res_similarity(wn.synset("cup.n.01"), ic)
    assert res == pytest.approx(W.ic_of("container.n.01"))  # their lowest common hypernym
    assert math.isfinite(wn.synset("mug.n.04").lin_similarity(wn.synset("cup.n.01"), ic))


def test_compress_paths_rebuilds_the_papers_hierarchy(shipped):
    gold = {(e.head, e.tail) for e in shipped.edges.values() if e.relation == "is_a"}
    classes = [n for n, nd in shipped.nodes.items() if nd.type == "class"]
    assert W.compress_paths(classes) == gold
    # without the parent-name rule the hierarchy keeps e.g. kitchen_utensil under utensil
    loose = W.compress_paths(classes, W.Rules(drop_name_contains_parent=False))
    assert loose != gold


def test_attach_cleaver_under_knife(shipped):
    nodes, edges = W.attach("cleaver.n.01", shipped)
    assert nodes == []
    assert [(e.head, e.relation, e.tail, e.source) for e in edges] == [("cleaver.n.01", "is_a", "knife.n.01", "wordnet")]


def _reaches_root(data, start):
    parents = {}
    for e in data.edges.values():
        if e.relation == "is_a":
            parents.setdefault(e.head, set()).add(e.tail)
    seen, todo = set(), [start]
    while todo:
        n = todo.pop()
        if n == W.ROOT:
            return True
        for p in parents.get(n, ()):
            if p not in seen:
                seen.add(p)
                todo.append(p)
    return False


def test_attach_new_concepts_end_in_existing_nodes(shipped):
    nodes, edges = W.attach("corkscrew", shipped)
    names = [n.name for n in nodes]
    assert names == ["opener.n.03"]  # shared with can_opener.n.01, so it survives the single-child rule
    op = nodes[0]
    assert op.type == "concept" and op.source == "wordnet" and op.label == "opener" and op.gloss
    assert {(e.head, e.tail) for e in edges} == {("corkscrew.n.01", "opener.n.03"), ("opener.n.03", "tool.n.01")}
    g = shipped.copy()
    g.add_node(Node("corkscrew.n.01", "class", "corkscrew", "user"))
    for n in nodes:
        g.add_node(n)
    for e in edges:
        g.add_edge(e)
    assert g.problems() == [] and _reaches_root(g, "corkscrew.n.01")


def test_attach_into_an_empty_graph_ends_at_entity():
    from kg.records import KGData

    nodes, edges = W.attach("mug.n.04", KGData())
    assert W.ROOT in [n.name for n in nodes]
    tails = {e.tail for e in edges}
    heads = {e.head for e in edges}
    assert W.ROOT in tails and "mug.n.04" in heads
    assert all(e.source == "wordnet" and e.relation == "is_a" for e in edges)


def test_leave_one_out_attach_reproduces_every_class(shipped):
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
    import bench_hierarchy as B

    gold = B.gold_edges(shipped)
    classes = sorted(n for n, nd in shipped.nodes.items() if nd.type == "class")[::5]
    r = B.leave_one_out(shipped, classes, gold, W.DEFAULT_RULES)
    assert r["share"] == 1.0 and r["precision"] == 1.0, r["wrong"]
