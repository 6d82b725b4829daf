"""PointNet++ with multi-scale grouping (Qi et al. 2017) in plain PyTorch, channels-last.

No compiled ops: farthest point sampling is a batched loop over the sampled points (the only
Python loop), ball query is one ``topk`` per level shared by all its scales, grouping is a
flat ``index_select``, and every shared FC layer is a matrix product on ``(B*S*K, C)`` rows.

Two exact rewrites keep the FLOPs down without changing the function:

* The first shared FC of a scale acts on ``[x_j - c_i, f_j]`` (relative xyz of neighbour j of
  centroid i, and its features).  It is linear, so ``W [x_j - c_i; f_j] = (W [x_j; f_j]) - W_x c_i``:
  we project every point once (``N`` rows) and gather the projections, instead of projecting
  every (centroid, neighbour) pair (``S*K`` rows).  At the paper's size this removes ~45% of the
  second level's multiply-adds.
* In eval mode each BatchNorm is folded into the preceding FC (``y = x (sW)^T + (b - s mu)``),
  bias and ReLU are fused into the GEMM where PyTorch's oneDNN op is available, and the grouped
  MLP runs in chunks of centroids so that its intermediates stay in cache.
"""
from __future__ import annotations

import contextlib

import torch
import torch.nn as nn
import torch.nn.functional as F

from .config import EncoderConfig, SAConfig

CHUNK_ROWS = 8192  # (centroid, neighbour) rows per chunk of the eval-mode grouped MLP
FPS_THREADS = 1  # intra-op threads for the FPS loop (None: leave torch's setting), see below


@contextlib.contextmanager
def _threads(n: int | None):
    """Run a block with ``n`` intra-op threads. The FPS loop runs ~5 tiny kernels per step; with
    2 OpenMP threads on a shared 2-core machine a busy neighbour stalls every parallel region
    (measured: 1.3-2.9 s instead of 0.39 s for 8 clouds), and on an idle machine one thread is as
    fast.  Not thread-safe w.r.t. other Python threads using torch at the same time."""
    before = torch.get_num_threads()
    if n is None or n == before:
        yield
        return
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)


# ----------------------------------------------------------------------------------------------
# sampling and grouping


def farthest_point_sample(xyz: torch.Tensor, npoint: int, start: int = 0) -> torch.Tensor:
    """Greedy farthest point sampling, batched, with a deterministic start point.

    Picks ``start`` first, then repeatedly the point farthest from all picked ones.

    Shapes:
        xyz: (B, N, 3)
        returns: (B, npoint) int64 indices into N
    """
    B, N, _ = xyz.shape
    if npoint > N:
        raise ValueError(f"cannot sample {npoint} of {N} points")
    xyz = xyz.detach()
    idx = torch.empty(B, npoint, dtype=torch.long, device=xyz.device)  # (B, S)
    dist = torch.full((B, N), float("inf"), dtype=xyz.dtype, device=xyz.device)  # (B, N)
    far = torch.full((B,), start, dtype=torch.long, device=xyz.device)  # (B,)
    offset = torch.arange(B, device=xyz.device) * N  # (B,)
    flat = xyz.reshape(B * N, 3)  # (B*N, 3)
    planar = xyz.permute(2, 0, 1).contiguous()  # (3, B, N): 3x faster than reducing a last axis of 3
    with _threads(FPS_THREADS if xyz.device.type == "cpu" else None):
        for i in range(npoint):
            idx[:, i] = far
            c = flat.index_select(0, far + offset).t().unsqueeze(-1)  # (3, B, 1) last picked point
            d = (planar - c).square_().sum(0)  # (B, N) squared distance to it
            torch.minimum(dist, d, out=dist)  # distance to the picked set
            far = dist.argmax(-1)  # (B,)
    return idx


