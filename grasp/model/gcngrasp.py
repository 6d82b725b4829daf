"""GCNGrasp (Murali et al., CoRL 2020): PointNet++ shape-and-grasp encoder -> grasp node in the
knowledge graph -> L-layer GCN -> evaluator on the grasp node.

    g   = PointNet2(points)                                  (B, D)   shape embedding
    Z   = GCN([E | ind], g, task, class)                     (B, K)   grasp node after L layers
    p   = sigmoid(MLP_K->K->..->1(Z))                        (B,)
"""
from __future__ import annotations

import torch
import torch.nn as nn

from .base import GraspModel, node_table
from .config import TRANSFERS, GCNGraspConfig
from .embeddings import NodeTable
from .errors import ConfigError
from .gcn import KnowledgeGCN, NodeGCN, adjacency_matrix
from .pointnet import build_encoder
from .transfer import neighbourhood_similarity, text_similarity, transfer_matrix


def evaluator(in_dim: int, hidden: int, layers: int) -> nn.Sequential:
    """``layers`` FC layers in_dim -> hidden -> ... -> 1 with ReLU between (logits out)."""
    if layers < 1:
        raise ConfigError("evaluator_layers must be >= 1")
    mods, c = [], in_dim
    for _ in range(layers - 1):
        mods += [nn.Linear(c, hidden), nn.ReLU(inplace=True)]
        c = hidden
    mods.append(nn.Linear(c, 1))
    return nn.Sequential(*mods)


