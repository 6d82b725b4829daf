"""A plain PointNet encoder (Qi et al. 2017a): shared per-point MLP, max-pool, FC head.

For the gripper-frame input (:func:`grasp.model.inputs.encode_gripper`) the pool is taken
separately over the local crop and over the global points (the last channel flags the crop), so
the embedding says both what lies between the fingers and where the grasp sits on the object.
No sampling or grouping: about 40x cheaper per grasp than the ``cpu`` PointNet++.

Shapes:
    points: (B, N, 3 + in_features) -> (B, out_dim)
"""
from __future__ import annotations

import torch
import torch.nn as nn

from .config import EncoderConfig
from .pointnet2 import FCBN


class PointNetEncoder(nn.Module):
    def __init__(self, cfg: EncoderConfig, out_dim: int):
        super().__init__()
        self.cfg, self.out_dim = cfg, out_dim
        m = cfg.bn_momentum
        layers, c = [], 3 + cfg.in_features
        for w in cfg.mlp:
            layers.append(FCBN(c, w, m))
            c = w
        self.mlp = nn.Sequential(*layers)
        self.split_pool = cfg.frame == "gripper" and 0 < cfg.local_points < cfg.num_points
        self.pools = (2 if cfg.context == "gripper" else 3) if self.split_pool else 1
        c = c * self.pools
        head = []
        for w in cfg.fc:
            head.append(FCBN(c, w, m))
            c = w
        self.fc = nn.Sequential(*head)
        self.drop = nn.Dropout(cfg.dropout) if cfg.dropout > 0 else nn.Identity()
        self.out = nn.Linear(c, out_dim)

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        h = self.mlp(points)  # (B, N, C)
        if self.split_pool:  # one max-pool per kind of point: global, crop (, gripper points)
            kind = points[..., -1].round()  # (B, N)
            blocks = _blocks(kind)
            if blocks is not None:  # the encoder's layout, kinds in contiguous runs: pool the runs (same values)
                g = torch.cat(_run_max(h, blocks, self.pools), dim=-1)  # (B, pools*C)
            else:
                neg = torch.finfo(h.dtype).min
                g = torch.cat([h.masked_fill((kind != k).unsqueeze(-1), neg).amax(1) for k in range(self.pools)],
                              dim=-1)  # (B, pools*C)
        else:
            g = h.amax(dim=1)  # (B, C)
        return self.out(self.drop(self.fc(g)))  # (B, out_dim)


def _run_max(h: torch.Tensor, blocks: dict[int, slice], pools: int) -> list[torch.Tensor]:
    """The max over each kind's run of points, kinds ``0 .. pools - 1``, from one ``split``.

    The same values and gradients as ``h[:, blocks[k]].amax(1)`` (byte for byte), with a cheaper
    backward: ``split`` hands each run its gradient as one part of a single ``cat``, where each
    slice's backward writes into a zero-filled copy of the whole of ``h``.

    Shapes:
        h: (B, N, C) -> [(B, C)] * pools
    """
    runs = sorted(blocks.items(), key=lambda kv: kv[1].start)  # [(kind, slice)] in the order along N
    parts = h.split([sl.stop - sl.start for _, sl in runs], dim=1)  # contiguous runs covering 0..N
    pooled = {k: p.amax(dim=1) for (k, _), p in zip(runs, parts)}
    return [pooled[k] for k in range(pools)]


def _blocks(kind: torch.Tensor) -> dict[int, slice] | None:
    """``{kind: slice}`` when every row of ``kind`` (B, N) holds each kind in one contiguous run,
    at the same place in every row (what :func:`grasp.model.inputs.encode_gripper` writes); else None."""
    row = kind[0]
    if not bool((kind == row).all()):
        return None
    change = torch.nonzero(row[1:] != row[:-1]).flatten().tolist()
    starts, ends = [0] + [i + 1 for i in change], [i + 1 for i in change] + [row.shape[0]]
    out = {}
    for a, b in zip(starts, ends):
        k = int(row[a])
        if k in out:  # a kind in two runs
            return None
        out[k] = slice(a, b)
    return out


def build_encoder(cfg: EncoderConfig, out_dim: int) -> nn.Module:
    """The encoder named by ``cfg.kind``."""
    from .errors import ConfigError
    from .pointnet2 import PointNet2Encoder

    if cfg.kind == "pointnet2":
        return PointNet2Encoder(cfg, out_dim)
    if cfg.kind == "pointnet":
        return PointNetEncoder(cfg, out_dim)
    raise ConfigError(f"unknown encoder kind {cfg.kind!r}; use pointnet2 or pointnet")
