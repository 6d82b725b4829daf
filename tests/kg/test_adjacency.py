"""One home per concern: the pure adjacency export, the one networkx shape, the one JSON shape."""
from __future__ import annotations

import json

import numpy as np
import pytest

import kg
from kg.adjacency import NODE_TYPES, RELATIONS, adjacency
from kg.backends.base import Backend
from kg.backends.registry import BUILTIN, backend_class
from kg.records import from_json, to_json
from kg.vocab import NODE_TYPES as VOCAB_TYPES
from kg.vocab import RELATIONS as VOCAB_RELATIONS


def test_adjacency_from_records_equals_the_graphs(shipped):
    g = kg.open()
    for variant in ("tasks", "wordnet", "tasks+wordnet"):
        a, b = adjacency(shipped, variant), g.adjacency(variant)
        assert a.digest == b.digest and np.array_equal(a.edge_score, b.edge_score) and a.labels == b.labels
    pruned = shipped.copy()
    del pruned.edges[("mug.n.04", "used_for", "pour", "stage1")]
    a = adjacency(pruned, "tasks")
    assert a.num_edges == 692 and a.digest != adjacency(shipped, "tasks").digest
    assert NODE_TYPES == tuple(VOCAB_TYPES) and RELATIONS == tuple(VOCAB_RELATIONS)


def test_glosses_are_exported_beside_the_labels_but_not_digested(shipped):
    from dataclasses import replace

    from kg.adjacency import node_text

    a = adjacency(shipped, "tasks+wordnet")
    assert len(a.glosses) == a.num_nodes and len(a.texts) == a.num_nodes
    bare = replace(a, glosses=())
    assert bare.digest == a.digest and bare.texts == tuple(lab.replace("_", " ") for lab in a.labels)
    assert node_text("pick_up") == "pick up" and node_text("mug", "a drinking vessel") == "mug: a drinking vessel"
    assert node_text("mug", "  ") == "mug"
    with pytest.raises(ValueError, match="glosses for"):
        replace(a, glosses=("one",))


def test_nodes_by_type_and_name(shipped):
    from dataclasses import replace

    a = adjacency(shipped, "tasks+wordnet")
    tasks = a.nodes_of_type("task")
    assert tasks == [n for n, k in zip(a.names, a.node_type) if NODE_TYPES[k] == "task"] and "pour" in tasks
    tasks.append("not a task")  # a copy: the cached names stay as they are
    assert "not a task" not in a.nodes_of_type("task")
    assert a.index_of_type("pour", "task") == a.index("pour") and a.names[a.index_of_type("mug.n.04", "class")] == "mug.n.04"
    assert a.index_of_type("pour", "class") is None and a.index_of_type("no such node", "task") is None
    last = NODE_TYPES[int(a.node_type[-1])]
    assert a.nodes_of_type(last)[-1] == a.names[-1]  # fills a's cache of that type
    b = replace(a, names=a.names[:-1] + ("renamed",), labels=a.labels)  # a new graph: its own cache
    assert b.nodes_of_type(last)[-1] == "renamed" and b.index_of_type("renamed", last) == len(a.names) - 1


def test_networkx_view_round_trips(shipped):
    from kg.networkx_view import from_networkx, to_networkx

    g = to_networkx(shipped)
    assert (g.number_of_nodes(), g.number_of_edges()) == (155, 799)
    back = from_networkx(g)
    assert back.nodes == shipped.nodes and back.edges == shipped.edges


def test_json_round_trips(shipped):
    doc = json.loads(json.dumps(to_json(shipped)))
    assert doc["format"] == "tog-kg/1"
    back = from_json(doc)
    assert back.nodes == shipped.nodes and back.edges == shipped.edges


def test_every_builtin_backend_says_how_a_spec_opens_it():
    for name in BUILTIN:
        cls = backend_class(name)
        assert issubclass(cls, Backend) and cls.from_spec.__func__ is not Backend.from_spec.__func__, name
