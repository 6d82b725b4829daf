"""Encoding a grasp once for several tasks gives the same logits as one pass per pair."""
from __future__ import annotations

import pytest
import torch

import kg
from grasp.model import GCNGraspConfig, build_model


@pytest.mark.parametrize("kind", ["gcngrasp", "sgn", "sgn-we"])
def test_forward_grouped_equals_forward(kind):
    torch.manual_seed(0)
    adj = kg.open().adjacency("tasks+wordnet")
    emb = torch.randn(adj.num_nodes, 16)
    model = build_model(kind, GCNGraspConfig.tiny(), adj, emb if kind != "sgn" else None).eval()
    points = torch.randn(3, 128 + 7, 4)  # (G, N, 4)
    points[..., 3] = 0
    points[:, 128:, 3] = 1
    group = torch.tensor([0, 0, 1, 2, 2, 2])
    t, c = model.node_indices(["pour", "drink", "cut", "pour", "scoop", "handover"],
                              ["mug.n.04", "mug.n.04", "knife.n.01", "cup.n.01", "cup.n.01", "cup.n.01"])
    with torch.no_grad():
        grouped = model.forward_grouped(points, group, t, c)
        single = model(points[group], t, c)
    assert torch.allclose(grouped, single, atol=1e-5)
    with pytest.raises(Exception, match="group must be"):
        model.forward_grouped(points, torch.tensor([0, 5]), t[:2], c[:2])