def square_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Pairwise squared distances by the matmul identity |a|^2 + |b|^2 - 2 a.b.

    Shapes:
        a: (B, S, 3), b: (B, N, 3) -> (B, S, N)
    """
    d = torch.baddbmm(b.square().sum(-1).unsqueeze(1), a, b.transpose(1, 2), alpha=-2.0)  # (B, S, N)
    return d.add_(a.square().sum(-1, keepdim=True)).clamp_(min=0.0)


def ball_query(xyz: torch.Tensor, centroids: torch.Tensor, radii, nsamples) -> list[torch.Tensor]:
    """Neighbours within each radius, nearest first, for every scale with ONE topk.

    For each centroid we take the ``max(nsamples)`` nearest points once (``topk``, sorted).
    Scale s keeps the first ``nsamples[s]`` of them and replaces those farther than
    ``radii[s]`` by the nearest one (the centroid itself), which is how the CUDA ball query
    pads short neighbourhoods.  Unlike the CUDA op (first points in index order) we keep the
    nearest ones: the same ball when it holds fewer than ``nsample`` points, a tighter and
    order-independent one otherwise.

    Shapes:
        xyz: (B, N, 3), centroids: (B, S, 3)
        returns: one (B, S, nsamples[s]) int64 tensor per scale
    """
    N = xyz.shape[1]
    kmax = min(max(nsamples), N)
    d2 = square_distance(centroids.detach(), xyz.detach())  # (B, S, N)
    dk, ik = d2.topk(kmax, dim=-1, largest=False, sorted=True)  # (B, S, kmax) both
    out = []
    for r, k in zip(radii, nsamples):
        k = min(k, N)
        far = dk[..., :k] > r * r  # (B, S, k)
        out.append(torch.where(far, ik[..., :1], ik[..., :k]))  # (B, S, k)
    return out


def gather_points(points: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """Batched row gather.

    Shapes:
        points: (B, N, C), idx: (B, *I) int64 -> (B, *I, C)
    """
    B, N, C = points.shape
    offset = (torch.arange(B, device=idx.device) * N).view(B, *([1] * (idx.dim() - 1)))
    flat = (idx + offset).reshape(-1)  # (B*prod(I),)
    return points.reshape(B * N, C).index_select(0, flat).view(*idx.shape, C)


# ----------------------------------------------------------------------------------------------
# layers


def _probe_fused_linear():
    """oneDNN's fused ``relu(x W^T + b)`` (a stock op of PyTorch CPU builds, used by inductor):
    one pass over the output instead of three (bias copy, GEMM, ReLU). None when unavailable."""
    try:
        op = torch.ops.mkldnn._linear_pointwise
        x, w, b = torch.randn(5, 3), torch.randn(4, 3), torch.randn(4)
        with torch.no_grad():
            if torch.allclose(op(x, w, b, "relu", [], ""), torch.relu(x @ w.t() + b), atol=1e-5):
                return op
    except (AttributeError, RuntimeError):
        pass
    return None


_FUSED_LINEAR = _probe_fused_linear()


def linear_relu(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``relu(x W^T + b)`` for inference: (M, C_in), (C_out, C_in), (C_out,) -> (M, C_out)."""
    if _FUSED_LINEAR is not None and x.device.type == "cpu" and not torch.is_grad_enabled() \
            and x.dtype == torch.float32:
        return _FUSED_LINEAR(x, w, b, "relu", [], "")
    return torch.addmm(b, x, w.t()).relu_()


class FCBN(nn.Module):
    """Shared fully connected layer + BatchNorm + ReLU on the last axis (channels-last).

    ``y = ReLU(BN(x W^T))``; BN normalises each channel over all leading axes. In eval mode BN is
    folded into W (one ``addmm``), in training mode it uses batch statistics.

    Shapes:
        x: (..., C_in) -> (..., C_out)
    """

    def __init__(self, c_in: int, c_out: int, momentum: float = 0.1, relu: bool = True):
        super().__init__()
        self.linear = nn.Linear(c_in, c_out, bias=False)
        self.bn = nn.BatchNorm1d(c_out, momentum=momentum)
        self.relu = relu

    def folded(self) -> tuple[torch.Tensor, torch.Tensor]:
        """(W', b') with ``x W'^T + b' == BN_eval(x W^T)``: shapes (C_out, C_in), (C_out,)."""
        bn = self.bn
        s = bn.weight * torch.rsqrt(bn.running_var + bn.eps)  # (C_out,)
        return self.linear.weight * s[:, None], bn.bias - s * bn.running_mean

    def bn_act(self, h: torch.Tensor) -> torch.Tensor:
        """BN (+ReLU) of an already projected ``h``: (..., C_out) -> (..., C_out)."""
        shape = h.shape
        h = self.bn(h.reshape(-1, shape[-1])).view(shape)
        return F.relu(h, inplace=True) if self.relu else h

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        shape = x.shape
        x2 = x.reshape(-1, shape[-1])  # (M, C_in)
        if self.training:
            y = self.bn(x2 @ self.linear.weight.t())  # (M, C_out)
            y = F.relu(y, inplace=True) if self.relu else y
        else:
            w, b = self.folded()
            y = linear_relu(x2, w, b) if self.relu else torch.addmm(b, x2, w.t())  # (M, C_out)
        return y.view(*shape[:-1], -1)


