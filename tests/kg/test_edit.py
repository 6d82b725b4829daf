"""Ontology edits on every backend (one suite), validation and diff."""
from __future__ import annotations

import pytest

import kg
import kg.records
from kg import edit
from kg.errors import ReadOnlyError, TogError, UnknownNodeError
from kg.records import Edge, Node


def test_task_edits_round_trip(filled):
    spec, g = filled
    g.apply(edit.add_task(g.data(), "chop", like="cut"))
    assert {e.head for e in g.used_for("chop")} == {e.head for e in g.used_for("cut")}
    g.apply(edit.link(g.data(), "mug.n.04", "chop"))
    g.close()
    g = kg.open(spec)  # a new process would see the same
    assert ("mug.n.04", "used_for", "chop", "user") in g.data().edges
    g.apply(edit.unlink(g.data(), "mug.n.04", "chop"))
    assert "chop" not in [a.task for a in g.affords("mug.n.04")]
    g.apply(edit.remove_task(g.data(), "chop"))
    assert "chop" not in g.data().nodes and g.stats()["edges"] == 799
    assert edit.validate(g.data()) == []
    g.close()


def test_remove_class_reattaches_children(filled):
    _, g = filled
    g.apply(edit.remove_class(g.data(), "mug.n.04"))
    assert "mug.n.04" not in g.data().nodes
    assert g.show("beer_mug.n.01")["parents"] == ["vessel.n.03"]
    assert edit.validate(g.data()) == []
    assert g.stats("tasks")["nodes"] == 130


def test_generated_edges_round_trip_with_scores(filled):
    spec, g = filled
    from collections import namedtuple

    Proposal = namedtuple("Proposal", "head relation tail score evidence")  # what a generator returns
    props = [Proposal("mug.n.04", "used_for", "stir", 0.72, "embedding: mug ~ stir"),
             Proposal("knife.n.01", "used_for", "pour", 0.31, "embedding: knife ~ pour")]
    g.apply(edit.accept(props, "embedding"))
    g.close()
    g = kg.open(spec)
    e = g.data().edges[("mug.n.04", "used_for", "stir", "generated:embedding")]
    assert e.score == pytest.approx(0.72) and e.evidence == "embedding: mug ~ stir"
    assert g.stats("tasks+wordnet+generated", min_score=0.6)["edges"] == 800
    assert g.stats("tasks+wordnet+generated", min_score=0.3)["edges"] == 801
    assert g.stats("tasks+wordnet")["edges"] == 799
    g.close()


def test_accept_leaves_out_edges_already_in_the_graph(filled):
    _, g = filled
    from collections import namedtuple

    Proposal = namedtuple("Proposal", "head relation tail score evidence")
    first = [Proposal("mug.n.04", "used_for", "stir", 0.72, "embedding: mug ~ stir")]
    g.apply(edit.accept(first, "embedding", existing=g.data()))
    again = [Proposal("mug.n.04", "used_for", "stir", 0.10, "rescored"),
             Proposal("knife.n.01", "used_for", "pour", 0.31, "embedding: knife ~ pour")]
    cs = edit.accept(again, "embedding", existing=g.data())
    assert [e.key for e in cs.add_edges] == [("knife.n.01", "used_for", "pour", "generated:embedding")]
    assert len(edit.accept(again, "embedding").add_edges) == 2  # without existing= every proposal is kept
    g.apply(cs)
    edges = g.data().edges
    assert edges[("mug.n.04", "used_for", "stir", "generated:embedding")].score == pytest.approx(0.72)
    assert ("knife.n.01", "used_for", "pour", "generated:embedding") in edges


