"""Point clouds from disk and real captures: reading, checks, down-sampling, table removal, objects.

A cloud is an ``(N, 3)`` (xyz, metres) or ``(N, 6)`` (xyz + rgb in 0..255) float array.

    cloud = load_cloud("scan.ply")                         # (N, 3) or (N, 6) float
    obj, info = extract_object(cloud, voxel=0.003)         # table removed, largest object kept

Every bad input raises a :class:`~grasp.errors.CloudError` (or :class:`CloudFileError`) with a
one-line message. open3d is imported inside the functions that need it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from grasp.errors import CloudError, CloudFileError, GraspError

__all__ = [
    "CLOUD_SUFFIXES",
    "load_cloud",
    "save_cloud",
    "validate_cloud",
    "voxel_downsample",
    "remove_plane",
    "refine_plane",
    "cluster",
    "pick_object",
    "extract_object",
    "SceneInfo",
]

CLOUD_SUFFIXES = (".ply", ".pcd", ".xyz", ".npy")
MIN_POINTS = 50
MAX_OBJECT_EXTENT = 2.0  # metres; anything larger is a scene or the wrong unit


def validate_cloud(
    cloud: np.ndarray,
    min_points: int = MIN_POINTS,
    drop_nonfinite: bool = False,
    what: str = "cloud",
) -> np.ndarray:
    """Check a cloud and return it as a ``(N, 3)`` or ``(N, 6)`` float64 array.

    Raises :class:`CloudError` for a wrong shape, an empty cloud, rows with NaN/inf (unless
    ``drop_nonfinite``, which removes them) or fewer than ``min_points`` points.
    """
    arr = np.asarray(cloud)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise CloudError(f"{what} must be a numeric array, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    if arr.ndim != 2 or arr.shape[1] not in (3, 6):
        raise CloudError(f"{what} must be an (N, 3) or (N, 6) array (xyz [+ rgb]), got shape {arr.shape}")
    if len(arr) == 0:
        raise CloudError(f"{what} is empty")
    bad = ~np.all(np.isfinite(arr), axis=1)
    if bad.any():
        if not drop_nonfinite:
            raise CloudError(
                f"{what} has {int(bad.sum())} of {len(arr)} points with NaN or infinite values "
                "(drop them with drop_nonfinite=True / --drop-nan)"
            )
        arr = arr[~bad]
    if len(arr) < min_points:
        raise CloudError(f"{what} has {len(arr)} points; at least {min_points} are needed")
    return arr


def check_object_extent(cloud: np.ndarray, max_extent: float = MAX_OBJECT_EXTENT) -> float:
    """Return the bounding-box diagonal of ``cloud`` ``(N, >=3)``; raise :class:`CloudError` when it
    is zero (all points equal) or larger than ``max_extent`` metres (not metres, or a whole scene)."""
    ext = float(np.linalg.norm(np.ptp(cloud[:, :3], axis=0)))
    if ext == 0.0:
        raise CloudError("all points of the cloud coincide")
    if ext > max_extent:
        raise CloudError(
            f"the object cloud is {ext:.3g} across; clouds must be in metres and hold one object "
            "(remove the table and pick an object first: --remove-plane / --object / --bbox)"
        )
    return ext


# -- files --------------------------------------------------------------------------------------
def load_cloud(path: str | Path, drop_nonfinite: bool = False, min_points: int = MIN_POINTS) -> np.ndarray:
    """Read ``.ply``, ``.pcd`` (open3d), ``.xyz`` (text ``x y z [r g b]``) or ``.npy`` (``(N, 3)`` or
    ``(N, >=6)``, extra columns dropped). Returns ``(N, 3)`` or ``(N, 6)`` float (rgb 0..255)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in CLOUD_SUFFIXES:
        raise CloudFileError(f"{p}: unknown cloud format {suffix or '(none)'!r}; use one of {', '.join(CLOUD_SUFFIXES)}")
    if not p.is_file():
        raise CloudFileError(f"{p}: no such file")
    try:
        if suffix == ".npy":
            arr = np.load(p, allow_pickle=False)
            if arr.ndim == 2 and arr.shape[1] > 6:
                arr = arr[:, :6]
            elif arr.ndim == 2 and arr.shape[1] in (4, 5):
                arr = arr[:, :3]
        elif suffix == ".xyz":
            arr = np.loadtxt(p, ndmin=2, comments="#")
            if arr.shape[1] not in (3, 6):
                arr = arr[:, :6] if arr.shape[1] > 6 else arr[:, :3]
        else:
            arr = _read_open3d(p)
    except GraspError:
        raise
    except (OSError, ValueError) as exc:
        raise CloudFileError(f"{p}: cannot read cloud ({exc})") from None
    return validate_cloud(arr, min_points=min_points, drop_nonfinite=drop_nonfinite, what=str(p))