class SetAbstractionMSG(nn.Module):
    """One multi-scale-grouping set abstraction level.

    For centroids c_i = FPS(x)_i and, per scale s, neighbours j in ball(c_i, r_s) (at most K_s):

        f'_i = concat_s  max_j  MLP_s([x_j - c_i, f_j])

    The first FC of each MLP is applied per point before grouping (exact, see module doc).
    ``npoint=None`` is the global level: one group of all points with absolute xyz,
    ``f' = max_j MLP([x_j, f_j])``.

    Shapes:
        xyz: (B, N, 3), feats: (B, N, C)
        returns: new_xyz (B, S, 3) (None for the global level), new_feats (B, S, sum_s C_s)
                 (B, C_out) for the global level
    """

    def __init__(self, cfg: SAConfig, in_channels: int, momentum: float = 0.1):
        super().__init__()
        self.cfg = cfg
        self.mlps = nn.ModuleList()
        for widths in cfg.mlps:
            c, layers = in_channels + 3, []
            for w in widths:
                layers.append(FCBN(c, w, momentum))
                c = w
            self.mlps.append(nn.ModuleList(layers))

    def forward(self, xyz: torch.Tensor, feats: torch.Tensor):
        pts = torch.cat([xyz, feats], dim=-1)  # (B, N, 3+C)
        if self.cfg.npoint is None:
            h = pts
            for layer in self.mlps[0]:
                h = layer(h)  # (B, N, C_l)
            return None, h.amax(dim=1)  # (B, C_out)

        cidx = farthest_point_sample(xyz, self.cfg.npoint)  # (B, S)
        new_xyz = gather_points(xyz, cidx)  # (B, S, 3)
        groups = ball_query(xyz, new_xyz, self.cfg.radii, self.cfg.nsample)  # [(B, S, K_s)]
        outs = []
        for layers, idx in zip(self.mlps, groups):
            if not self.training:  # BN folded, chunked over centroids
                outs.append(self._grouped_mlp_eval(layers, pts, new_xyz, idx))  # (B, S, C_s)
                continue
            w = layers[0].linear.weight  # (C1, 3+C)
            proj = pts @ w.t()  # (B, N, C1)   W [x_j; f_j] for every point once
            cproj = new_xyz @ w[:, :3].t()  # (B, S, C1)   W_x c_i
            h = gather_points(proj, idx) - cproj.unsqueeze(2)  # (B, S, K, C1) = W [x_j - c_i; f_j]
            h = layers[0].bn_act(h)  # (B, S, K, C1)
            for layer in layers[1:]:
                h = layer(h)  # (B, S, K, C_l)
            outs.append(h.amax(dim=2))  # (B, S, C_s)
        return new_xyz, torch.cat(outs, dim=-1)  # (B, S, 3), (B, S, sum C_s)

    def _grouped_mlp_eval(self, layers, pts, new_xyz, idx) -> torch.Tensor:
        """Eval-mode grouped MLP + max-pool, BN folded, in chunks of centroids.

        Chunks of ~``CHUNK_ROWS`` (centroid, neighbour) rows keep the intermediates in cache
        (measured ~1.7x on one core at the paper's size).

        Shapes:
            pts: (B, N, 3+C), new_xyz: (B, S, 3), idx: (B, S, K) -> (B, S, C_last)
        """
        B, N, _ = pts.shape
        S, K = idx.shape[1], idx.shape[2]
        w, b = layers[0].folded()  # (C1, 3+C), (C1,)
        proj = (pts.reshape(B * N, -1) @ w.t())  # (B*N, C1)  W [x_j; f_j] once per point
        cproj = torch.addmm(-b, new_xyz.reshape(B * S, 3), w[:, :3].t())  # (B*S, C1)  W_x c_i - b
        flat = (idx + (torch.arange(B, device=idx.device) * N).view(B, 1, 1)).view(B * S, K)  # (B*S, K)
        folded = [layer.folded() for layer in layers[1:]]
        out = torch.empty(B * S, layers[-1].linear.out_features, dtype=pts.dtype, device=pts.device)
        step = max(1, CHUNK_ROWS // K)
        for s0 in range(0, B * S, step):
            rows = flat[s0:s0 + step]  # (s, K)
            h = proj.index_select(0, rows.reshape(-1)).view(rows.shape[0], K, -1)  # (s, K, C1)
            h.sub_(cproj[s0:s0 + step].unsqueeze(1)).relu_()  # = ReLU(BN(W [x_j - c_i; f_j]))
            h = h.view(-1, h.shape[-1])  # (s*K, C1)
            for wl, bl in folded:
                h = linear_relu(h, wl, bl)  # (s*K, C_l)
            out[s0:s0 + step] = h.view(rows.shape[0], K, -1).amax(dim=1)  # (s, C_last)
        return out.view(B, S, -1)


class PointNet2Encoder(nn.Module):
    """Shape-and-grasp encoder: 4103 points with a gripper indicator -> one embedding.

    SA1 (MSG) -> SA2 (MSG) -> SA3 (global) -> FC [fc..., out_dim] (BN+ReLU between, linear last).

    Shapes:
        points: (B, N, 3 + in_features)  xyz in the unit sphere, then the indicator channel
        returns: (B, out_dim)
    """

    def __init__(self, cfg: EncoderConfig, out_dim: int):
        super().__init__()
        self.cfg, self.out_dim = cfg, out_dim
        m = cfg.bn_momentum
        self.sa1 = SetAbstractionMSG(cfg.sa1, cfg.in_features, m)
        self.sa2 = SetAbstractionMSG(cfg.sa2, cfg.sa1.out_channels, m)
        self.sa3 = SetAbstractionMSG(cfg.sa3, cfg.sa2.out_channels, m)
        layers, c = [], cfg.sa3.out_channels
        for w in cfg.fc:
            layers.append(FCBN(c, w, m))
            c = w
        self.fc = nn.Sequential(*layers)
        self.drop = nn.Dropout(cfg.dropout) if cfg.dropout > 0 else nn.Identity()
        self.out = nn.Linear(c, out_dim)

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        xyz, feats = points[..., :3].contiguous(), points[..., 3:].contiguous()  # (B, N, 3), (B, N, F)
        xyz, feats = self.sa1(xyz, feats)  # (B, 512, 3), (B, 512, 320)
        xyz, feats = self.sa2(xyz, feats)  # (B, 128, 3), (B, 128, 640)
        _, g = self.sa3(xyz, feats)  # (B, 1024)
        return self.out(self.drop(self.fc(g)))  # (B, out_dim)


# ----------------------------------------------------------------------------------------------
# FLOP accounting (used by bench/ and the docs)


def _sa_macs(cfg: SAConfig, n_in: int, c_in: int, precompute: bool) -> int:
    if cfg.npoint is None:
        c, macs = c_in + 3, 0
        for w in cfg.mlps[0]:
            macs += n_in * c * w
            c = w
        return macs
    macs = 0
    for widths, k in zip(cfg.mlps, cfg.nsample):
        k = min(k, n_in)
        c = c_in + 3
        rows_first = n_in if precompute else cfg.npoint * k
        macs += rows_first * c * widths[0]
        c = widths[0]
        for w in widths[1:]:
            macs += cfg.npoint * k * c * w
            c = w
    return macs


def encoder_flops(cfg: EncoderConfig, out_dim: int, precompute: bool = True, n_gripper: int = 7) -> int:
    """FLOPs (2 x multiply-adds) of the encoder's FC layers for ONE grasp.

    ``precompute=False`` counts the textbook PointNet++ (first FC on every grouped pair), which is
    the ~8 GFLOP figure of the paper's size; ``True`` counts what this module executes.
    FPS, ball query, gathers, BN and max-pool are not counted (they are not matmuls).
    """
    n = cfg.num_points + n_gripper
    macs = _sa_macs(cfg.sa1, n, cfg.in_features, precompute)
    macs += _sa_macs(cfg.sa2, cfg.sa1.npoint, cfg.sa1.out_channels, precompute)
    macs += _sa_macs(cfg.sa3, cfg.sa2.npoint, cfg.sa2.out_channels, precompute)
    c = cfg.sa3.out_channels
    for w in (*cfg.fc, out_dim):
        macs += c * w
        c = w
    return 2 * macs