@pytest.mark.parametrize("store", ["rdflib", "oxigraph"])
def test_rdf_store_edges_between_stored_nodes_of_every_type(tmp_path, shipped, store):
    """An RDF store finds the types of the stored ends of an edge (the IRI depends on the type)."""
    spec = f"rdflib:{tmp_path / 'kg.trig'}" if store == "rdflib" else f"oxigraph:{tmp_path / 'store'}"
    g = kg.open(spec, create=True)
    g.replace(shipped)
    g.apply(kg.records.ChangeSet(add_nodes=[Node("mug_1", "instance", "mug 1", "instances")]))
    before = g.data()
    concept = next(n for n in before.nodes.values() if n.type == "concept" and n.name != "entity.n.01")
    change = kg.records.ChangeSet(add_edges=[
        Edge("mug_1", "instance_of", "mug.n.04", "instances"),  # instance -> class
        Edge(concept.name, "used_for", "pour", "user"),  # concept -> task
        Edge("mug.n.04", "is_a", "entity.n.01", "user"),  # class -> concept
    ], remove_edges=[next(e for e in before.edges.values() if e.relation == "used_for")])
    g.apply(change)
    g.close()
    g = kg.open(spec)
    assert g.data().edges == change.apply_to(before).edges
    with pytest.raises(UnknownNodeError, match="teleport"):  # an end stored nowhere: nothing is written
        g.apply(kg.records.ChangeSet(add_edges=[Edge("mug.n.04", "used_for", "teleport", "user"),
                                                Edge("mug.n.04", "used_for", "drink", "user")]))
    assert g.data().edges == change.apply_to(before).edges
    g.close()


def test_edit_errors(filled):
    _, g = filled
    with pytest.raises(TogError, match="already exists"):
        edit.add_task(g.data(), "pour")
    with pytest.raises(UnknownNodeError):
        edit.link(g.data(), "mug.n.04", "teleport")
    with pytest.raises(TogError, match="not linked"):
        edit.unlink(g.data(), "knife.n.01", "drink")
    with pytest.raises(TogError, match="root"):
        edit.remove_class(g.data(), "entity.n.01")


def test_shipped_ontology_is_never_edited():
    g = kg.open()
    with pytest.raises(ReadOnlyError, match="kg init"):
        g.apply(edit.add_task(g.data(), "chop"))


def test_validate_finds_every_problem(shipped):
    data = shipped.copy()
    data.add_node(Node("loop_a.n.01", "concept", "loop a", "user"))
    data.add_node(Node("loop_b.n.01", "concept", "", "user"))
    data.add_edge(Edge("loop_a.n.01", "is_a", "loop_b.n.01", "user"))
    data.add_edge(Edge("loop_b.n.01", "is_a", "loop_a.n.01", "user"))
    data.add_node(Node("orphan.n.01", "class", "orphan", "user"))
    data.add_edge(Edge("mug.n.04", "used_for", "teleport", "user"))
    data.add_edge(Edge("pour", "used_for", "drink", "user"))
    data.add_edge(Edge("mug.n.04", "used_for", "stir", "generated:x", 1.7))
    problems = edit.validate(data)
    text = "\n".join(problems)
    assert "Is-A cycle" in text
    assert "orphan.n.01 does not reach entity.n.01" in text
    assert "unknown node teleport" in text
    assert "joins a task to a task" in text
    assert "score 1.7 outside [0, 1]" in text
    assert "loop_b.n.01: no label" in text
    assert len(problems) >= 7


def test_diff_by_source(shipped):
    b = shipped.copy()
    b.add_node(Node("chop", "task", "chop", "user"))
    b.add_edge(Edge("knife.n.01", "used_for", "chop", "user"))
    del b.edges[("mug.n.04", "used_for", "drink", "stage1")]
    d = edit.diff(shipped, b)
    assert [n.name for n in d["nodes_added"]["user"]] == ["chop"]
    assert [e.key for e in d["edges_added"]["user"]] == [("knife.n.01", "used_for", "chop", "user")]
    assert [e.key for e in d["edges_removed"]["stage1"]] == [("mug.n.04", "used_for", "drink", "stage1")]
    assert not d["nodes_removed"]


def test_add_class_from_wordnet_on_every_backend(filled):
    spec, g = filled
    g.apply(edit.add_class(g.data(), "cleaver"))
    g.apply(edit.add_class(g.data(), "corkscrew.n.01", label="corkscrew"))
    g.close()
    g = kg.open(spec)
    assert g.show("cleaver.n.01")["parents"] == ["knife.n.01"]
    assert "entity.n.01" in g.ancestors("corkscrew.n.01")
    assert g.data().nodes["cleaver.n.01"].gloss  # the WordNet definition is stored
    assert "cut" in [a.task for a in g.affords("cleaver.n.01")][:3]
    assert edit.validate(g.data()) == []
    with pytest.raises(TogError, match="already an object class"):
        edit.add_class(g.data(), "cleaver.n.01")
    g.apply(edit.remove_class(g.data(), "corkscrew.n.01"))
    assert "opener.n.03" not in g.data().nodes  # its now childless concept went with it
    g.close()