def _read_open3d(path: Path) -> np.ndarray:
    import open3d as o3d

    pcd = o3d.io.read_point_cloud(str(path), remove_nan_points=False, remove_infinite_points=False)
    xyz = np.asarray(pcd.points)
    if len(xyz) == 0:
        raise CloudError(f"{path}: no points could be read (empty or not a point cloud)")
    if pcd.has_colors():
        return np.hstack([xyz, np.asarray(pcd.colors) * 255.0])
    return xyz


def save_cloud(path: str | Path, cloud: np.ndarray) -> Path:
    """Write ``cloud`` ``(N, 3)``/``(N, 6)`` in the format given by the suffix (see :func:`load_cloud`)."""
    p = Path(path)
    arr = validate_cloud(cloud, min_points=1)
    suffix = p.suffix.lower()
    if suffix == ".npy":
        np.save(p, arr)
    elif suffix == ".xyz":
        np.savetxt(p, arr, fmt="%.6f")
    elif suffix in (".ply", ".pcd"):
        import open3d as o3d

        pcd = _to_o3d(arr)
        if not o3d.io.write_point_cloud(str(p), pcd):
            raise CloudFileError(f"{p}: cannot write cloud")
    else:
        raise CloudFileError(f"{p}: unknown cloud format {suffix or '(none)'!r}; use one of {', '.join(CLOUD_SUFFIXES)}")
    return p


def _to_o3d(cloud: np.ndarray):
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(cloud[:, :3])))
    if cloud.shape[1] == 6:
        pcd.colors = o3d.utility.Vector3dVector(np.clip(cloud[:, 3:6] / 255.0, 0.0, 1.0))
    return pcd


# -- preprocessing ------------------------------------------------------------------------------
def voxel_downsample(cloud: np.ndarray, voxel: float) -> np.ndarray:
    """Average the points of each ``voxel``-sized cube (metres); returns ``(M, 3)``/``(M, 6)``."""
    if not voxel > 0:
        raise CloudError(f"voxel size must be positive, got {voxel}")
    arr = validate_cloud(cloud, min_points=1)
    down = _to_o3d(arr).voxel_down_sample(float(voxel))
    xyz = np.asarray(down.points)
    return np.hstack([xyz, np.asarray(down.colors) * 255.0]) if arr.shape[1] == 6 else xyz


