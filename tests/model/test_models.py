"""GCNGrasp and the baselines through the public API: forward, loss, training, score, checkpoints."""
from __future__ import annotations

import io

import numpy as np
import pytest
import torch

import kg
from model_helpers import EDGES, NODES, make_adjacency
from grasp.model import (MODELS, GCNGrasp, GCNGraspConfig, GraphMismatchError, InputError, RandomScorer,
                         SGN, SGNWordEmbedding, build_model, encode, preset)
from grasp.model.errors import ConfigError, TogError, UnknownNodeError

CFG = GCNGraspConfig.tiny()
N = CFG.encoder.num_points


def _pose(t):
    g = np.eye(4)
    g[:3, 3] = t
    return g


@pytest.fixture
def cloud():
    return np.random.default_rng(0).normal(size=(400, 3)) * [0.05, 0.02, 0.1]


@pytest.fixture
def grasps():
    rng = np.random.default_rng(1)
    return np.stack([_pose(rng.normal(size=3) * 0.05) for _ in range(6)])


def _batch(model, cloud, grasps, task, cls):
    enc = encode(cloud, grasps, N, seed=0)
    t, c = model.node_indices(task, cls)
    return enc.points, t.expand(len(grasps)), c.expand(len(grasps))


@pytest.mark.parametrize("kind", [n for n, m in MODELS.items() if m.network])  # the probe: tests/model/test_probe.py
def test_every_model_forward_loss_score(kind, adj, emb, cloud, grasps):
    torch.manual_seed(0)
    model = build_model(kind, CFG, adj, emb)
    pts, t, c = _batch(model, cloud, grasps, "pour", "mug.n.04")
    logits = model(pts, t, c)
    assert logits.shape == (6,) and torch.isfinite(logits).all()
    loss = model.loss(logits, torch.tensor([1, 0, 1, 0, 1, 0]))
    assert loss.ndim == 0 and loss > 0
    opt = model.optimizer()
    if kind == "random":
        assert opt is None and list(model.parameters()) == []
    else:
        loss.backward()
        opt.step()
    model.train()
    s = model.score(cloud, grasps, "pour", "mug")  # label works as well as the node name
    assert s.shape == (6,) and s.dtype == np.float32 and ((s >= 0) & (s <= 1)).all()
    assert model.training  # score restores the mode
    if kind != "random":
        assert np.array_equal(s, model.score(cloud, grasps, "pour", "mug.n.04"))  # deterministic


def test_gcngrasp_overfits_a_toy_problem(adj, emb, cloud):
    """Label = 1 when the grasp is above the object's centre: the model must learn it."""
    torch.manual_seed(0)
    model = GCNGrasp(CFG, adj, emb)
    z = np.linspace(-0.15, 0.15, 8)
    grasps = np.stack([_pose([0, 0, v]) for v in z])
    labels = torch.tensor((z > 0).astype(np.float32))
    pts, t, c = _batch(model, cloud, grasps, "drink", "cup.n.01")
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    first = None
    for step in range(60):
        loss = model.loss(model(pts, t, c), labels)
        first = first if first is not None else loss.item()
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert loss.item() < 0.5 * first
    model.train()  # BN in batch mode, as trained
    with torch.no_grad():
        p = torch.sigmoid(model(pts, t, c))
    assert ((p > 0.5).float() == labels).float().mean() >= 0.85


def test_gcngrasp_uses_the_graph(adj, emb, cloud, grasps):
    torch.manual_seed(0)
    model = GCNGrasp(CFG, adj, emb).eval()
    a = model.score(cloud, grasps, "pour", "mug.n.04")
    b = model.score(cloud, grasps, "cut", "knife.n.01")
    assert not np.allclose(a, b)


def test_frozen_and_finetuned_embeddings(adj, emb, cloud, grasps):
    frozen = GCNGrasp(CFG, adj, emb)
    assert all(p.data_ptr() != frozen.nodes.table.data_ptr() for p in frozen.parameters())
    tuned = GCNGrasp(CFG.with_(finetune_embeddings=True), adj, emb)
    pts, t, c = _batch(tuned, cloud, grasps, "pour", "mug.n.04")
    tuned(pts, t, c).sum().backward()
    assert tuned.nodes.table.grad is not None and tuned.nodes.table.grad.abs().sum() > 0
    we = SGNWordEmbedding(CFG, adj, emb)
    assert "nodes.table" in we.state_dict() and not any(n.startswith("nodes") for n, _ in we.named_parameters())


def test_sgn_learns_its_own_embeddings(adj):
    m = SGN(CFG, adj)
    assert m.embed.weight.shape == (adj.num_nodes, CFG.sgn_embed_dim) and m.embed.weight.requires_grad


def test_random_scores_are_uniform_and_seeded(adj, cloud, grasps):
    r = RandomScorer(CFG, adj, seed=3)
    s1 = r.score(cloud, np.repeat(grasps, 200, axis=0), "pour", "mug.n.04", batch_size=400)
    r.reseed(3)
    s2 = r.score(cloud, np.repeat(grasps, 200, axis=0), "pour", "mug.n.04", batch_size=400)
    assert np.array_equal(s1, s2)
    assert abs(s1.mean() - 0.5) < 0.05 and s1.min() < 0.05 and s1.max() > 0.95


