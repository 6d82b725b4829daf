"""transfer="graph": unseen task / class nodes borrow from the seen ones whose neighbours they share."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from grasp.model import build_model, preset
from grasp.model.errors import ConfigError
from grasp.model.gcn import adjacency_matrix
from grasp.model.base import model_inputs
from grasp.model.transfer import neighbourhood_similarity, transfer_matrix

CFG = preset("fast").with_(transfer="graph", transfer_tau=1e-3)


def test_jaccard_of_neighbour_sets(adj):
    sim = neighbourhood_similarity(adjacency_matrix(adj))
    i = adj.index
    assert float(sim[i("pour"), i("drink")]) == 1.0  # both: mug, cup
    assert float(sim[i("pour"), i("scoop")]) == pytest.approx(1 / 3)  # {mug, cup} vs {cup, pan}
    assert float(sim[i("pour"), i("cut")]) == 0.0 and float(sim[i("lock"), i("lock")]) == 0.0  # lock has no edge
    assert torch.equal(sim, sim.T)


def test_transfer_rows(adj):
    sim = neighbourhood_similarity(adjacency_matrix(adj))
    types = torch.as_tensor(adj.node_type)
    seen = torch.ones(adj.num_nodes, dtype=torch.bool)
    for n in ("drink", "lock"):
        seen[adj.index(n)] = False
    t = transfer_matrix(sim, seen, types, tau=0.1)
    keep = [k for k in range(adj.num_nodes) if k != adj.index("drink")]
    assert torch.equal(t[keep], torch.eye(adj.num_nodes)[keep])  # seen rows and lock (no donor) unchanged
    row = t[adj.index("drink")]
    assert float(row.sum()) == pytest.approx(1.0) and float(row[adj.index("drink")]) == 0.0
    donors = {adj.names[k] for k in torch.nonzero(row).flatten().tolist()}
    assert donors == {"pour", "scoop"}  # seen tasks sharing a class; never a class node
    assert float(row[adj.index("pour")]) > float(row[adj.index("scoop")])


def test_graph_and_text_transfer_borrows_where_the_graph_alone_has_no_donor(adj, emb):
    from grasp.model.transfer import text_similarity

    e = torch.as_tensor(emb, dtype=torch.float32)
    cos = text_similarity(e)
    u = e / e.norm(dim=1, keepdim=True)
    torch.testing.assert_close(cos, u @ u.T)  # the cosine of the nodes' text embeddings
    torch.testing.assert_close(torch.diagonal(cos), torch.ones(len(e)))
    model = build_model("gcngrasp", CFG.with_(transfer="graph+text"), adj, emb)
    jac = neighbourhood_similarity(adjacency_matrix(adj))
    torch.testing.assert_close(model.node_sim, 0.5 * jac + 0.5 * cos)
    seen = torch.ones(adj.num_nodes, dtype=torch.bool)
    seen[adj.index("lock")] = False  # no Used-For edge: the graph gives it no donor, the text does
    types = torch.as_tensor(adj.node_type)
    assert torch.equal(transfer_matrix(jac, seen, types, 0.1)[adj.index("lock")], torch.eye(adj.num_nodes)[adj.index("lock")])
    row = transfer_matrix(model.node_sim, seen, types, 0.1)[adj.index("lock")]
    assert float(row.sum()) == pytest.approx(1.0) and float(row[adj.index("lock")]) == 0.0
    assert all(adj.node_type[k] == adj.node_type[adj.index("lock")] for k in torch.nonzero(row).flatten().tolist())


def _inputs():
    rng = np.random.default_rng(0)
    cloud = torch.as_tensor(rng.normal(size=(400, 3)) * [0.1, 0.03, 0.02], dtype=torch.float32)
    g = np.tile(np.eye(4), (4, 1, 1))
    g[:, :3, 3] = rng.normal(size=(4, 3)) * [0.08, 0.01, 0.01]
    grasps = torch.as_tensor(g, dtype=torch.float32)
    return cloud, grasps, model_inputs(CFG, cloud, grasps, seed=0)


def test_an_unseen_task_is_judged_as_its_graph_twin(adj, emb):
    torch.manual_seed(0)
    model = build_model("gcngrasp", CFG, adj, emb).eval()
    cloud, grasps, pts = _inputs()
    t_pour, c = model.node_indices("pour", "mug.n.04")
    t_drink, _ = model.node_indices("drink", "mug.n.04")
    before = model(pts, t_drink.expand(4), c.expand(4))
    assert not torch.allclose(before, model(pts, t_pour.expand(4), c.expand(4)))  # everything seen: no transfer
    model.observe(n for n in adj.names if n != "drink")
    pour, drink = model(pts, t_pour.expand(4), c.expand(4)), model(pts, t_drink.expand(4), c.expand(4))
    torch.testing.assert_close(drink, pour, rtol=1e-5, atol=1e-5)  # same neighbours, tiny tau: pour's judgement

    # kept in the checkpoint by name: a fresh model loading it judges the same
    other = build_model("gcngrasp", CFG, adj, emb).eval()
    other.load_state_dict(model.state_dict())
    torch.testing.assert_close(other(pts, t_drink.expand(4), c.expand(4)), drink)
    assert "drink" not in model.state_dict()["_extra_state"]["seen"]
    s = other.score(cloud.numpy(), grasps.numpy(), "drink", "mug")
    np.testing.assert_allclose(s, other.score(cloud.numpy(), grasps.numpy(), "pour", "mug"), rtol=1e-5, atol=1e-6)


def test_transfer_needs_shared_node_outputs(adj, emb):
    with pytest.raises(ConfigError, match="transfer"):
        build_model("gcngrasp", CFG.with_(fusion="graph", node_embed=0), adj, emb)
    with pytest.raises(ConfigError, match="transfer"):
        build_model("gcngrasp", CFG.with_(transfer="nearest"), adj, emb)


def test_learned_node_rows_train_only_where_used_and_are_borrowed(adj, emb):
    cfg = CFG.with_(node_embed=8)
    torch.manual_seed(0)
    model = build_model("gcngrasp", cfg, adj, emb)
    assert float(model.node_embed.detach().abs().sum()) == 0.0  # zero at start
    model.observe(n for n in adj.names if n != "drink")
    _, _, pts = _inputs()
    t, c = model.node_indices(["pour", "cut", "pour", "scoop"], "mug.n.04")
    opt = torch.optim.Adam(model.parameters(), lr=1e-2)
    for _ in range(3):
        opt.zero_grad()
        model.loss(model(pts, t, c), torch.tensor([1, 0, 1, 0])).backward()
        opt.step()
    moved = {adj.names[i] for i in torch.nonzero(model.node_embed.detach().abs().sum(1)).flatten().tolist()}
    assert moved == {"pour", "cut", "scoop", "mug.n.04"}  # the rows the batches used, nothing else
    model.eval()
    t_pour, c1 = model.node_indices("pour", "mug.n.04")
    t_drink, _ = model.node_indices("drink", "mug.n.04")
    torch.testing.assert_close(model(pts, t_drink.expand(4), c1.expand(4)), model(pts, t_pour.expand(4), c1.expand(4)),
                               rtol=1e-5, atol=1e-5)  # drink (unseen) borrows pour's learned row too
    with pytest.raises(ConfigError, match="node_embed"):
        build_model("gcngrasp", cfg.with_(fusion="nodes", transfer="none"), adj, emb)


def test_a_changed_graph_keeps_the_learned_rows_by_name(tmp_path):
    """A run of the fast preset scored on a graph with an added class: every learned row and the
    seen nodes follow their names; the new class starts at zero and borrows (it was never seen)."""
    import subprocess
    import sys
    from pathlib import Path

    from grasp.experiments.config import RunConfig
    from grasp.experiments.train import run
    from grasp.infer import load_model
    from tests.data.conftest import write_miniature

    mini = write_miniature(tmp_path / "release")
    out = tmp_path / "run"
    run(RunConfig(model="gcngrasp", preset="fast", split="instance", epochs=1, batch_size=8, train_samples=16,
                  patience=None, data=str(mini)), out, progress=False)
    my = tmp_path / "my.ttl"
    root = Path(__file__).resolve().parents[2]
    for args in (["kg", "init"], ["kg", "add-class", "beaker.n.02"]):
        r = subprocess.run([sys.executable, "-m", "cli.main", "--kg", str(my), *args], cwd=root, capture_output=True,
                           text=True)
        assert r.returncode == 0, r.stderr
    model, _, adj, _ = load_model(out)
    changed, _, adj2, _ = load_model(out, str(my))
    assert adj2.num_nodes == adj.num_nodes + 1 and float(model.node_embed.detach().abs().sum()) > 0
    pos = {n: i for i, n in enumerate(adj2.names)}
    for i, n in enumerate(adj.names):
        assert torch.equal(changed.node_embed[pos[n]], model.node_embed[i]), n
        assert bool(changed.seen[pos[n]]) == bool(model.seen[i]), n
    assert float(changed.node_embed.detach()[pos["beaker.n.02"]].abs().sum()) == 0.0 and not bool(changed.seen[pos["beaker.n.02"]])
