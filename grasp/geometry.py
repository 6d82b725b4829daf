"""Grasp conventions, used by every module of :mod:`grasp` (sampler, checks, pictures, models).

Gripper frame (the TaskGrasp convention, which the public data uses):

- approach along **+x**: the hand moves along +x towards the object;
- closing along **y**: the two jaws sit at ``y = +-opening/2`` and close towards ``y = 0``;
- ``z = x cross y`` is the height of the fingers (their thin direction);
- the fingers run from ``x = -finger_depth/2`` (palm face) to ``x = +finger_depth/2`` (tips),
  so the origin is the centre of the closing region;
- the palm and wrist are one box behind the palm face, down to ``x = -(finger_depth/2 + palm_depth)``.

With the default :class:`HandGeometry` the seven control points are exactly those of TaskGrasp:
``(-0.10,0,0), (-0.03,0,0), (-0.03,0.07,0), (0.03,0.07,0), (-0.03,0.07,0), (-0.03,-0.07,0),
(0.03,-0.07,0)``. A grasp pose is a ``(4, 4) float`` homogeneous matrix mapping gripper-frame
coordinates to object (input) coordinates; its rotation columns are the approach, closing and
height axes. This module imports only numpy.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "HandGeometry",
    "DEFAULT_HAND",
    "Box",
    "pose_from_axes",
    "invert_poses",
    "transform_points",
    "to_gripper_frame",
    "control_points",
    "approach_axis",
    "closing_axis",
    "height_axis",
    "positions",
    "is_valid_pose",
    "as_poses",
]


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in the gripper frame: ``lo`` and ``hi`` are ``(3,) float`` corners."""

    name: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """``(N,) bool``: which of ``points`` ``(N, 3) float`` (gripper frame) lie in the box
        grown by ``margin`` metres on every side."""
        lo = np.asarray(self.lo) - margin
        hi = np.asarray(self.hi) + margin
        return np.all((points >= lo) & (points <= hi), axis=-1)

    def grid(self, n: int = 3) -> np.ndarray:
        """``(n**3, 3) float``: a regular grid of points filling the box (corners included)."""
        axes = [np.linspace(a, b, n) for a, b in zip(self.lo, self.hi)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


@dataclass(frozen=True)
class HandGeometry:
    """A parallel-jaw hand (defaults: the Sawyer gripper approximated by TaskGrasp), in metres.

    opening:       distance between the inner faces of the open jaws (along y).
    finger_depth:  length of the fingers along the approach axis x.
    finger_width:  thickness of one finger along y (outside the opening).
    hand_height:   extent of fingers and palm along z.
    palm_depth:    palm plus wrist behind the palm face, along -x.
    """

    opening: float = 0.14
    finger_depth: float = 0.06
    finger_width: float = 0.01
    hand_height: float = 0.02
    palm_depth: float = 0.07

    def __post_init__(self) -> None:
        for name in ("opening", "finger_depth", "finger_width", "hand_height", "palm_depth"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"hand {name} must be a positive number of metres, got {value!r}")

    # -- derived extents (gripper frame) -------------------------------------------------------
    @property
    def half_opening(self) -> float:
        return self.opening / 2.0

    @property
    def palm_x(self) -> float:
        """x of the palm face (where the fingers start)."""
        return -self.finger_depth / 2.0

    @property
    def tip_x(self) -> float:
        """x of the finger tips."""
        return self.finger_depth / 2.0

    @property
    def back_x(self) -> float:
        """x of the back of the wrist (the first control point)."""
        return self.palm_x - self.palm_depth

    @property
    def outer_half_width(self) -> float:
        """Half width of the whole hand along y (jaw plus finger thickness)."""
        return self.half_opening + self.finger_width

    @property
    def radius(self) -> float:
        """Radius of a sphere about the origin that holds the whole hand."""
        return float(np.linalg.norm([self.back_x, self.outer_half_width, self.hand_height / 2.0]))

    def boxes(self) -> tuple[Box, Box, Box]:
        """The three solid parts: left finger (-y), right finger (+y) and palm (with wrist)."""
        h, w, o = self.hand_height / 2.0, self.outer_half_width, self.half_opening
        left = Box("left_finger", (self.palm_x, -w, -h), (self.tip_x, -o, h))
        right = Box("right_finger", (self.palm_x, o, -h), (self.tip_x, w, h))
        palm = Box("palm", (self.back_x, -w, -h), (self.palm_x, w, h))
        return left, right, palm

    def closing_region(self) -> Box:
        """The space between the open jaws, where the object must be."""
        h, o = self.hand_height / 2.0, self.half_opening
        return Box("closing_region", (self.palm_x, -o, -h), (self.tip_x, o, h))

    def control_points(self) -> np.ndarray:
        """``(7, 3) float``: the TaskGrasp control points in the gripper frame."""
        o, px, tx = self.half_opening, self.palm_x, self.tip_x
        return np.array(
            [
                [self.back_x, 0.0, 0.0],
                [px, 0.0, 0.0],
                [px, o, 0.0],
                [tx, o, 0.0],
                [px, o, 0.0],
                [px, -o, 0.0],
                [tx, -o, 0.0],
            ]
        )

    def wireframe(self) -> np.ndarray:
        """``(6, 2) int``: segments joining consecutive control points, which draw the gripper
        as in the TaskGrasp pictures (wrist stem, palm bar, both fingers)."""
        return np.stack([np.arange(6), np.arange(1, 7)], axis=1)


DEFAULT_HAND = HandGeometry()


# -- poses ---------------------------------------------------------------------------------------
def as_poses(poses: np.ndarray) -> np.ndarray:
    """Return ``poses`` as a ``(K, 4, 4) float`` array (a single ``(4, 4)`` pose becomes ``K=1``);
    raise ``ValueError`` on another shape or non-finite values."""
    arr = np.asarray(poses, dtype=float)
    if arr.shape == (4, 4):
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ValueError(f"grasp poses must be a (K, 4, 4) array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("grasp poses contain NaN or infinite values")
    return arr


def pose_from_axes(position: np.ndarray, approach: np.ndarray, closing: np.ndarray) -> np.ndarray:
    """Build poses from ``position``, ``approach`` (x) and ``closing`` (y) directions.

    Inputs are ``(3,)`` or ``(K, 3) float``; ``closing`` is orthogonalised against ``approach``
    and both are normalised, the height axis is ``approach x closing``. Returns ``(4, 4)`` or
    ``(K, 4, 4) float``.
    """
    single = np.ndim(position) == 1
    t = np.atleast_2d(np.asarray(position, float))
    x = np.atleast_2d(np.asarray(approach, float))
    y = np.atleast_2d(np.asarray(closing, float))
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    y = y - np.sum(y * x, axis=1, keepdims=True) * x
    y = y / np.linalg.norm(y, axis=1, keepdims=True)
    z = np.cross(x, y)
    out = np.zeros((len(t), 4, 4))
    out[:, :3, 0], out[:, :3, 1], out[:, :3, 2], out[:, :3, 3] = x, y, z, t
    out[:, 3, 3] = 1.0
    return out[0] if single else out


def invert_poses(poses: np.ndarray) -> np.ndarray:
    """Inverse of rigid ``(K, 4, 4)`` (or ``(4, 4)``) poses, same shape."""
    p = np.asarray(poses, float)
    r = np.swapaxes(p[..., :3, :3], -1, -2)
    out = np.zeros_like(p)
    out[..., :3, :3] = r
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", r, p[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def transform_points(poses: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply poses to points: ``(4, 4)`` with ``(N, 3)`` gives ``(N, 3)``; ``(K, 4, 4)`` with
    ``(N, 3)`` gives ``(K, N, 3)``."""
    p = np.asarray(poses, float)
    pts = np.asarray(points, float)
    return np.einsum("...ij,nj->...ni", p[..., :3, :3], pts) + p[..., None, :3, 3]


def to_gripper_frame(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``(N, 3) float`` object points expressed in the gripper frame of one ``(4, 4)`` pose."""
    p = np.asarray(pose, float)
    return (np.asarray(points, float) - p[:3, 3]) @ p[:3, :3]


def control_points(poses: np.ndarray, hand: HandGeometry = DEFAULT_HAND) -> np.ndarray:
    """``(K, 7, 3) float``: the control points of each pose in object coordinates."""
    return transform_points(as_poses(poses), hand.control_points())


def approach_axis(poses: np.ndarray) -> np.ndarray:
    """``(K, 3) float`` approach directions (x axes)."""
    return as_poses(poses)[:, :3, 0]


def closing_axis(poses: np.ndarray) -> np.ndarray:
    """``(K, 3) float`` closing directions (y axes)."""
    return as_poses(poses)[:, :3, 1]


def height_axis(poses: np.ndarray) -> np.ndarray:
    """``(K, 3) float`` finger height directions (z axes)."""
    return as_poses(poses)[:, :3, 2]


def positions(poses: np.ndarray) -> np.ndarray:
    """``(K, 3) float`` grasp centres (translations)."""
    return as_poses(poses)[:, :3, 3]


def is_valid_pose(poses: np.ndarray, atol: float = 1e-6) -> np.ndarray:
    """``(K,) bool``: rotation part orthonormal with determinant +1 and last row ``0 0 0 1``."""
    p = as_poses(poses)
    r = p[:, :3, :3]
    ortho = np.all(np.abs(np.einsum("kji,kjl->kil", r, r) - np.eye(3)) < atol, axis=(1, 2))
    det = np.abs(np.linalg.det(r) - 1.0) < atol
    last = np.all(np.abs(p[:, 3] - [0, 0, 0, 1]) < atol, axis=1)
    return ortho & det & last
