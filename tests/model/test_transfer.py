"""transfer="graph": unseen task / class nodes borrow from the seen ones whose neighbours they share."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from grasp.model import build_model, preset
from grasp.model.errors import ConfigError
from grasp.model.gcn import adjacency_matrix
from grasp.model.inputs import encode_for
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


def _inputs():
    rng = np.random.default_rng(0)
    cloud = torch.as_tensor(rng.normal(size=(400, 3)) * [0.1, 0.03, 0.02], dtype=torch.float32)
    g = np.tile(np.eye(4), (4, 1, 1))
    g[:, :3, 3] = rng.normal(size=(4, 3)) * [0.08, 0.01, 0.01]
    grasps = torch.as_tensor(g, dtype=torch.float32)
    return cloud, grasps, encode_for(CFG.encoder, cloud, grasps, seed=0)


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
        build_model("gcngrasp", CFG.with_(fusion="graph"), adj, emb)
    with pytest.raises(ConfigError, match="transfer"):
        build_model("gcngrasp", CFG.with_(transfer="nearest"), adj, emb)
