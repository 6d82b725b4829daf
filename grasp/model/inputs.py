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
    return cloud[resample_index(cloud.shape[0], n, generator)]


def resample_index(m: int, n: int, generator: torch.Generator) -> torch.Tensor:
    """The rows :func:`resample` keeps of an ``(m, C)`` cloud (the same draws): ``(n,) long``."""
    if m >= n:
        return torch.randperm(m, generator=generator)[:n]  # (n,)
    extra = torch.randint(0, m, (n - m,), generator=generator)  # (n - m,)
    return torch.cat([torch.arange(m), extra])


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
    obj = resample(cloud[:, :3], n_points, make_generator(seed))  # (n, 3)
    return _object_inputs(obj.unsqueeze(0).expand(grasps.shape[0], -1, -1), grasps)


def encode_batch(clouds: list[torch.Tensor], grasps: torch.Tensor, seeds: list[int], n_points: int) -> torch.Tensor:
    """Row ``i`` equals ``encode(clouds[i], grasps[i], n_points, seeds[i]).points`` (byte for byte),
    for B grasps of possibly different objects in one pass (a trainer's batch; only the
    resampling runs per grasp).

    Shapes:
        clouds: B validated float32 (N_i, 3+), grasps: (B, 4, 4) float32 -> (B, n_points + 7, 4)
    """
    obj = torch.stack([resample(c[:, :3], n_points, make_generator(sd)) for c, sd in zip(clouds, seeds)])  # (B, n, 3)
    return _object_inputs(obj, grasps).points


def _object_inputs(obj: torch.Tensor, grasps: torch.Tensor) -> Encoded:
    """The encoding of :func:`encode` from each grasp's resampled object points.

    Shapes:
        obj: (M, n, 3), grasps: (M, 4, 4)
    """
    M, n_points = obj.shape[:2]
    grip = gripper_points(grasps)  # (M, 7, 3)
    xyz = torch.cat([obj, grip], dim=1)  # (M, n+7, 3)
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
    B, N, _ = points.shape
    return _augment(points, aug, _object_draws(B, N, aug, make_generator(seed)))


def augment_batch(points: torch.Tensor, aug: Augmentation, seeds: list[int]) -> torch.Tensor:
    """Row ``i`` equals ``augment(points[i:i+1], aug, seeds[i])``, in one pass.

    Shapes:
        points: (B, N, 4) -> (B, N, 4) new tensor
    """
    return _augment(points, aug, _draws_per_seed(_object_draws, points.shape[1], aug, seeds))


def _draws_per_seed(draw, N: int, aug: "Augmentation", seeds: list[int]) -> dict[str, torch.Tensor]:
    """``draw``'s random numbers for one input of N points per seed, each from its own generator
    (what the augmentation of that input alone would draw), stacked along the batch."""
    draws = [draw(1, N, aug, make_generator(sd)) for sd in seeds]
    return {k: torch.cat([d[k] for d in draws]) for k in (draws[0] if draws else {})}


def _object_draws(B: int, N: int, aug: Augmentation, g: torch.Generator) -> dict[str, torch.Tensor]:
    """What :func:`augment` draws for B inputs of N points, in its order (rotations first)."""
    d = {"rotation": random_rotations(B, g, aug.rotate)}  # (B, 3, 3)
    if aug.jitter_sigma > 0:
        d["noise"] = torch.randn(B, N, 3, generator=g)
    if aug.dropout_max > 0:
        d["ratio"] = torch.rand(B, 1, generator=g)
        d["drop"] = torch.rand(B, N, generator=g)
    return d


