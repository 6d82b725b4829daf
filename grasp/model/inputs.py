"""The model's input encoding (taskgrasp-format.md, "Gripper and input encoding") and augmentation.

A sample is the object cloud resampled to ``n_points`` plus the 7 gripper control points moved by
the grasp pose, with a 4th channel (0 object, 1 gripper), centred on the centroid of all
``n_points + 7`` points and scaled into the unit sphere.  Every random choice takes an explicit
seed or ``torch.Generator``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from .errors import InputError

# Gripper frame: approach +x, closing along y (metres). Seven points, the 3rd repeated as the 5th.
GRIPPER_POINTS = torch.tensor([
    [-0.10, 0.00, 0.0],
    [-0.03, 0.00, 0.0],
    [-0.03, 0.07, 0.0],
    [0.03, 0.07, 0.0],
    [-0.03, 0.07, 0.0],
    [-0.03, -0.07, 0.0],
    [0.03, -0.07, 0.0],
])  # (7, 3)
NUM_GRIPPER_POINTS = 7


def make_generator(seed: int | torch.Generator | None) -> torch.Generator:
    """A CPU generator from a seed (``None`` draws a fresh seed), or the generator itself."""
    if isinstance(seed, torch.Generator):
        return seed
    g = torch.Generator()
    g.manual_seed(int(torch.seed()) if seed is None else int(seed))
    return g


def _as_tensor(x, name: str, last: tuple[int, ...] | None = None, ndim: tuple[int, ...] = ()) -> torch.Tensor:
    try:
        t = torch.as_tensor(np.asarray(x) if not torch.is_tensor(x) else x).float()
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} is not a numeric array: {e}") from None
    if ndim and t.dim() not in ndim:
        raise InputError(f"{name} must have {' or '.join(map(str, ndim))} dimensions, got shape {tuple(t.shape)}")
    if last is not None and tuple(t.shape[-len(last):]) != last:
        raise InputError(f"{name} must end in shape {last}, got {tuple(t.shape)}")
    if not torch.isfinite(t).all():
        raise InputError(f"{name} contains NaN or infinite values")
    return t


def resample(cloud: torch.Tensor, n: int, generator: torch.Generator) -> torch.Tensor:
    """Random subset without replacement when larger than ``n``, all points plus random
    duplicates when smaller.

    Shapes:
        cloud: (N, C) -> (n, C)
    """
    m = cloud.shape[0]
    if m >= n:
        idx = torch.randperm(m, generator=generator)[:n]  # (n,)
    else:
        extra = torch.randint(0, m, (n - m,), generator=generator)  # (n - N,)
        idx = torch.cat([torch.arange(m), extra])
    return cloud[idx]


def gripper_points(grasps: torch.Tensor) -> torch.Tensor:
    """The 7 control points moved by each grasp pose.

    Shapes:
        grasps: (M, 4, 4) homogeneous poses in the object frame -> (M, 7, 3)
    """
    rot, trans = grasps[:, :3, :3], grasps[:, :3, 3]  # (M, 3, 3), (M, 3)
    return GRIPPER_POINTS.to(grasps) @ rot.transpose(1, 2) + trans[:, None]  # (M, 7, 3)


@dataclass
class Encoded:
    """Encoded model inputs for M grasps of one object.

    points: (M, n+7, 4) xyz in the unit sphere + indicator; center: (M, 3) the subtracted
    centroid (object frame, metres); scale: (M,) the divisor; grasps: (M, 4, 4) the poses in the
    normalised frame (translation centred and scaled).
    """

    points: torch.Tensor
    center: torch.Tensor
    scale: torch.Tensor
    grasps: torch.Tensor


def encode(cloud, grasps, n_points: int = 4096, seed: int | torch.Generator | None = 0) -> Encoded:
    """Encode one object cloud with M grasps (one resampling shared by all M grasps).

    Args:
        cloud: (N, 3) or (N, 3 + k) array; only xyz is used (metres, object frame).
        grasps: (4, 4) or (M, 4, 4) grasp poses in the same frame.
        n_points: object points after resampling (the paper: 4096).
        seed: int seed or ``torch.Generator`` for the resampling.
    """
    cloud = _as_tensor(cloud, "cloud", ndim=(2,))
    if cloud.shape[1] < 3 or cloud.shape[0] == 0:
        raise InputError(f"cloud must be (N, 3+) with N > 0, got shape {tuple(cloud.shape)}")
    grasps = _as_tensor(grasps, "grasps", last=(4, 4), ndim=(2, 3))
    if grasps.dim() == 2:
        grasps = grasps.unsqueeze(0)
    if grasps.shape[0] == 0:
        raise InputError("no grasps given")
    g = make_generator(seed)
    obj = resample(cloud[:, :3], n_points, g)  # (n, 3)
    M = grasps.shape[0]
    grip = gripper_points(grasps)  # (M, 7, 3)
    xyz = torch.cat([obj.unsqueeze(0).expand(M, -1, -1), grip], dim=1)  # (M, n+7, 3)
    center = xyz.mean(dim=1)  # (M, 3)
    xyz = xyz - center[:, None]  # (M, n+7, 3)
    scale = xyz.norm(dim=-1).amax(dim=1).clamp_min(1e-9)  # (M,)
    xyz = xyz / scale[:, None, None]
    ind = torch.zeros(M, n_points + NUM_GRIPPER_POINTS, 1)  # (M, n+7, 1)
    ind[:, n_points:] = 1.0
    g_norm = grasps.clone()
    g_norm[:, :3, 3] = (grasps[:, :3, 3] - center) / scale[:, None]
    return Encoded(torch.cat([xyz, ind], dim=-1), center, scale, g_norm)


@dataclass(frozen=True)
class Augmentation:
    """Training-time perturbations of encoded inputs (values of the PointNet++ reference code)."""

    rotate: str = "so3"  # "so3": uniform random rotation; "z": about the vertical axis; "none"
    jitter_sigma: float = 0.01  # std of Gaussian jitter on object points (unit-sphere units); 0 = off
    jitter_clip: float = 0.05  # jitter clipped to +- this
    dropout_max: float = 0.875  # per sample, drop a U(0, max) fraction of object points (replaced by the first)


def random_rotations(b: int, generator: torch.Generator, mode: str = "so3") -> torch.Tensor:
    """Random rotation matrices: uniform on SO(3) (normalised Gaussian quaternions) or about z.

    Shapes:
        returns: (b, 3, 3)
    """
    if mode == "z":
        t = torch.rand(b, generator=generator) * 2 * torch.pi
        c, s, z, o = t.cos(), t.sin(), torch.zeros(b), torch.ones(b)
        return torch.stack([c, -s, z, s, c, z, z, z, o], dim=-1).view(b, 3, 3)
    if mode == "none":
        return torch.eye(3).expand(b, 3, 3).clone()
    if mode != "so3":
        raise InputError(f"rotate must be 'so3', 'z' or 'none', not {mode!r}")
    q = torch.randn(b, 4, generator=generator)
    w, x, y, z = (q / q.norm(dim=-1, keepdim=True)).unbind(-1)
    return torch.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    ], dim=-1).view(b, 3, 3)


def augment(points: torch.Tensor, aug: Augmentation = Augmentation(),
            seed: int | torch.Generator | None = None) -> torch.Tensor:
    """Rotate (about the centroid, i.e. the origin), jitter and drop out points of a batch.

    Gripper points (indicator 1) are rotated with the object but never jittered or dropped.

    Shapes:
        points: (B, N, 4) encoded inputs -> (B, N, 4) new tensor
    """
    g = make_generator(seed)
    B, N, _ = points.shape
    xyz, ind = points[..., :3], points[..., 3:]  # (B, N, 3), (B, N, 1)
    obj = ind[..., 0] < 0.5  # (B, N)
    xyz = xyz @ random_rotations(B, g, aug.rotate).transpose(1, 2)  # (B, N, 3)
    if aug.jitter_sigma > 0:
        noise = (torch.randn(B, N, 3, generator=g) * aug.jitter_sigma).clamp_(-aug.jitter_clip, aug.jitter_clip)
        xyz = xyz + noise * obj.unsqueeze(-1)
    if aug.dropout_max > 0:
        ratio = torch.rand(B, 1, generator=g) * aug.dropout_max  # (B, 1)
        drop = (torch.rand(B, N, generator=g) < ratio) & obj  # (B, N)
        first = obj.float().argmax(dim=1)  # (B,) first object point
        keep = xyz[torch.arange(B), first].unsqueeze(1).expand(-1, N, -1)  # (B, N, 3)
        xyz = torch.where(drop.unsqueeze(-1), keep, xyz)
    return torch.cat([xyz, ind], dim=-1)