class GCNGrasp(GraspModel):
    """The full model.

    Args:
        cfg: sizes (``GCNGraspConfig.paper()`` / ``.cpu()``).
        adjacency: the ``kg.adjacency.Adjacency`` of the graph variant (any variant plugs in).
        node_embeddings: (V, D) text embeddings of the nodes in ``adjacency`` order
            (``embeddings.text_embeddings(adjacency)`` or ``load_word_vectors``). D sets the
            encoder's output width, as in the paper (the grasp node shares the input matrix).

    Shapes:
        points: (B, N, 4), task_idx: (B,), class_idx: (B,) -> logits (B,)
    """


    @classmethod
    def build(cls, cfg, adjacency, node_embeddings=None, seed: int = 0) -> "GCNGrasp":
        return cls(cfg, adjacency, node_table(adjacency, node_embeddings))

    def __init__(self, cfg: GCNGraspConfig, adjacency, node_embeddings: torch.Tensor):
        super().__init__(cfg, adjacency)
        node_embeddings = torch.as_tensor(node_embeddings, dtype=torch.float32)
        if node_embeddings.shape[0] != adjacency.num_nodes:
            raise ConfigError(f"{node_embeddings.shape[0]} node embeddings for a graph of "
                              f"{adjacency.num_nodes} nodes")
        D = node_embeddings.shape[1]
        self.nodes = NodeTable(node_embeddings, trainable=cfg.finetune_embeddings)
        self.encoder = build_encoder(cfg.encoder, D)
        a = adjacency_matrix(adjacency, cfg.edge_weight)
        if cfg.fusion == "graph":
            self.gcn = KnowledgeGCN(a, D + 1, cfg.gcn_hidden, cfg.gcn_layers, bias=cfg.gcn_bias,
                                    sparse=cfg.gcn_sparse)
            self.evaluator = evaluator(cfg.gcn_hidden, cfg.gcn_hidden, cfg.evaluator_layers)
        elif cfg.fusion == "nodes":
            self.gcn = NodeGCN(a, D, cfg.gcn_hidden, cfg.gcn_layers)
            self.evaluator = evaluator(D + 2 * cfg.gcn_hidden, cfg.gcn_hidden, cfg.evaluator_layers)
        elif cfg.fusion == "film":
            K = cfg.gcn_hidden
            self.gcn = NodeGCN(a, D, K, cfg.gcn_layers)
            E = cfg.node_embed
            if E:  # learned per node, zero at start: nodes never trained on keep 0 (or borrow, transfer="graph")
                self.node_embed = nn.Parameter(torch.zeros(adjacency.num_nodes, E))  # (V, E)
            self.semantic = nn.Sequential(nn.Linear(2 * (K + D + E), K), nn.ReLU(inplace=True), nn.Linear(K, 2 * K))
            self.shape_in = nn.Sequential(nn.Linear(D, K), nn.ReLU(inplace=True))
            self.evaluator = evaluator(K, K, cfg.evaluator_layers)
        else:
            raise ConfigError(f"fusion must be 'graph', 'nodes' or 'film', not {cfg.fusion!r}")
        self._pose_mlp(D)
        if cfg.transfer not in TRANSFERS:
            raise ConfigError(f"transfer must be one of {', '.join(TRANSFERS)}, not {cfg.transfer!r}")
        if cfg.node_embed and cfg.fusion != "film":
            raise ConfigError("node_embed needs fusion 'film'")
        if cfg.transfer != "none" and cfg.fusion == "graph":
            raise ConfigError(f"transfer={cfg.transfer!r} needs fusion 'nodes' or 'film' (node outputs shared by the batch)")
        sim = neighbourhood_similarity(a)  # (V, V) Jaccard
        if cfg.transfer == "graph+text":  # ... and the cosine of the nodes' text embeddings, equally weighted
            sim = 0.5 * sim + 0.5 * text_similarity(node_embeddings)
        self.register_buffer("node_sim", sim, persistent=False)  # (V, V)
        self.register_buffer("node_type", torch.as_tensor(adjacency.node_type, dtype=torch.long), persistent=False)
        self.register_buffer("seen", torch.ones(adjacency.num_nodes, dtype=torch.bool), persistent=False)  # (V,)
        self._transfer = None  # (V, V) cached transfer_matrix, None = to compute

    # ---- nodes seen in training (transfer="graph") ----------------------------------------------
    def observe(self, names) -> None:
        """Mark the task and class nodes of the training data as seen (the others will borrow
        from them, see :mod:`grasp.model.transfer`); recorded in checkpoints by name."""
        seen = torch.zeros_like(self.seen)
        seen[[self.node_names.index(n) for n in set(names)]] = True
        self.seen.copy_(seen)
        self._transfer = None

    def get_extra_state(self):
        state = super().get_extra_state()
        if self.cfg.node_embed:  # the rows of node_embed, by name (a changed graph maps them, see grasp.infer)
            state["names"] = list(self.node_names)
        if not bool(self.seen.all()):
            state["seen"] = [n for n, k in zip(self.node_names, self.seen.tolist()) if k]
        return state

    def set_extra_state(self, state) -> None:
        super().set_extra_state(state)
        self.seen.fill_(True)
        self._transfer = None
        if "seen" in state:  # names: a changed graph (an added task) maps them onto its own nodes
            index = {n: i for i, n in enumerate(self.node_names)}
            self.seen.fill_(False)
            self.seen[[index[n] for n in state["seen"] if n in index]] = True

    def state_for_graph(self, state: dict) -> dict:
        """As :meth:`GraspModel.state_for_graph`; the nodes seen in training and the learned rows
        of ``node_embed`` follow their node names onto this graph (its new nodes: unseen, rows 0)."""
        out = super().state_for_graph(state)
        extra = state.get("_extra_state", {})
        if "seen" in extra:
            out["_extra_state"]["seen"] = extra["seen"]
        if "node_embed" in state:
            rows = {n: i for i, n in enumerate(extra.get("names", ()))}
            table = torch.zeros_like(self.node_embed)  # (V, E) this graph's nodes
            for j, n in enumerate(self.node_names):
                if n in rows:
                    table[j] = state["node_embed"][rows[n]]
            out["node_embed"] = table
        return out

    def transferred(self, h: torch.Tensor) -> torch.Tensor:
        """Node outputs with unseen nodes' rows replaced by their borrowed mixture: (V, F) -> (V, F)."""
        if self.cfg.transfer == "none" or bool(self.seen.all()):
            return h
        if self._transfer is None or self._transfer.device != h.device:
            self._transfer = transfer_matrix(self.node_sim, self.seen, self.node_type, self.cfg.transfer_tau)
        return self._transfer @ h  # (V, V) @ (V, F)

    def judge(self, g: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        """g: (B, D) shape embedding -> grasp node input; -> (B,) logits."""
        if self.cfg.fusion == "film":  # task and class modulate the shape features (Perez et al. 2018)
            x = self.nodes()  # (V, D)
            h = [self.gcn(x), x] + ([self.node_embed] if self.cfg.node_embed else [])
            h = self.transferred(torch.cat(h, dim=-1))  # (V, K + D [+ E]): graph neighbourhood, own text [, learned]
            gamma, beta = self.semantic(torch.cat([h[task_idx], h[class_idx]], dim=-1)).chunk(2, dim=-1)  # (B, K) x2
            return self.evaluator(torch.relu(self.shape_in(g) * (1 + gamma) + beta)).squeeze(-1)
        if self.cfg.fusion == "nodes":
            h = self.transferred(self.gcn(self.nodes()))  # (V, K) once per batch
            return self.evaluator(torch.cat([g, h[task_idx], h[class_idx]], dim=-1)).squeeze(-1)
        z = self.gcn(self.nodes(), g, task_idx, class_idx)  # (B, K) grasp node after L layers
        return self.evaluator(z).squeeze(-1)  # (B,) logits
