"""The shipped ontology is exactly what the paper's tables say."""
from __future__ import annotations

import os

import pytest

import kg
from kg.cache import read_ontology
from kg.paper import build, default_paper
from kg.rdf import read_file
from ontologies import SHIPPED

PAPER = default_paper()


@pytest.fixture(scope="module")
def paper_data():
    if PAPER is None:
        if os.environ.get("CI"):
            pytest.fail("the paper (../shared/seed/taskgrasp-corl2020.tex) must be beside the repository in CI")
        pytest.skip("paper source not found beside the repository")
    return build(PAPER.read_text(encoding="utf-8"))


def test_committed_file_equals_what_the_paper_builds(paper_data):
    shipped = read_file(SHIPPED)
    assert shipped.nodes == paper_data.nodes
    assert shipped.edges == paper_data.edges


def test_paper_counts(paper_data):
    types = [n.type for n in paper_data.nodes.values()]
    assert types.count("class") == 75 and types.count("concept") == 24 and types.count("task") == 56
    rels = [e.relation for e in paper_data.edges.values()]
    assert rels.count("is_a") == 106 and rels.count("used_for") == 693
    assert sum(n.instance_count or 0 for n in paper_data.nodes.values()) == 190
    assert "lock" in paper_data.nodes and not [e for e in paper_data.edges.values() if e.tail == "lock"]
    assert paper_data.nodes["pick_up"].label == "pick up"
    assert paper_data.problems() == []


def test_every_class_reaches_entity():
    g = kg.open()
    for name, node in g.data().nodes.items():
        if node.type in ("class", "concept") and name != "entity.n.01":
            assert "entity.n.01" in g.ancestors(name), name


def test_cache_returns_the_same_records(tmp_path):
    first = read_ontology(SHIPPED)
    second = read_ontology(SHIPPED)  # from the JSON cache
    assert first.nodes == second.nodes and first.edges == second.edges


def test_malformed_file_is_one_clear_error(tmp_path):
    bad = tmp_path / "bad.ttl"
    bad.write_text("@prefix tog: <https://w3id.org/tog/vocab#> .\n<a> <b> ", encoding="utf-8")
    with pytest.raises(kg.errors.OntologyFormatError) as err:
        kg.open(str(bad)).stats()
    assert "bad.ttl" in str(err.value) and "\n" not in str(err.value)


def test_hand_written_turtle_is_read_with_user_source(tmp_path):
    f = tmp_path / "mine.ttl"
    f.write_text(
        """@prefix tog: <https://w3id.org/tog/vocab#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
<https://w3id.org/tog/synset/cleaver.n.01> a tog:ObjectClass ; rdfs:label "cleaver" ;
    rdfs:subClassOf <https://w3id.org/tog/synset/knife.n.01> ; tog:usedFor <https://w3id.org/tog/task/chop> .
<https://w3id.org/tog/synset/knife.n.01> a tog:Concept .
<https://w3id.org/tog/task/chop> a tog:Task .
""",
        encoding="utf-8",
    )
    data = kg.open(str(f)).data()
    assert data.nodes["cleaver.n.01"].label == "cleaver"
    assert ("cleaver.n.01", "used_for", "chop", "user") in data.edges
    assert ("cleaver.n.01", "is_a", "knife.n.01", "user") in data.edges


def test_classes_and_concepts_carry_their_wordnet_gloss_which_tells_homonyms_apart(paper_data):
    from kg.adjacency import adjacency

    for name, node in paper_data.nodes.items():
        assert (node.gloss is not None) == (node.type in ("class", "concept")), name
    adj = adjacency(kg.open().data(), "tasks+wordnet")
    texts = dict(zip(adj.names, adj.texts))
    assert adj.labels[adj.index("fork.n.01")] == adj.labels[adj.index("fork.n.04")] == "fork"
    assert texts["fork.n.01"] == "fork: cutlery used for serving and eating food"
    assert texts["fork.n.04"].startswith("fork: an agricultural tool")
    assert texts["pick_up"] == "pick up"  # tasks: the label
