"""Local shape descriptors: how thick, wide and long the surface is around each point.

A plain PointNet (:mod:`grasp.model.pointnet`) reads every point on its own; what separates a
handle from a blade or a rim from a body is the shape of the surface around a point, which it
could only piece together from the coordinates of many points. The part oracle
(:mod:`grasp.experiments.oracle`) showed that telling the parts apart is what held-out objects
lack. Per point, the spread of its neighbourhood along its principal directions: the square
roots of the eigenvalues of the covariance of its ``k`` nearest neighbours, largest first (a
thin handle: one large, two small; a flat blade: two large, one small), at two scales, in
centimetres. They do not depend on the object's pose. The neighbourhoods are taken among the
cloud's points thinned to one per ``VOXEL`` cube, so that they span the same surface whatever
the cloud's density (a fused scan or a single view); every point gets the descriptors of its
nearest thinned point.

Shapes:
    xyz: (N, 3) -> (N, CHANNELS) float32
"""
from __future__ import annotations

import numpy as np
import torch

VOXEL = 0.004  # metres: the cloud is thinned to one point per cube of this side before the neighbourhoods
SCALES = (24, 128)  # neighbours per neighbourhood among the thinned points (about 1.2 and 2.8 cm across)
CHANNELS = 3 * len(SCALES)  # per-point input channels (EncoderConfig.local_shape)
UNIT = 0.01  # metres per unit of the descriptors (centimetres)


def local_shape(xyz) -> torch.Tensor:
    """The :data:`CHANNELS` descriptors of every point of a cloud (see the module docstring).

    Shapes:
        xyz: (N, 3+) metres (extra columns ignored) -> (N, CHANNELS) float32
    """
    import open3d as o3d
    from scipy.spatial import cKDTree

    p = np.asarray(xyz.detach().cpu().numpy() if torch.is_tensor(xyz) else xyz, dtype=np.float64)[:, :3]
    if len(p) == 0:
        return torch.zeros(0, CHANNELS)
    thin = np.asarray(o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p)).voxel_down_sample(VOXEL).points)
    tree = cKDTree(thin)
    k_max = min(max(SCALES), len(thin))
    nearest_k = tree.query(thin, k=k_max)[1].reshape(len(thin), k_max)  # (T, k_max), nearest first
    out = []
    for k in SCALES:
        k = min(k, len(thin))
        g = thin[nearest_k[:, :k]]  # (T, k, 3): the k nearest are the first k of the k_max nearest
        nb = g - g.mean(axis=1, keepdims=True)  # (T, k, 3)
        cov = np.matmul(nb.transpose(0, 2, 1), nb) / k  # (T, 3, 3)
        out.append(np.sqrt(np.clip(np.linalg.eigvalsh(cov)[:, ::-1], 0.0, None)) / UNIT)  # (T, 3) largest first
    per_thin = np.concatenate(out, axis=1)  # (T, CHANNELS)
    nearest = tree.query(p, k=1)[1]  # (N,)
    return torch.from_numpy(per_thin[nearest].astype(np.float32))
