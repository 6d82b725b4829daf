"""Multi-process training with PyTorch's own engine (``torchrun``): gloo on CPUs, NCCL on GPUs.

``torchrun --nproc_per_node=N --no-python tog train ...`` gives every process a rank; each takes
an equal slice of every global batch and DDP averages the gradients, so the update equals the
one-process update on the whole batch. BatchNorm would break that equality (each process would
normalise with its own slice's statistics): :class:`GlobalBatchNorm1d` computes the statistics
of the whole global batch with a differentiable all-reduce (``torch.nn.SyncBatchNorm`` does the
same but only on accelerators).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import torch
import torch.distributed as dist
from torch import nn


@dataclass(frozen=True)
class World:
    rank: int = 0
    size: int = 1
    device: torch.device = torch.device("cpu")

    @property
    def main(self) -> bool:
        return self.rank == 0


def init() -> World:
    """Join the process group that ``torchrun`` describes in the environment (else one process)."""
    size = int(os.environ.get("WORLD_SIZE", "1"))
    cuda = torch.cuda.is_available()
    if size <= 1:
        return World(device=torch.device("cuda" if cuda else "cpu"))
    if not dist.is_initialized():
        dist.init_process_group("nccl" if cuda else "gloo")
    rank = dist.get_rank()
    device = torch.device("cpu")
    if cuda:
        local = int(os.environ.get("LOCAL_RANK", "0"))
        torch.cuda.set_device(local)
        device = torch.device("cuda", local)
    return World(rank, dist.get_world_size(), device)


def finish(world: World) -> None:
    if world.size > 1 and dist.is_initialized():
        dist.barrier()
        dist.destroy_process_group()


class GlobalBatchNorm1d(nn.BatchNorm1d):
    """BatchNorm over the global batch of all processes; plain BatchNorm in one process.

    ``mean = sum_r sum_i x_ri / n``, ``var = sum_r sum_i (x_ri - mean)^2 / n`` with
    ``n = sum_r n_r``; both all-reduces are differentiable, so gradients are exact too.

    Shapes:
        x: (M, C) -> (M, C)
    """

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if not (self.training and dist.is_available() and dist.is_initialized() and dist.get_world_size() > 1):
            return super().forward(x)
        from torch.distributed.nn.functional import all_reduce

        n_local = torch.tensor([float(x.shape[0])], device=x.device)
        n = all_reduce(n_local)  # (1,)
        mean = all_reduce(x.sum(dim=0)) / n  # (C,)
        var = all_reduce(((x - mean) ** 2).sum(dim=0)) / n  # (C,) biased, used to normalise
        with torch.no_grad():
            self.num_batches_tracked += 1
            m = self.momentum if self.momentum is not None else 1.0 / float(self.num_batches_tracked)
            self.running_mean.mul_(1 - m).add_(mean.detach() * m)
            self.running_var.mul_(1 - m).add_(var.detach() * (n / (n - 1).clamp_min(1)) * m)
        y = (x - mean) * torch.rsqrt(var + self.eps)
        return y * self.weight + self.bias if self.affine else y


def convert_batchnorm(module: nn.Module) -> nn.Module:
    """Replace every ``nn.BatchNorm1d`` by a :class:`GlobalBatchNorm1d` holding the same state."""
    for name, child in module.named_children():
        if type(child) is nn.BatchNorm1d:
            g = GlobalBatchNorm1d(child.num_features, child.eps, child.momentum, child.affine, child.track_running_stats)
            g.load_state_dict(child.state_dict())
            setattr(module, name, g)
        else:
            convert_batchnorm(child)
    return module
