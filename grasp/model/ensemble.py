"""A deep ensemble: K models of one kind and recipe, trained from different seeds, scored by the
mean of their logits (Lakshminarayanan et al., NeurIPS 2017).

    logit(x) = (1 / K) * sum_k logit_k(x)

Each member is a whole :class:`~grasp.model.base.GraspModel` (its own encoder, graph network and
head); only the scoring is shared. A run with ``RunConfig.members = K`` trains member ``k`` with
seed ``seed + k`` as a run of its own (:func:`grasp.experiments.train.run`, in ``members/<k>/`` of
the run folder), so member 0 is exactly the single model of the same configuration.

Shapes:
    points: (B, N, C), task_idx: (B,), class_idx: (B,) -> logits (B,)
"""
from __future__ import annotations

import torch
import torch.nn as nn

from .base import GraspModel


class Ensemble(GraspModel):
    """Mean logit of ``members`` (at least one; all of one kind, recipe and graph)."""

    def __init__(self, members: list[GraspModel]):
        if not members:
            raise ValueError("an ensemble needs at least one member")
        first = members[0]
        if any(type(m) is not type(first) or m.cfg != first.cfg or m.graph_digest != first.graph_digest for m in members):
            raise ValueError("ensemble members must share their kind, recipe and graph")
        super().__init__(first.cfg, first._adjacency)
        self.members = nn.ModuleList(members)
        self.reads_points = first.reads_points

    @property
    def kind(self) -> str:
        """The members' kind (``gcngrasp``): a checkpoint of an ensemble says what its members are."""
        return self.members[0].kind

    def forward(self, points: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        return torch.stack([m(points, task_idx, class_idx) for m in self.members]).mean(0)  # (K, B) -> (B,)

    def forward_grouped(self, points: torch.Tensor, group: torch.Tensor, task_idx: torch.Tensor,
                        class_idx: torch.Tensor) -> torch.Tensor:
        return torch.stack([m.forward_grouped(points, group, task_idx, class_idx)
                            for m in self.members]).mean(0)  # (K, B) -> (B,)

    def state_for_graph(self, state: dict) -> dict:
        """Each member's part of ``state`` made to fit this graph (:meth:`GraspModel.state_for_graph`)."""
        out = {"_extra_state": dict(self.state_dict()["_extra_state"])}
        for k, m in enumerate(self.members):
            pre = f"members.{k}."
            part = m.state_for_graph({key[len(pre):]: v for key, v in state.items() if key.startswith(pre)})
            out.update({pre + key: v for key, v in part.items()})
        return out

    def optimizer(self):
        raise NotImplementedError("an ensemble's members are trained one by one (grasp.experiments.train)")