def _augment(points: torch.Tensor, aug: Augmentation, draws: dict[str, torch.Tensor]) -> torch.Tensor:
    B, N, _ = points.shape
    xyz, ind = points[..., :3], points[..., 3:]  # (B, N, 3), (B, N, 1)
    obj = ind[..., 0] < 0.5  # (B, N)
    xyz = xyz @ draws["rotation"].transpose(1, 2)  # (B, N, 3)
    if "noise" in draws:
        noise = (draws["noise"] * aug.jitter_sigma).clamp_(-aug.jitter_clip, aug.jitter_clip)
        xyz = xyz + noise * obj.unsqueeze(-1)
    if "drop" in draws:
        ratio = draws["ratio"] * aug.dropout_max  # (B, 1)
        drop = (draws["drop"] < ratio) & obj  # (B, N)
        first = obj.float().argmax(dim=1)  # (B,) first object point
        keep = xyz[torch.arange(B), first].unsqueeze(1).expand(-1, N, -1)  # (B, N, 3)
        xyz = torch.where(drop.unsqueeze(-1), keep, xyz)
    return torch.cat([xyz, ind], dim=-1)


# ---------------------------------------------------------------------------------------------
# Gripper-frame encoding (as grasp evaluators such as GPD / PointNetGPD see a grasp)

CROP_RADIUS = 0.08  # metres: a ball about the grasp centre holding the closing region (half opening 0.07)


def gripper_crop(xyz: torch.Tensor, grasps: torch.Tensor, n_local: int, radius: float = CROP_RADIUS,
                 seed: int = 0) -> torch.Tensor:
    """``n_local`` cloud points drawn from the ball of ``radius`` about each grasp centre (the
    nearest ones when the ball holds fewer), in the gripper frame (metres); seeded, so a trainer
    can compute it once per grasp.

    Shapes:
        xyz: (N, 3), grasps: (M, 4, 4) -> (M, n_local, 3)
    """
    return crop_points(xyz, grasps, gripper_crop_index(xyz, grasps, n_local, radius, seed))


def crop_points(xyz: torch.Tensor, grasps: torch.Tensor, near: torch.Tensor) -> torch.Tensor:
    """The cloud points ``near`` (:func:`gripper_crop_index`) in their grasp's frame, metres.

    Shapes:
        xyz: (N, 3), grasps: (M, 4, 4), near: (M, k) -> (M, k, 3)
    """
    return (xyz[near] - grasps[:, None, :3, 3].float()) @ grasps[:, :3, :3].float()


def gripper_crop_index(xyz: torch.Tensor, grasps: torch.Tensor, n_local: int, radius: float = CROP_RADIUS,
                       seed: int = 0) -> torch.Tensor:
    """Which cloud points :func:`gripper_crop` takes (row by row, in its order).

    Shapes:
        xyz: (N, 3), grasps: (M, 4, 4) -> (M, n_local) int64
    """
    d = torch.cdist(grasps[:, :3, 3].float(), xyz)  # (M, N)
    g = torch.Generator().manual_seed(seed)
    key = torch.where(d <= radius, torch.rand(d.shape, generator=g), 1.0 + d)  # in the ball: random order first
    near = key.topk(min(n_local, xyz.shape[0]), dim=1, largest=False).indices  # (M, k)
    if near.shape[1] < n_local:
        near = torch.cat([near, near[:, :1].expand(-1, n_local - near.shape[1])], dim=1)
    return near


