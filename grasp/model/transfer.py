"""Nodes never seen in training borrow from the seen nodes whose graph neighbours they share.

A task held out of training (or added by a user with ``tog kg add-task`` and ``kg link``) has
never been judged: whatever a network makes of its node is untrained. The knowledge graph says
which trained tasks it resembles: those used for the same object classes. With ``transfer="graph"``
an unseen node's representation is replaced by a softmax mixture of the representations of the
seen nodes of its type, weighted by the Jaccard similarity of their neighbour sets (with
``transfer="graph+text"``, by its mean with the cosine of the nodes' text embeddings):

    J_ij = |N(i) ∩ N(j)| / |N(i) ∪ N(j)|                       (A binary, no self-loops)
    T_ij = softmax_j ( J_ij / tau )   over seen j of i's type with J_ij > 0,   for unseen i
    T_ii = 1                          for seen i and for unseen i without such j
    h'   = T h

On the embedded procedural data, taking the intent of the most Jaccard-similar training task
recovers the held-out task's intent for 82 % of the held-out tasks (text-embedding similarity:
58 %); see the README ("Why the models did not learn").

Shapes:
    a: (V, V) -> J: (V, V); seen: (V,) bool, node_type: (V,) int64 -> T: (V, V)
"""
from __future__ import annotations

import torch


def text_similarity(e: torch.Tensor) -> torch.Tensor:
    """Cosine similarity of every pair of nodes' text embeddings (``transfer="graph+text"`` averages
    it with :func:`neighbourhood_similarity`: on the procedural data, over six fold assignments of
    held-out task, copying the intent of the most similar training task by either alone recovers a
    same-grasp ceiling of 0.605 (graph) and 0.632 (text), by their mean 0.653; see the README).

    Shapes:
        e: (V, D) -> (V, V)
    """
    u = torch.nn.functional.normalize(e.float(), dim=1)  # (V, D)
    return u @ u.T


def neighbourhood_similarity(a: torch.Tensor) -> torch.Tensor:
    """Jaccard similarity of the neighbour sets of every pair of nodes (0 where both have none).

    Shapes:
        a: (V, V) symmetric adjacency, any non-negative weights (only > 0 counts) -> (V, V)
    """
    b = (a > 0).float()  # (V, V)
    inter = b @ b  # (V, V) common neighbours
    deg = b.sum(1)  # (V,)
    union = deg[:, None] + deg[None, :] - inter  # (V, V)
    return torch.where(union > 0, inter / union.clamp(min=1.0), torch.zeros_like(inter))


def transfer_matrix(sim: torch.Tensor, seen: torch.Tensor, node_type: torch.Tensor, tau: float) -> torch.Tensor:
    """``T`` of the module docstring: identity rows for seen nodes, similarity mixtures of seen
    nodes of the same type for unseen ones.

    Shapes:
        sim: (V, V), seen: (V,) bool, node_type: (V,) int64 -> (V, V)
    """
    V = sim.shape[0]
    eye = torch.eye(V, dtype=sim.dtype, device=sim.device)
    ok = seen[None, :] & (node_type[:, None] == node_type[None, :]) & (sim > 0)  # (V, V) donors of each row
    ok &= ~eye.bool()
    borrow = ~seen & ok.any(dim=1)  # (V,) rows that borrow
    logits = torch.where(ok, sim / tau, torch.full_like(sim, float("-inf")))
    w = torch.softmax(torch.where(borrow[:, None], logits, torch.zeros_like(sim)), dim=1)  # (V, V)
    return torch.where(borrow[:, None], w, eye)
