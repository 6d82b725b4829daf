"""Where a grasp is against gravity: four features from the object's support (the table it stands on).

An object at rest on a table has an up direction a robot knows (the table's normal), and which part
faces up is physics, not a convention: a mug's rim is its top, a pan lies on its bottom, a tool on
its side. Neither of the pose-invariant frames of the other inputs says it (the principal-axis frame
of :func:`grasp.model.inputs.principal_axes` does not know which way is up; the gripper frame turns
with the hand). Per grasp:

==================  ==============================================================================
feature             definition (``up``: unit vector, the support's normal; heights along ``up``)
==================  ==============================================================================
``height``          (grasp centre's height - the cloud's lowest) / the cloud's height, 0 at its
                    foot, 1 at its top
``approach_up``     approach direction (pose x axis) . up: -1 from above, +1 from below
``closing_up``      abs(closing direction (pose y axis) . up): 1 when the jaws close vertically
                    (the jaws are symmetric, hence the absolute value)
``object_height``   the cloud's height, metres
==================  ==============================================================================

They are invariant to a turn of the object about ``up`` (its yaw on the table) and to where the
table is. The procedural dataset's clouds are z-up (its objects are built standing on the plane
z = their lowest point), hence the default ``up = +z``; ``tog infer`` passes the normal of the table
it removed. Whether the released TaskGrasp's fused clouds are z-up was not checked here.
"""
from __future__ import annotations

import numpy as np

SUPPORT_FEATURES = ("height", "approach_up", "closing_up", "object_height")
UP = (0.0, 0.0, 1.0)  # the procedural dataset's up direction (and the default when a capture has no table)


def support_features(cloud: np.ndarray, poses: np.ndarray, up=UP) -> np.ndarray:
    """The four :data:`SUPPORT_FEATURES` of M grasps of one object.

    Args:
        cloud: (N, 3+) float, the object's points (metres; extra columns ignored).
        poses: (M, 4, 4) or (4, 4) grasp poses in the cloud's frame.
        up: (3,) the up direction in that frame (normalised here).

    Shapes:
        -> (M, 4) float32
    """
    u = np.asarray(up, float).reshape(3)
    n = float(np.linalg.norm(u))
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"up must be a non-zero finite 3-vector, got {up!r}")
    u = u / n
    z = np.asarray(cloud, float)[:, :3] @ u  # (N,) heights
    lo, span = float(z.min()), float(np.ptp(z))
    p = np.asarray(poses, float).reshape(-1, 4, 4)
    height = (p[:, :3, 3] @ u - lo) / max(span, 1e-6)  # (M,)
    approach = p[:, :3, 0] @ u  # (M,)
    closing = np.abs(p[:, :3, 1] @ u)  # (M,)
    return np.stack([height, approach, closing, np.full(len(p), span)], axis=1).astype(np.float32)

