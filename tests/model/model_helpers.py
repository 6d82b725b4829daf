"""Small hand-built graphs for the model tests (the model sees graphs only as Adjacency).

A uniquely named module (not conftest) so that ``from model_helpers import ...`` cannot pick up
another test folder's conftest."""
from __future__ import annotations

import numpy as np
import torch

from kg.adjacency import NODE_TYPES, RELATIONS, Adjacency

# (name, label, type)
NODES = [
    ("cup.n.01", "cup", "class"),
    ("knife.n.01", "knife", "class"),
    ("mug.n.04", "mug", "class"),
    ("pan.n.01", "pan", "class"),
    ("container.n.01", "container", "concept"),
    ("vessel.n.03", "vessel", "concept"),
    ("cut", "cut", "task"),
    ("drink", "drink", "task"),
    ("lock", "lock", "task"),  # no edge at all, as in the paper's graph
    ("pour", "pour", "task"),
    ("scoop", "scoop", "task"),
    ("001_mug", "mug", "instance"),
    ("002_cup", "cup", "instance"),
    ("003_knife", "knife", "instance"),
]
EDGES = [  # head, tail, relation
    ("mug.n.04", "vessel.n.03", "is_a"), ("cup.n.01", "vessel.n.03", "is_a"),
    ("vessel.n.03", "container.n.01", "is_a"), ("pan.n.01", "container.n.01", "is_a"),
    ("mug.n.04", "pour", "used_for"), ("mug.n.04", "drink", "used_for"),
    ("cup.n.01", "pour", "used_for"), ("cup.n.01", "drink", "used_for"),
    ("cup.n.01", "scoop", "used_for"), ("knife.n.01", "cut", "used_for"),
    ("pan.n.01", "scoop", "used_for"),
    ("001_mug", "mug.n.04", "instance_of"), ("002_cup", "cup.n.01", "instance_of"),
    ("003_knife", "knife.n.01", "instance_of"),
]


def make_adjacency(nodes=NODES, edges=EDGES, variant="test", scores=None) -> Adjacency:
    names = tuple(n for n, _, _ in nodes)
    pos = {n: i for i, n in enumerate(names)}
    ei = np.array([[pos[h] for h, _, _ in edges], [pos[t] for _, t, _ in edges]], dtype=np.int64).reshape(2, -1)
    return Adjacency(
        names=names,
        labels=tuple(l for _, l, _ in nodes),
        node_type=np.array([NODE_TYPES.index(t) for _, _, t in nodes], dtype=np.int64),
        edge_index=ei,
        edge_type=np.array([RELATIONS.index(r) for _, _, r in edges], dtype=np.int64),
        edge_score=np.ones(len(edges)) if scores is None else np.asarray(scores, dtype=np.float64),
        variant=variant,
    )