def remove_plane(
    cloud: np.ndarray,
    distance: float = 0.005,
    iterations: int = 500,
    min_fraction: float = 0.1,
    seed: int = 0,
    min_points: int = MIN_POINTS,
    keep_above: float | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Remove the dominant plane (the support surface) found by RANSAC.

    Returns ``(rest (M, C) float, plane (4,) float or None)`` with ``plane = (a, b, c, d)``,
    ``ax + by + cz + d = 0`` (with ``keep_above``: oriented so that the rest lies on its positive
    side). A plane holding less than ``min_fraction`` of the points is not a support surface and
    is left alone (``plane`` is None). ``distance`` is RANSAC's inlier distance; with
    ``keep_above`` (metres, at most ``distance``) every point more than that above the plane is
    kept, so that objects lying on the table keep their low points (a knife handle is 15 mm
    tall). Raises :class:`CloudError` when fewer than ``min_points`` points are left off the plane
    (everything lies on one plane).
    """
    arr = validate_cloud(cloud, min_points=min_points)
    model, inliers = ransac_plane(arr[:, :3], float(distance), int(iterations), seed=seed)
    if len(inliers) < min_fraction * len(arr):
        return arr, None
    keep = np.ones(len(arr), bool)
    keep[np.asarray(inliers, int)] = False
    if keep_above is not None:
        model = refine_plane(arr[:, :3], np.asarray(model, float), float(distance))
        h = arr[:, :3] @ model[:3] + model[3]
        if keep.any() and np.median(h[keep]) < 0:  # the objects' side is the positive one
            model, h = -model, -h
        keep = h > float(keep_above)
    if keep.sum() < min_points:
        raise CloudError(
            f"{len(arr) - int(keep.sum())} of {len(arr)} points lie on one plane; "
            f"only {int(keep.sum())} are left for an object (at least {min_points} are needed)"
        )
    return arr[keep], np.asarray(model, float)


def ransac_plane(points: np.ndarray, distance: float, iterations: int = 500, seed: int = 0,
                 score_points: int = 8000) -> tuple[np.ndarray, np.ndarray]:
    """The plane through three of ``points`` ``(N, 3)`` that most points lie within ``distance``
    of, over ``iterations`` random triples (scored on a random subset of ``score_points``):
    ``(plane (4,) with a unit normal, inlier ids (K,))``. numpy and one seeded generator, so the
    same cloud and ``seed`` give the same plane on every run (open3d's ``segment_plane`` is
    threaded and draws differently from run to run even with its seed set)."""
    rng = np.random.default_rng(seed)
    n_pts = len(points)
    score = points if n_pts <= score_points else points[rng.choice(n_pts, score_points, replace=False)]
    tri = points[rng.integers(0, n_pts, size=(iterations, 3))]  # (I, 3, 3)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    ok = length > 1e-12  # three distinct, non-collinear points
    if not ok.any():
        return np.array([0.0, 0.0, 1.0, 0.0]), np.zeros(0, np.int64)
    normal = normal[ok] / length[ok, None]
    offset = -np.einsum("ij,ij->i", normal, tri[ok, 0])
    counts = np.zeros(len(normal), np.int64)
    for s in range(0, len(normal), 64):  # (S, 64) distances at a time
        counts[s : s + 64] = (np.abs(score @ normal[s : s + 64].T + offset[s : s + 64]) <= distance).sum(0)
    best = int(np.argmax(counts))
    plane = np.r_[normal[best], offset[best]]
    return plane, np.flatnonzero(np.abs(points @ plane[:3] + plane[3]) <= distance)


def refine_plane(points: np.ndarray, plane: np.ndarray, distance: float, iterations: int = 30) -> np.ndarray:
    """Least-squares refit of ``plane`` ``(4,)`` on the ``points`` ``(N, 3)`` within ``distance`` of
    it, repeated until those points no longer change (at most ``iterations`` times): a better fit
    than RANSAC's three points. Nearby starts usually settle on the same plane, not always (points
    right at ``distance`` may settle in or out): :func:`ransac_plane` is what makes the plane
    reproducible. Returns the unit-normal ``(4,)`` plane, its normal on the side of ``plane``'s."""
    p = np.asarray(plane, float) / np.linalg.norm(plane[:3])
    sign = 1.0
    mask = None
    for _ in range(iterations):
        near = np.abs(points @ p[:3] + p[3]) <= distance
        if near.sum() < 3 or (mask is not None and np.array_equal(near, mask)):
            break
        mask = near
        c = points[near].mean(0)
        n = np.linalg.svd(points[near] - c, full_matrices=False)[2][2]
        n = n if n[np.argmax(np.abs(n))] > 0 else -n  # a sign fixed by the points alone
        sign = 1.0 if n @ p[:3] >= 0 else -1.0
        p = sign * np.r_[n, -n @ c]
    return p


