"""Stage 1 and the local frames: surface normals of a cloud (open3d k-NN PCA), re-fitted on each
point's own surface layer, their reliability, and the frames of the seeds they give."""
from __future__ import annotations

import numpy as np

from grasp.sampler.config import SamplerConfig

__all__ = ["estimate_normals", "refine_normals", "normal_reliability", "local_frames", "family_frames"]


def estimate_normals(points: np.ndarray, k: int = 20) -> np.ndarray:
    """``(N, 3) float`` unit normals of ``points`` ``(N, 3)`` by open3d k-NN PCA (sign arbitrary)."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(points, dtype=np.float64)))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(knn=int(k)))
    return np.asarray(pcd.normals).copy()


def refine_normals(points: np.ndarray, normals: np.ndarray, tree, k: int = 12, tol: float = 0.0015, iterations: int = 2) -> np.ndarray:
    """``(N, 3) float`` normals re-fitted on each point's own surface layer: k-NN PCA restricted
    to the neighbours within ``tol`` metres of the current tangent plane. On thin walls and
    blades (a few millimetres, about the cloud's spacing) plain k-NN normals mix the two faces
    and come out tilted by tens of degrees; this keeps the face the point lies on."""
    k = min(int(k), len(points))
    _, idx = tree.query(points, k=k)
    d = points[idx] - points[:, None]  # (N, k, 3)
    n = normals
    for _ in range(iterations):
        w = (np.abs(np.einsum("nki,ni->nk", d, n)) <= tol).astype(float)[..., None]
        m = (w * d).sum(1) / np.maximum(w.sum(1), 1.0)
        c = (d - m[:, None]) * w
        _, v = np.linalg.eigh(np.einsum("nki,nkj->nij", c, c))
        n_new = v[:, :, 0]
        few = w[:, :, 0].sum(1) < 4  # too few points on the layer: keep the previous normal
        n = np.where(few[:, None], n, n_new)
    return n


def normal_reliability(points: np.ndarray, normals: np.ndarray, tree, k: int = 8, min_agreement: float = 0.97) -> np.ndarray:
    """``(N,) bool``: points whose ``k`` nearest neighbours have consistent normals (not on a
    sharp edge or corner, where estimated normals are blends of the faces). The agreement is the
    largest eigenvalue of the mean ``n n^T`` (1: all parallel, sign ignored)."""
    if min_agreement <= 0:
        return np.ones(len(points), bool)
    _, idx = tree.query(points, k=min(k, len(points)))
    nb = normals[idx]
    cov = np.einsum("nki,nkj->nij", nb, nb) / nb.shape[1]
    return np.linalg.eigvalsh(cov)[:, 2] >= min_agreement


def local_frames(normals, tree, centres, cfg: SamplerConfig, rng):
    """Normal ``n``, binormal ``b`` and curvature axis ``a`` at ``centres`` ``(S, 3)``, each
    ``(S, 3) float``."""
    k = min(cfg.frame_neighbours, len(normals))
    _, idx = tree.query(centres, k=k, distance_upper_bound=cfg.frame_radius)
    padded = np.vstack([normals, np.zeros((1, 3))])  # missing neighbours index len(normals)
    nb = padded[np.minimum(idx, len(normals))].reshape(len(centres), k, 3)
    cov = np.einsum("ski,skj->sij", nb, nb)
    w, v = np.linalg.eigh(cov)
    n = v[:, :, 2]
    a = v[:, :, 0].copy()
    flat = (w[:, 1] - w[:, 0]) < 0.02 * np.maximum(w[:, 2], 1e-12)
    if flat.any():  # no preferred axis: a random tangent direction
        r = rng.normal(size=(int(flat.sum()), 3))
        r -= np.sum(r * n[flat], axis=1, keepdims=True) * n[flat]
        a[flat] = r / np.linalg.norm(r, axis=1, keepdims=True)
    b = np.cross(a, n)
    return n, b, a


def family_frames(n, b, a, names):
    """Per seed and hand axis: in-plane basis ``u, v`` and height axis ``h`` (``u x v = h``),
    each ``(S * F, 3)``, seed-major."""
    fam = {"curvature": (n, b, a), "binormal": (n, -a, b), "normal": (b, a, n)}
    u, v, h = (np.stack([fam[k][i] for k in names], axis=1).reshape(-1, 3) for i in range(3))
    return u, v, h