def principal_axes(xyz: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(mean (3,), axes (3, 3))`` of a cloud's principal-axis frame (:func:`grasp.model.probe.principal_frame`);
    a trainer computes it once per object and passes it to :func:`encode_gripper` as ``frame``.

    Shapes:
        xyz: (N, 3) -> (3,), (3, 3)
    """
    from grasp.model.probe import principal_frame

    return xyz.mean(0), torch.as_tensor(principal_frame(xyz.double().numpy())[0], dtype=xyz.dtype)


def upright_axes(xyz: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(mean (3,), axes (3, 3))`` of a gravity-aligned frame: z stays the cloud's z, which must be
    up (the table's normal; the procedural objects are z-up), x is the principal axis of
    the points projected on the table plane, signed by their third moment along it, y = z x x.
    Unlike :func:`principal_axes` the axes cannot swap between a tall and a wide object.

    Shapes:
        xyz: (N, 3) -> (3,), (3, 3)
    """
    mean = xyz.mean(0)
    x = (xyz - mean).double()[:, :2]  # (N, 2) on the table plane
    w, v = torch.linalg.eigh(x.T @ x / max(len(x) - 1, 1))  # ascending
    a = v[:, -1]  # (2,) the long horizontal axis
    if float(((x @ a) ** 3).mean()) < 0:
        a = -a
    axes = torch.tensor([[a[0], -a[1], 0.0], [a[1], a[0], 0.0], [0.0, 0.0, 1.0]], dtype=torch.float64)
    return mean, axes.to(xyz.dtype)


def context_frame(xyz: torch.Tensor, context: str) -> tuple[torch.Tensor, torch.Tensor]:
    """``(mean, axes)`` of the frame the global context of :func:`encode_gripper` is expressed in:
    ``principal`` (:func:`principal_axes`), ``upright`` (:func:`upright_axes`) or ``object`` (the
    cloud's own axes, about its mean: the procedural generator builds each shape family in one
    orientation, so on its data this frame tells the part by position alone; a robot's capture has
    no such frame, the object lies at any yaw: a diagnostic, see the README)."""
    if context == "principal":
        return principal_axes(xyz)
    if context == "upright":
        return upright_axes(xyz)
    if context == "object":
        return xyz.mean(0), torch.eye(3, dtype=xyz.dtype)
    raise InputError(f"context must be one of {', '.join(CONTEXTS)}, not {context!r}")


CONTEXTS = ("gripper", "principal", "upright", "object")  # EncoderConfig.context


def encode_gripper(cloud, grasps, n_points: int = 256, n_local: int = 128, scale: float = 0.25,
                   seed: int | torch.Generator | None = 0, crop: torch.Tensor | None = None,
                   context: str = "gripper", frame: tuple[torch.Tensor, torch.Tensor] | None = None,
                   checked: bool = False, shape: torch.Tensor | None = None,
                   crop_shape: torch.Tensor | None = None) -> torch.Tensor:
    """The object cloud expressed in each grasp's own frame: a local crop plus global context.

    For each grasp: ``n_local`` object points nearest to the grasp centre (the closing region and
    its surroundings) and ``n_points - n_local`` points drawn from the whole cloud (where the grasp
    lies on the object), all in the gripper frame (approach +x, closing y) divided by ``scale``
    metres, so the input is invariant to the object's pose and no rotation augmentation is
    needed. Channels: xyz, 1 inside the closing region, 1 for the local crop. ``crop``: the
    :func:`gripper_crop` of these grasps when already computed. ``context="principal"``: the global
    points and the 7 gripper control points (last channel 2) are expressed in the object's
    principal-axis frame instead (axes by decreasing variance, signs by the third moment; pose
    invariant as well), which tells directly where along the object the hand is. ``checked``:
    ``cloud`` is a float32 tensor the caller has validated already (a trainer encodes each object's
    cloud for every one of its grasps; the result is the same). ``shape``: per-point descriptors of
    the cloud (:func:`grasp.model.local_shape.local_shape`) carried by every object point as F more
    channels after xyz (0 on the gripper points); ``crop_shape``: those of ``crop`` when it is given.

    Shapes:
        cloud: (N, 3+), grasps: (4, 4) or (M, 4, 4), shape: (N, F) -> (M, n_points, 5 [+ F])
    """
    if not checked:
        cloud = _as_tensor(cloud, "cloud", ndim=(2,))
    if cloud.dim() != 2 or cloud.shape[1] < 3 or cloud.shape[0] == 0:
        raise InputError(f"cloud must be (N, 3+) with N > 0, got shape {tuple(cloud.shape)}")
    grasps = _as_tensor(grasps, "grasps", last=(4, 4), ndim=(2, 3))
    if grasps.dim() == 2:
        grasps = grasps.unsqueeze(0)
    if grasps.shape[0] == 0:
        raise InputError("no grasps given")
    if not 0 <= n_local <= n_points:
        raise InputError(f"n_local must be in [0, n_points], got {n_local} of {n_points}")
    if context not in CONTEXTS:
        raise InputError(f"context must be one of {', '.join(CONTEXTS)}, not {context!r}")
    xyz = cloud[:, :3]
    M = grasps.shape[0]
    if shape is not None and (shape.dim() != 2 or shape.shape[0] != xyz.shape[0]):
        raise InputError(f"shape must be (N, F) for the cloud's {xyz.shape[0]} points, got {tuple(shape.shape)}")
    glob_shape = None
    if shape is None:
        glob = resample(xyz, n_points - n_local, make_generator(seed))  # (n_g, 3) shared by the M grasps
    else:  # the same draw, the descriptors along
        both = resample(torch.cat([xyz, shape.to(xyz.dtype)], dim=1), n_points - n_local, make_generator(seed))
        glob, glob_shape = both[:, :3], both[:, 3:]  # (n_g, 3), (n_g, F)
    if context != "gripper":
        mean, axes = context_frame(xyz, context) if frame is None else frame  # (3,), (3, 3)
        ctx = torch.cat([((glob - mean) @ axes).unsqueeze(0).expand(M, -1, -1),
                         (gripper_points(grasps) - mean) @ axes], dim=1)  # (M, n_g + 7, 3)
    else:
        ctx = (glob.unsqueeze(0) - grasps[:, None, :3, 3]) @ grasps[:, :3, :3]  # (M, n_g, 3) gripper frame
    if n_local and crop is None:
        near = gripper_crop_index(xyz, grasps, n_local)  # (M, n_local)
        crop = crop_points(xyz, grasps, near)  # (M, n_local, 3), as gripper_crop
        if shape is not None:
            crop_shape = shape.to(xyz.dtype)[near]  # (M, n_local, F)
    if shape is not None and n_local and crop_shape is None:
        raise InputError("a given crop needs its crop_shape when the points carry shape descriptors")
    ctx_shape = None if glob_shape is None else glob_shape.unsqueeze(0).expand(M, -1, -1)  # (M, n_g, F)
    return _gripper_inputs(ctx, context != "gripper", crop if n_local else None, scale, ctx_shape,
                           crop_shape if n_local else None)


def encode_gripper_batch(clouds: list[torch.Tensor], grasps: torch.Tensor, seeds: list[int], n_points: int,
                         n_local: int, scale: float, crops: torch.Tensor | None,
                         frames: list[tuple[torch.Tensor, torch.Tensor]] | None,
                         shapes: list[torch.Tensor] | None = None,
                         crop_shapes: torch.Tensor | None = None) -> torch.Tensor:
    """Row ``i`` equals ``encode_gripper(clouds[i], grasps[i], ..., seed=seeds[i], crop=crops[i:i+1],
    frame=frames[i], checked=True)`` (byte for byte), for B grasps of possibly different objects in
    one pass: a trainer's batch. Only the resampling and the context frame's product run per grasp.

    Args:
        clouds: B validated float32 ``(N_i, 3)`` clouds (one object's tensor may repeat).
        grasps: ``(B, 4, 4)`` float32 poses; crops: ``(B, n_local, 3)`` their :func:`gripper_crop`
            (None when ``n_local == 0``); frames: per grasp its cloud's context frame ``(mean (3,),
            axes (3, 3))`` (None: the gripper context); shapes: per grasp its cloud's ``(N_i, F)``
            descriptors and crop_shapes ``(B, n_local, F)`` those of the crops (None: none).

    Shapes:
        -> (B, n_points, 5 [+ F])
    """
    ctx_shape = None
    if shapes is None:
        globs = [resample(c, n_points - n_local, make_generator(sd)) for c, sd in zip(clouds, seeds)]  # B x (n_g, 3)
    else:
        rows = [resample_index(len(c), n_points - n_local, make_generator(sd)) for c, sd in zip(clouds, seeds)]
        globs = [c[r] for c, r in zip(clouds, rows)]  # B x (n_g, 3): resample's rows of the points ...
        ctx_shape = torch.stack([f[r] for f, r in zip(shapes, rows)])  # (B, n_g, F) ... and of their descriptors
    if frames is not None:  # per grasp, the very products encode_gripper computes (a batched one rounds differently)
        ctx = torch.stack([torch.cat([(gl - mean) @ axes, (gripper_points(grasps[i:i + 1])[0] - mean) @ axes])
                           for i, (gl, (mean, axes)) in enumerate(zip(globs, frames))])  # (B, n_g + 7, 3)
    else:
        ctx = (torch.stack(globs) - grasps[:, None, :3, 3]) @ grasps[:, :3, :3]  # (B, n_g, 3)
    return _gripper_inputs(ctx, frames is not None, crops if n_local else None, scale, ctx_shape,
                           crop_shapes if n_local else None)


def _gripper_inputs(ctx: torch.Tensor, framed: bool, crop: torch.Tensor | None, scale: float,
                    ctx_shape: torch.Tensor | None = None, crop_shape: torch.Tensor | None = None) -> torch.Tensor:
    """The channels of :func:`encode_gripper` from each grasp's context points (its drawn global
    points, then with ``framed`` the 7 gripper points, in the context frame) and local crop; with
    ``ctx_shape`` (the drawn global points' descriptors) and ``crop_shape``, F channels after xyz.

    Shapes:
        ctx: (M, n_g (+ 7), 3), crop: (M, n_local, 3), ctx_shape: (M, n_g, F), crop_shape: (M, n_local, F)
        -> (M, n_g (+ 7) + n_local, 5 [+ F])
    """
    from grasp.geometry import DEFAULT_HAND

    M, n_c = ctx.shape[:2]
    n_g = n_c - NUM_GRIPPER_POINTS if framed else n_c
    flags = [torch.zeros(M, n_g)] + ([torch.full((M, NUM_GRIPPER_POINTS), 2.0)] if framed else [])
    parts = [ctx]
    if crop is not None:
        parts.append(crop)
        flags.append(torch.ones(M, crop.shape[1]))
    local = torch.cat(parts, dim=1)  # (M, n, 3) metres, gripper frame
    kind = torch.cat(flags, dim=1)  # (M, n) 0 global, 1 crop, 2 gripper points
    region = DEFAULT_HAND.closing_region()
    lo, hi = torch.tensor(region.lo, dtype=local.dtype), torch.tensor(region.hi, dtype=local.dtype)
    inside = ((local >= lo) & (local <= hi)).all(dim=-1).float()  # (M, n)
    if framed:
        inside = inside * (kind == 1)  # only the crop is in the gripper frame
    if ctx_shape is None:
        return torch.cat([local / scale, inside.unsqueeze(-1), kind.unsqueeze(-1)], dim=-1)
    F = ctx_shape.shape[-1]
    rows = [ctx_shape] + ([torch.zeros(M, NUM_GRIPPER_POINTS, F)] if framed else [])
    rows += [crop_shape] if crop is not None else []
    shape = torch.cat(rows, dim=1).to(local.dtype)  # (M, n, F), 0 on the gripper points
    return torch.cat([local / scale, shape, inside.unsqueeze(-1), kind.unsqueeze(-1)], dim=-1)


def _gripper_draws(B: int, N: int, aug: "Augmentation", g: torch.Generator) -> dict[str, torch.Tensor]:
    """The random numbers :func:`augment_gripper` draws for B inputs of N points, in its order."""
    d = {}
    if aug.rotate != "none":
        d["flip"] = torch.rand(B, generator=g)  # (B,)
    if aug.jitter_sigma > 0:
        d["noise"] = torch.randn(B, N, 3, generator=g)  # (B, N, 3)
    if aug.dropout_max > 0:
        d["ratio"] = torch.rand(B, 1, generator=g)  # (B, 1)
        d["drop"] = torch.rand(B, N, generator=g)  # (B, N)
    return d


def augment_gripper(points: torch.Tensor, aug: "Augmentation", seed: int | torch.Generator | None = None) -> torch.Tensor:
    """Gripper-frame inputs: the hand's own symmetry (a half turn about the approach axis swaps
    the jaws: y, z -> -y, -z) when ``aug.rotate != "none"``, jitter, and dropout of the global points.

    Shapes:
        points: (B, N, C) from :func:`encode_gripper` -> (B, N, C) new tensor
    """
    B, N, _ = points.shape
    return _augment_gripper(points, aug, _gripper_draws(B, N, aug, make_generator(seed)))


def augment_gripper_batch(points: torch.Tensor, aug: "Augmentation", seeds: list[int]) -> torch.Tensor:
    """Row ``i`` equals ``augment_gripper(points[i:i+1], aug, seeds[i])``, in one pass.

    Shapes:
        points: (B, N, C) -> (B, N, C) new tensor
    """
    return _augment_gripper(points, aug, _draws_per_seed(_gripper_draws, points.shape[1], aug, seeds))


def _augment_gripper(points: torch.Tensor, aug: "Augmentation", draws: dict[str, torch.Tensor]) -> torch.Tensor:
    B, N, _ = points.shape
    xyz, rest = points[..., :3], points[..., 3:]
    kind = rest[..., -1]  # (B, N) 0 global, 1 crop, 2 gripper points (principal context)
    gripper_frame = (kind == 1) | ~(kind == 2).any(dim=1, keepdim=True)  # (B, N) points in the grasp frame
    if "flip" in draws:
        flip = (draws["flip"] < 0.5).float().mul(2).sub(1)  # (B,) +-1
        f = torch.stack([torch.ones(B), flip, flip], dim=-1).unsqueeze(1)  # (B, 1, 3)
        xyz = torch.where(gripper_frame.unsqueeze(-1), xyz * f, xyz)
    if "noise" in draws:
        noise = (draws["noise"] * aug.jitter_sigma).clamp_(-aug.jitter_clip, aug.jitter_clip)
        xyz = xyz + noise * (kind != 2).unsqueeze(-1)
    if "drop" in draws:
        glob = kind < 0.5  # (B, N) global points only
        ratio = draws["ratio"] * aug.dropout_max
        drop = (draws["drop"] < ratio) & glob
        first = glob.float().argmax(dim=1)
        keep = xyz[torch.arange(B), first].unsqueeze(1).expand(-1, N, -1)
        xyz = torch.where(drop.unsqueeze(-1), keep, xyz)
    return torch.cat([xyz, rest], dim=-1)


AUGMENTATIONS = {
    "paper": Augmentation(),  # SO(3), jitter 0.01, dropout up to 87.5 % (the PointNet++ reference values)
    "mild": Augmentation(rotate="z", jitter_sigma=0.005, jitter_clip=0.02, dropout_max=0.2),
    "none": Augmentation(rotate="none", jitter_sigma=0.0, dropout_max=0.0),
}


def encode_for(enc_cfg, cloud, grasps, seed: int | torch.Generator | None = 0, crop=None, frame=None,
               checked: bool = False, shape=None, crop_shape=None) -> torch.Tensor:
    """The model input of an encoder configuration (``enc_cfg.frame``): (M, N, 3 + in_features).
    ``crop`` / ``frame``: the grasps' :func:`gripper_crop` and the cloud's :func:`principal_axes`
    when already computed; ``checked``: the cloud is a validated float32 tensor (gripper-frame
    encodings; the result is the same). With ``enc_cfg.local_shape``: ``shape`` the cloud's
    :func:`grasp.model.local_shape.local_shape` (computed here when None), ``crop_shape`` the
    given crop's."""
    if enc_cfg.frame == "gripper":
        if enc_cfg.local_shape and shape is None:
            from grasp.model.local_shape import local_shape

            shape = local_shape(cloud)
        return encode_gripper(cloud, grasps, enc_cfg.num_points, enc_cfg.local_points, enc_cfg.frame_scale, seed,
                              crop, enc_cfg.context, frame, checked, shape if enc_cfg.local_shape else None,
                              crop_shape)
    return encode(cloud, grasps, enc_cfg.num_points, seed).points


def augment_for(enc_cfg, points: torch.Tensor, aug: "Augmentation", seed=None) -> torch.Tensor:
    if enc_cfg.frame == "gripper":
        return augment_gripper(points, aug, seed)
    return augment(points, aug, seed)