def cluster(cloud: np.ndarray, eps: float = 0.01, min_points: int = 10, min_size: int = MIN_POINTS) -> list[np.ndarray]:
    """Split a cloud into objects with DBSCAN (``eps`` metres between neighbours).

    Returns index arrays ``(M_i,) int`` into ``cloud``, largest first (ties: by lowest index);
    clusters under ``min_size`` points and noise are dropped.
    """
    arr = validate_cloud(cloud, min_points=1)
    labels = np.asarray(_to_o3d(arr).cluster_dbscan(float(eps), int(min_points), print_progress=False))
    groups = [np.flatnonzero(labels == k) for k in range(labels.max() + 1)] if len(labels) else []
    groups = [g for g in groups if len(g) >= min_size]
    groups.sort(key=lambda g: (-len(g), int(g[0])))
    return groups


def pick_object(
    cloud: np.ndarray,
    clusters: Sequence[np.ndarray],
    index: int | None = None,
    bbox: Sequence[float] | None = None,
) -> np.ndarray:
    """Choose one cluster: by ``index`` (0 = largest), by ``bbox`` ``(xmin, ymin, zmin, xmax, ymax,
    zmax)`` (the cluster with most points inside it, cropped to it), or the largest.
    Returns the object's points ``(M, C) float``."""
    if not clusters:
        raise CloudError("no object found in the cloud (DBSCAN found no cluster; try a larger --eps)")
    if index is not None and bbox is not None:
        raise CloudError("pick the object either by index or by bounding box, not both")
    if bbox is not None:
        box = np.asarray(bbox, float)
        if box.shape != (6,) or not np.all(box[:3] < box[3:]):
            raise CloudError(f"bounding box must be xmin,ymin,zmin,xmax,ymax,zmax with min < max, got {list(bbox)}")
        inside = [np.all((cloud[g, :3] >= box[:3]) & (cloud[g, :3] <= box[3:]), axis=1) for g in clusters]
        counts = [int(m.sum()) for m in inside]
        best = int(np.argmax(counts))
        if counts[best] == 0:
            raise CloudError(f"no object has points inside the bounding box {list(bbox)}")
        return cloud[clusters[best][inside[best]]]
    i = 0 if index is None else int(index)
    if not -len(clusters) <= i < len(clusters):
        raise CloudError(f"object index {i} out of range: the cloud has {len(clusters)} object(s)")
    return cloud[clusters[i]]


@dataclass
class SceneInfo:
    """What :func:`extract_object` did: point counts per step, plane model, cluster sizes."""

    n_input: int
    n_after_voxel: int
    plane: list[float] | None = None
    n_after_plane: int | None = None
    cluster_sizes: list[int] = field(default_factory=list)
    n_object: int = 0


def extract_object(
    cloud: np.ndarray,
    voxel: float | None = None,
    remove_table: bool = True,
    plane_distance: float = 0.005,
    eps: float = 0.01,
    index: int | None = None,
    bbox: Sequence[float] | None = None,
    seed: int = 0,
    min_points: int = MIN_POINTS,
    keep_above: float | None = None,
) -> tuple[np.ndarray, SceneInfo]:
    """The whole pipeline for a real capture: optional voxel down-sampling, table removal
    (RANSAC; with ``keep_above`` every point that far above the plane stays, see
    :func:`remove_plane`), DBSCAN split and object choice (see :func:`pick_object`).

    Returns ``(object cloud (M, C) float, SceneInfo)``; the object keeps the input frame.
    """
    arr = validate_cloud(cloud, min_points=min_points)
    info = SceneInfo(n_input=len(arr), n_after_voxel=len(arr))
    if voxel:
        arr = voxel_downsample(arr, voxel)
        info.n_after_voxel = len(arr)
        validate_cloud(arr, min_points=min_points, what=f"cloud after {voxel} m voxel down-sampling")
    if remove_table:
        arr, plane = remove_plane(arr, distance=plane_distance, seed=seed, min_points=min_points, keep_above=keep_above)
        info.plane = None if plane is None else [float(v) for v in plane]
        info.n_after_plane = len(arr)
    groups = cluster(arr, eps=eps, min_size=min_points)
    info.cluster_sizes = [len(g) for g in groups]
    obj = pick_object(arr, groups, index=index, bbox=bbox)
    obj = validate_cloud(obj, min_points=min_points, what="object cloud")
    info.n_object = len(obj)
    return obj, info
