"""One conformance suite, run on every backend (networkx, rdflib, oxigraph on disk, a live SPARQL server)."""
from __future__ import annotations

import json

import numpy as np
import pytest

import kg
from kg.errors import AmbiguousNameError, UnknownNodeError
from kg.records import ChangeSet, Edge, Node

MUG_TASKS = ["drink", "handover", "pour", "scoop"]


def test_empty_store_is_reported(spec):
    g = kg.open(spec, create=True)
    with pytest.raises(kg.graph.EmptyStoreError):
        g.stats()
    g.close()


def test_paper_graph_sizes(filled):
    _, g = filled
    sizes = {v: (g.stats(v)["nodes"], g.stats(v)["edges"]) for v in ("tasks", "wordnet", "tasks+wordnet")}
    assert sizes == {"tasks": (131, 693), "wordnet": (155, 106), "tasks+wordnet": (155, 799)}
    s = g.stats("tasks+wordnet")
    assert s["nodes_by_type"] == {"class": 75, "concept": 24, "task": 56}
    assert s["edges_by_source"] == {"stage1": 693, "wordnet": 106}


def test_records_round_trip_exactly(filled, shipped):
    _, g = filled
    assert g.data().nodes == shipped.nodes
    assert g.data().edges == shipped.edges


def test_affords_direct(filled):
    _, g = filled
    result = g.affords("mug.n.04")
    assert [a.task for a in result] == MUG_TASKS
    assert all(a.direct and a.score == 1.0 and a.evidence[0]["source"] == "stage1" for a in result)


def test_fast_path_agrees_with_generic_path(filled):
    _, g = filled
    for name in ("mug.n.04", "tongs.n.01", "sifter.n.01"):
        try:
            fast = g.backend.edges_from(name, "used_for")
        except NotImplementedError:
            continue
        generic = [e for e in g.data().edges.values() if e.head == name and e.relation == "used_for"]
        assert sorted(fast, key=lambda e: e.key) == sorted(generic, key=lambda e: e.key)
    for task in ("scoop", "pick_up", "lock"):
        try:
            fast = g.backend.edges_to(task, "used_for")
        except NotImplementedError:
            continue
        generic = [e for e in g.data().edges.values() if e.tail == task and e.relation == "used_for"]
        assert sorted(fast, key=lambda e: e.key) == sorted(generic, key=lambda e: e.key)


def test_affords_inherits_through_isa(filled):
    _, g = filled
    result = g.affords("vessel.n.03")
    tasks = [a.task for a in result]
    assert tasks[0] == "pour"  # every vessel below vessel.n.03 can pour except none
    assert not any(a.direct for a in result)
    top = result[0]
    assert top.evidence[0]["path"][0] == "vessel.n.03"
    assert 0 < result[-1].score <= top.score <= 1.0


def test_used_for(filled):
    _, g = filled
    classes = {e.head for e in g.used_for("scoop")}
    assert {"mug.n.04", "ladle.n.01", "trowel.n.01"} <= classes
    assert "knife.n.01" not in classes
    assert g.used_for("lock") == []
    assert {e.head for e in g.used_for("pick up")} == {e.head for e in g.used_for("pick_up")}


def test_show_and_hierarchy(filled):
    _, g = filled
    doc = g.show("container.n.01")
    assert doc["type"] == "concept" and doc["parents"] == ["instrumentality.n.03"]
    assert "vessel.n.03" in doc["children"] and doc["tasks"] == []
    mug = g.show("mug")
    assert mug["name"] == "mug.n.04" and mug["tasks"] == MUG_TASKS and mug["instance_count"] == 1
    assert g.ancestors("mug.n.04") == ["container.n.01", "entity.n.01", "instrumentality.n.03", "vessel.n.03"]
    assert "sifter.n.01" in g.descendants("strainer.n.01")
    assert g.show("pour")["type"] == "task"


def test_name_errors(filled):
    _, g = filled
    with pytest.raises(UnknownNodeError) as err:
        g.affords("mugg")
    assert "mug.n.04" in str(err.value)
    with pytest.raises(AmbiguousNameError) as err:
        g.show("spatula")
    assert "spatula.n.01" in str(err.value) and "spatula.n.02" in str(err.value)


def test_adjacency_is_identical_on_every_backend(filled, shipped):
    _, g = filled
    ref = kg.KnowledgeGraph(kg.backends.registry.backend_class("networkx")())
    ref.replace(shipped)
    for variant in ("tasks", "wordnet", "tasks+wordnet"):
        a, b = g.adjacency(variant), ref.adjacency(variant)
        assert a.digest == b.digest
        assert a.texts == b.texts and sum(x is not None for x in a.glosses) > 0  # the glosses survive every store
        assert a.edge_index.shape == (2, {"tasks": 693, "wordnet": 106, "tasks+wordnet": 799}[variant])
        assert a.edge_index.dtype == np.int64 and a.node_type.shape == (a.num_nodes,)


def test_edit_round_trips_with_scores_and_survives_reopen(filled):
    spec, g = filled
    new_class = Node("cleaver.n.01", "class", "cleaver", "user")
    changes = ChangeSet(
        add_nodes=[new_class],
        add_edges=[
            Edge("cleaver.n.01", "is_a", "knife.n.01", "wordnet"),
            Edge("cleaver.n.01", "used_for", "cut", "generated:embedding", 0.81, "gloss ~ cut"),
        ],
    )
    g.apply(changes)
    g.close()
    g2 = kg.open(spec)
    try:
        e = g2.data().edges[("cleaver.n.01", "used_for", "cut", "generated:embedding")]
        assert e.score == pytest.approx(0.81) and e.evidence == "gloss ~ cut"
        assert g2.stats("tasks+wordnet")["nodes"] == 156
        assert g2.stats("tasks+wordnet+generated", min_score=0.9)["edges"] == 800
        assert g2.stats("tasks+wordnet+generated", min_score=0.8)["edges"] == 801
        # the new class inherits tasks through Is-A when asked for curated edges only
        assert "cut" in [a.task for a in g2.affords("cleaver.n.01", variant="tasks+wordnet")]
        g2.apply(ChangeSet(remove_edges=[e]))
        assert ("cleaver.n.01", "used_for", "cut", "generated:embedding") not in g2.data().edges
    finally:
        g2.close()


def test_sparql_with_full_iris(filled):
    _, g = filled
    q = ("SELECT ?t WHERE { GRAPH ?g { <https://w3id.org/tog/synset/mug.n.04> "
         "<https://w3id.org/tog/vocab#usedFor> ?t } }")
    res = g.sparql(q)
    got = sorted(str(r[0]).rsplit("/", 1)[1] for r in res.rows)
    assert got == MUG_TASKS
    assert json.loads(json.dumps(res.to_json()))["head"]["vars"] == ["t"]


@pytest.mark.parametrize("fmt", ["ttl", "nt", "trig", "nq", "jsonld"])
def test_export_round_trips(filled, fmt, tmp_path, shipped):
    _, g = filled
    out = tmp_path / f"x.{fmt}"
    g.export(fmt, out)
    back = kg.open(str(out)).data()
    assert back.nodes == shipped.nodes and back.edges == shipped.edges