def test_name_errors_are_tog_errors_with_suggestions(adj, emb, cloud, grasps):
    model = GCNGrasp(CFG, adj, emb)
    with pytest.raises(UnknownNodeError) as e:
        model.score(cloud, grasps, "poor", "mug.n.04")
    assert isinstance(e.value, TogError) and "pour" in e.value.suggestions
    with pytest.raises(UnknownNodeError):
        model.score(cloud, grasps, "pour", "pour")  # a task is not an object class
    with pytest.raises(UnknownNodeError):
        model.score(cloud, grasps, "pour", "001_mug")  # an instance is not a class
    pts, t, c = _batch(model, cloud, grasps, "pour", "mug.n.04")
    with pytest.raises(InputError):
        model(pts[..., :3], t, c)
    with pytest.raises(InputError):
        model(pts, t[:2], c)
    with pytest.raises(InputError):
        model(pts, t + 100, c)
    with pytest.raises(ConfigError):
        GCNGrasp(CFG, adj, emb[:3])
    with pytest.raises(ConfigError):
        build_model("pointnet", CFG, adj, emb)
    with pytest.raises(ConfigError):
        preset("huge")


def test_checkpoint_roundtrip_and_graph_mismatch(adj, emb, cloud, grasps):
    torch.manual_seed(0)
    m = GCNGrasp(CFG, adj, emb)
    m.eval()
    buf = io.BytesIO()
    torch.save(m.state_dict(), buf)
    buf.seek(0)
    state = torch.load(buf, weights_only=False)
    m2 = GCNGrasp(CFG, adj, emb)
    m2.load_state_dict(state)
    assert np.array_equal(m.score(cloud, grasps, "pour", "mug.n.04"), m2.score(cloud, grasps, "pour", "mug.n.04"))
    other = make_adjacency(NODES, EDGES[:-1], variant="tasks")
    with pytest.raises(GraphMismatchError):
        GCNGrasp(CFG, other, emb).load_state_dict(state)
    with pytest.raises(GraphMismatchError):
        SGNWordEmbedding(CFG, adj, emb).load_state_dict(state, strict=False)


def test_a_user_edited_variant_plugs_in(emb, cloud, grasps):
    nodes = NODES + [("spatula.n.01", "spatula", "class"), ("flip", "flip", "task")]
    edges = EDGES + [("spatula.n.01", "flip", "used_for"), ("spatula.n.01", "scoop", "used_for")]
    adj = make_adjacency(nodes, edges, variant="tasks+generated", scores=[1.0] * len(EDGES) + [0.8, 0.6])
    table = torch.randn(adj.num_nodes, 12)
    for kind in ("gcngrasp", "sgn", "sgn_we"):
        m = build_model(kind, CFG.with_(edge_weight="score"), adj, table)
        assert m.score(cloud, grasps, "flip", "spatula").shape == (6,)


def test_with_the_knowledge_layer():
    if not hasattr(kg, "open"):
        pytest.skip("kg.open is not implemented yet (knowledge layer written in parallel)")
    try:
        adj = kg.open().adjacency("tasks+wordnet")
    except TogError as e:
        pytest.skip(f"knowledge layer present but no default store: {e}")
    table = torch.randn(adj.num_nodes, 12)
    m = GCNGrasp(CFG, adj, table)
    task = adj.nodes_of_type("task")[0]
    cls = adj.nodes_of_type("class")[0]
    s = m.score(np.random.default_rng(0).random((300, 3)) * 0.1, np.eye(4)[None].repeat(3, 0), task, cls)
    assert s.shape == (3,)


def test_buffers_are_plain_tensors_for_ddp_and_devices(adj, emb, cloud, grasps):
    """DDP broadcasts every buffer and .to() moves them: no sparse-layout buffers."""
    import copy

    for sparse in (True, False):
        m = build_model("gcngrasp", CFG.with_(gcn_sparse=sparse), adj, emb)
        assert all(b.layout == torch.strided for b in m.buffers())
        m2 = copy.deepcopy(m).double().float()
        assert np.allclose(m.score(cloud, grasps, "pour", "mug.n.04"), m2.score(cloud, grasps, "pour", "mug.n.04"))
    assert isinstance(build_model("sgn-we", CFG, adj, emb), SGNWordEmbedding)  # the CLI's spelling


def test_the_fused_optimiser_steps_as_the_per_tensor_loop(adj, emb, cloud, grasps):
    """``GraspModel.optimizer`` is PyTorch's fused Adam on the CPU: from the same weights and
    gradients its steps are those of the per-tensor Adam up to rounding."""
    torch.manual_seed(0)
    model = GCNGrasp(CFG, adj, emb)
    params = [p for p in model.parameters() if p.requires_grad]
    fused = model.optimizer()
    assert fused.defaults["fused"]
    copies = [p.detach().clone().requires_grad_() for p in params]
    loop = torch.optim.Adam(copies, lr=CFG.lr, weight_decay=CFG.weight_decay)
    assert not loop.defaults["fused"]
    pts, t, c = _batch(model, cloud, grasps, "pour", "mug.n.04")
    y = torch.tensor([1.0, 0, 1, 0, 1, 0])
    for _ in range(3):  # the same gradients each step (the model's own), given to both
        fused.zero_grad()
        model.loss(model(pts, t, c), y).backward()
        for p, q in zip(params, copies):
            q.grad = p.grad.clone()
        before = [p.detach().clone() for p in params]
        fused.step()
        loop.step()
        for p, q, b in zip(params, copies, before):
            assert torch.allclose(p - b, q.detach() - b, rtol=1e-4, atol=1e-3 * CFG.lr)
            q.data.copy_(p.detach())  # continue from the same weights
    assert any(not torch.equal(p, b) for p, b in zip(params, before))  # the steps moved the weights
