"""The GCN: normalisation, the batched shared-graph implementation vs the replicated reference."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from model_helpers import EDGES, NODES, make_adjacency
from grasp.model.errors import ConfigError, TogError
from grasp.model.gcn import KnowledgeGCN, adjacency_matrix, normalize_adjacency, replicated_forward


def test_normalize_two_nodes():
    a = torch.tensor([[0.0, 1.0], [1.0, 0.0]])
    assert torch.allclose(normalize_adjacency(a), torch.full((2, 2), 0.5))


def test_normalize_path_graph_by_hand():
    a = torch.tensor([[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]])  # degrees with I: 2, 3, 2
    d = torch.tensor([2.0, 3.0, 2.0])
    expect = (a + torch.eye(3)) / torch.sqrt(d[:, None] * d[None, :])
    assert torch.allclose(normalize_adjacency(a), expect)


def test_normalize_sparse_equals_dense_and_spectrum():
    g = torch.Generator().manual_seed(1)
    a = (torch.rand(30, 30, generator=g) < 0.1).float()
    a = torch.maximum(a, a.t()).fill_diagonal_(0)
    dense = normalize_adjacency(a)
    sparse = normalize_adjacency(a.to_sparse())
    assert sparse.is_sparse
    assert torch.allclose(sparse.to_dense(), dense, atol=1e-6)
    assert torch.allclose(dense, dense.t())
    ev = torch.linalg.eigvalsh(dense.double())
    assert ev.max() <= 1 + 1e-6 and ev.min() > -1  # renormalisation trick keeps the spectrum in (-1, 1]


def test_adjacency_matrix_symmetric_binary_and_scores(adj):
    a = adjacency_matrix(adj)
    assert a.shape == (adj.num_nodes, adj.num_nodes)
    assert torch.equal(a, a.t()) and a.diagonal().abs().sum() == 0
    assert a.sum() == 2 * len(EDGES)
    i, j = adj.index("mug.n.04"), adj.index("pour")
    assert a[i, j] == a[j, i] == 1
    scores = np.linspace(0.1, 1.0, len(EDGES))
    w = adjacency_matrix(make_adjacency(scores=scores), "score")
    assert w[i, j] == pytest.approx(scores[EDGES.index(("mug.n.04", "pour", "used_for"))])
    with pytest.raises(ConfigError):
        adjacency_matrix(adj, "cosine")
    assert issubclass(ConfigError, TogError)


def test_adjacency_matrix_drops_self_loops_and_merges_directions():
    nodes = NODES[:3]
    edges = [("cup.n.01", "cup.n.01", "is_a"), ("cup.n.01", "mug.n.04", "is_a"), ("mug.n.04", "cup.n.01", "is_a")]
    a = adjacency_matrix(make_adjacency(nodes, edges))
    assert a.diagonal().sum() == 0 and a.sum() == 2


def _case(adj, b=6, d=12, seed=0):
    g = torch.Generator().manual_seed(seed)
    x = torch.randn(adj.num_nodes, d, generator=g)
    gx = torch.randn(b, d, generator=g)
    tasks = [adj.index(n) for n in adj.nodes_of_type("task")]
    classes = [adj.index(n) for n in adj.nodes_of_type("class")]
    t = torch.tensor([tasks[i % len(tasks)] for i in range(b)])
    c = torch.tensor([classes[(i * 3) % len(classes)] for i in range(b)])  # repeats: shared classes
    return x, gx, t, c


@pytest.mark.parametrize("sparse", [True, False])
@pytest.mark.parametrize("bias", [True, False])
def test_batched_equals_replicated_forward_and_backward(adj, sparse, bias):
    torch.manual_seed(0)
    gcn = KnowledgeGCN(adjacency_matrix(adj), 13, 16, layers=4, bias=bias, sparse=sparse)
    for p in gcn.biases:
        torch.nn.init.normal_(p)  # non-zero biases so they are checked too
    x, gx, t, c = _case(adj)
    x.requires_grad_(True)
    gx.requires_grad_(True)
    fast = gcn(x, gx, t, c, all_nodes=True)
    ref = replicated_forward(gcn, x, gx, t, c, all_nodes=True)
    assert fast.shape == ref.shape == (6, adj.num_nodes + 1, 16)
    assert (ref.abs() > 0).float().mean() > 0.2  # not all ReLU-dead: the check is meaningful
    torch.testing.assert_close(fast, ref, rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(gcn(x, gx, t, c), ref[:, -1], rtol=1e-5, atol=1e-5)
    params = [x, gx, *gcn.parameters()]
    g1 = torch.autograd.grad((fast * torch.arange(16.0)).sum(), params)
    g2 = torch.autograd.grad((ref * torch.arange(16.0)).sum(), params)
    for a, b in zip(g1, g2):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-4)


def test_batched_equals_replicated_weighted_edges_and_dense_reference():
    scores = np.linspace(0.2, 0.9, len(EDGES))
    adj = make_adjacency(scores=scores)
    torch.manual_seed(1)
    gcn = KnowledgeGCN(adjacency_matrix(adj, "score"), 13, 8, layers=6)
    x, gx, t, c = _case(adj, b=3, seed=2)
    ref = replicated_forward(gcn, x, gx, t, c, sparse=False)
    torch.testing.assert_close(gcn(x, gx, t, c), ref, rtol=1e-5, atol=1e-5)


def test_grasp_node_sees_its_class_and_task():
    """Change only the class of a sample: its output changes, the other samples' do not."""
    adj = make_adjacency()
    torch.manual_seed(0)
    gcn = KnowledgeGCN(adjacency_matrix(adj), 13, 16, layers=3)
    x, gx, t, c = _case(adj, b=4)
    out = gcn(x, gx, t, c)
    c2 = c.clone()
    c2[1] = adj.index("knife.n.01") if c[1] != adj.index("knife.n.01") else adj.index("cup.n.01")
    out2 = gcn(x, gx, t, c2)
    assert not torch.allclose(out[1], out2[1])
    torch.testing.assert_close(out[[0, 2, 3]], out2[[0, 2, 3]])
    assert c[2] == adj.index("mug.n.04")  # pour and drink are 2 hops from its grasp node
    t2 = t.clone()
    t2[2] = adj.index("pour") if t[2] != adj.index("pour") else adj.index("drink")
    assert not torch.allclose(gcn(x, gx, t2, c)[2], out[2])
    t3 = t.clone()
    t3[2] = adj.index("lock") if t[2] != adj.index("lock") else adj.index("cut")  # > 3 hops away
    torch.testing.assert_close(gcn(x, gx, t3, c)[2], gcn(x, gx, t3 * 0 + adj.index("cut"), c)[2])


def test_isolated_node_and_any_variant_plug_in():
    """A generated-edge variant with a new node and extra edges runs unchanged."""
    nodes = NODES + [("spatula.n.01", "spatula", "class")]
    edges = EDGES + [("spatula.n.01", "scoop", "used_for"), ("spatula.n.01", "lock", "used_for")]
    adj = make_adjacency(nodes, edges, variant="tasks+generated", scores=[1.0] * len(EDGES) + [0.7, 0.4])
    gcn = KnowledgeGCN(adjacency_matrix(adj, "score"), 13, 8, layers=2)
    x, gx, t, c = _case(adj, b=2)
    c[0] = adj.index("spatula.n.01")
    torch.testing.assert_close(gcn(x, gx, t, c), replicated_forward(gcn, x, gx, t, c))
