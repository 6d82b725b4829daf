"""The paper's baselines (Section 5): Random, SGN, SGN + word embedding.

SGN (adapted from Liu et al., ICRA 2020, as the paper did): the shape embedding of our encoder
concatenated with an embedding of the task and one of the object class, then an MLP:

    p = sigmoid(MLP([PointNet2(points) | e_task | e_class]))

``SGN`` learns e_task, e_class from the training data (an ``nn.Embedding`` over the graph's
nodes; only task and class rows are ever used).  ``SGNWordEmbedding`` uses frozen pretrained
text embeddings of the node labels instead (fine-tuned when ``cfg.finetune_embeddings``).
``RandomScorer`` returns uniform random scores from its own seeded generator.
"""
from __future__ import annotations

import torch
import torch.nn as nn

from .base import GraspModel, node_table
from .config import GCNGraspConfig
from .embeddings import NodeTable
from .errors import ConfigError
from .gcngrasp import evaluator
from .pointnet import build_encoder

SHAPE_DIM = 300  # D of the paper when no text table fixes it


class SGN(GraspModel):
    """Semantic Grasp Network with learned task and class embeddings.

    Shapes:
        points: (B, N, 4), task_idx: (B,), class_idx: (B,) -> logits (B,)
    """


    def __init__(self, cfg: GCNGraspConfig, adjacency, shape_dim: int = SHAPE_DIM):
        super().__init__(cfg, adjacency)
        self.encoder = build_encoder(cfg.encoder, shape_dim)
        self.embed = nn.Embedding(adjacency.num_nodes, cfg.sgn_embed_dim)  # (V, E) learned
        self.head = evaluator(shape_dim + 2 * cfg.sgn_embed_dim, cfg.gcn_hidden, cfg.evaluator_layers)
        self._pose_mlp(shape_dim)

    def semantic(self, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        return torch.cat([self.embed(task_idx), self.embed(class_idx)], dim=-1)  # (B, 2E)

    def judge(self, g: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        """g: (B, D) shape embedding -> (B,) logits."""
        x = torch.cat([g, self.semantic(task_idx, class_idx)], dim=-1)  # (B, D + 2E)
        return self.head(x).squeeze(-1)  # (B,) logits


class SGNWordEmbedding(SGN):
    """SGN with pretrained text embeddings of the task and class labels (frozen by default).

    Args:
        node_embeddings: (V, Dw) table in ``adjacency`` node order.
    """


    @classmethod
    def build(cls, cfg, adjacency, node_embeddings=None, seed: int = 0) -> "SGNWordEmbedding":
        return cls(cfg, adjacency, node_table(adjacency, node_embeddings))

    def __init__(self, cfg: GCNGraspConfig, adjacency, node_embeddings: torch.Tensor,
                 shape_dim: int | None = None):
        node_embeddings = torch.as_tensor(node_embeddings, dtype=torch.float32)
        if node_embeddings.shape[0] != adjacency.num_nodes:
            raise ConfigError(f"{node_embeddings.shape[0]} node embeddings for a graph of "
                              f"{adjacency.num_nodes} nodes")
        GraspModel.__init__(self, cfg, adjacency)
        dw = node_embeddings.shape[1]
        shape_dim = shape_dim or dw
        self.encoder = build_encoder(cfg.encoder, shape_dim)
        self.nodes = NodeTable(node_embeddings, trainable=cfg.finetune_embeddings)
        self.head = evaluator(shape_dim + 2 * dw, cfg.gcn_hidden, cfg.evaluator_layers)
        self._pose_mlp(shape_dim)

    def semantic(self, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        return torch.cat([self.nodes(task_idx), self.nodes(class_idx)], dim=-1)  # (B, 2Dw)


class RandomScorer(GraspModel):
    """Uniform random scores (the paper averages it over five seeds). No parameters.

    ``forward`` returns logit(u), u ~ U(0, 1), so ``sigmoid(forward(...))`` is uniform;
    ``reseed(seed)`` restarts the stream.
    """

    reads_points = False

    @classmethod
    def build(cls, cfg, adjacency, node_embeddings=None, seed: int = 0) -> "RandomScorer":
        return cls(cfg, adjacency, seed)

    def __init__(self, cfg: GCNGraspConfig, adjacency, seed: int = 0):
        super().__init__(cfg, adjacency)
        self.reseed(seed)

    def reseed(self, seed: int) -> None:
        self.seed = int(seed)
        self.generator = torch.Generator().manual_seed(self.seed)

    def forward(self, points: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        self.check_inputs(points, task_idx, class_idx)
        u = torch.rand(points.shape[0], generator=self.generator).clamp_(1e-7, 1 - 1e-7)  # (B,)
        return torch.logit(u).to(points.device)

    def forward_grouped(self, points, group, task_idx, class_idx) -> torch.Tensor:
        u = torch.rand(group.shape[0], generator=self.generator).clamp_(1e-7, 1 - 1e-7)  # (B,)
        return torch.logit(u).to(points.device)
