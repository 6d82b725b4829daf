"""Simulated captures of synthetic objects, like the real TaskGrasp scans.

:func:`fused_cloud` ray casts ``n_views`` depth images of an object (open3d
``t.geometry.RaycastingScene``) from an eye-in-hand-like camera above and around it (640x480,
about 58 degrees horizontal field of view, 0.35-0.8 m away), adds depth noise that grows with the
square of the distance, drops grazing-angle returns, misregisters each view slightly, fuses the
views and thins the result on a voxel grid to 5-20k points. Nothing is seen from below the
object (it stands on ``z = 0``), as in the real data. Colours are the part colours with Lambert
shading and sensor noise; every point keeps the part label of the triangle it hit.

    obj = grasp.objects.catalog.make_instance("mug.n.04", seed=0)
    cloud, labels = fused_cloud(obj)           # (N, 6) xyz + rgb 0..255, (N,) part labels
    image = render(obj)                         # (H, W, 3) uint8 picture (for contact sheets)

:func:`tabletop_view` is the capture a robot has instead: the object standing on a table, turned
about z at random, seen by one camera (about 0.55 m away, 40-65 degrees elevation, ~1 mm depth
noise, :func:`cast_on_table`), the table removed as the segmentation would (points within
``keep_above`` of it go with it): one side only, nothing below the object's outline.
"""
from __future__ import annotations

import numpy as np

__all__ = ["fused_cloud", "tabletop_view", "cast_on_table", "camera_poses", "render", "contact_sheet", "VIEW_MODES"]

VIEW_MODES = ("fused", "tabletop")  # the paper's fused multi-view scans; one robot camera over a table

WIDTH, HEIGHT, FOCAL = 640, 480, 575.0  # a depth camera like the Kinect / RealSense at VGA
MIN_POINTS, MAX_POINTS = 5_000, 20_000


def _scene(mesh):
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(np.asarray(mesh.vertices, np.float32)), o3d.core.Tensor(np.asarray(mesh.triangles, np.uint32))
    )
    return scene


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``(3, 3)`` camera-to-world rotation: columns right, down, forward (OpenCV convention)."""
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    if np.linalg.norm(r) < 1e-6:
        r = np.array([1.0, 0.0, 0.0])
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    return np.stack([r, d, f], 1)


def camera_poses(centre, radius: float, n_views: int, rng: np.random.Generator, elevation=(25.0, 65.0)):
    """``n_views`` (eye (3,), rotation (3, 3)) around ``centre``: azimuths evenly spread with jitter,
    elevations alternating low/high within ``elevation`` degrees, distance fitting the object."""
    half_fov = np.arctan(HEIGHT / 2 / FOCAL)
    dist = max(0.35, 1.15 * radius / np.sin(half_fov))
    out = []
    az0 = rng.uniform(0, 2 * np.pi)
    lo, hi = elevation
    for k in range(n_views):
        az = az0 + 2 * np.pi * k / n_views + rng.normal(0, 0.12)
        frac = (k % 2 + rng.uniform(0.1, 0.9)) / 2
        el = np.radians(lo + (hi - lo) * frac)
        d = dist * rng.uniform(1.0, 1.15)
        eye = centre + d * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        target = centre + rng.normal(0, 0.1 * radius, 3)
        out.append((eye, _look_at(eye, target)))
    return out


def _rays(eye, R, lo, hi, focal: float):
    """Rays (world directions, cosine to the optical axis) of the pixels that can see the box
    ``lo``..``hi`` (its projected corners bound the image window)."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    c = (corners - eye) @ R  # corners in the camera frame
    zc = np.maximum(c[:, 2], 1e-3)
    w, h = WIDTH * focal / FOCAL, HEIGHT * focal / FOCAL  # same field of view, finer pixels
    u, v = w / 2 + focal * c[:, 0] / zc, h / 2 + focal * c[:, 1] / zc
    u0, u1 = int(max(0, u.min() - 2)), int(min(w, u.max() + 2))
    v0, v1 = int(max(0, v.min() - 2)), int(min(h, v.max() + 2))
    uu, vv = np.meshgrid(np.arange(u0, u1) + 0.5, np.arange(v0, v1) + 0.5)
    d_cam = np.stack([(uu.ravel() - w / 2) / focal, (vv.ravel() - h / 2) / focal, np.ones(uu.size)], 1)
    d_cam /= np.linalg.norm(d_cam, axis=1, keepdims=True)
    return d_cam @ R.T, d_cam[:, 2]


def _voxel_thin(points: np.ndarray, size: float, rng) -> np.ndarray:
    """Indices keeping one random point per voxel of edge ``size``."""
    order = rng.permutation(len(points))
    q = np.floor((points[order] - points.min(0)) / size).astype(np.int64)
    dims = q.max(0) + 1
    keys = (q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2]
    _, first = np.unique(keys, return_index=True)
    return np.sort(order[first])


def fused_cloud(obj, n_views: int = 6, noise: float = 0.001, seed: int = 0,
                max_points: int = MAX_POINTS, min_points: int = MIN_POINTS):
    """A fused multi-view capture of ``obj`` (a :class:`grasp.objects.catalog.SyntheticObject`).

    Returns ``(cloud (N, 6) float64, labels (N,) int64)``: xyz in metres (the object's frame, not
    mean-centred) and rgb in 0..255; ``labels`` index ``obj.part_names``. ``noise`` is the depth
    noise (metres, standard deviation at 0.5 m; it grows with the squared distance) and sets the
    view misregistration (a quarter of it). ``min_points <= N <= max_points`` unless the object
    is too small to be seen that often. Deterministic for ``seed``.
    """
    if n_views < 1:
        raise ValueError(f"n_views must be positive, got {n_views}")
    import open3d as o3d

    rng = np.random.default_rng(seed)
    mesh = obj.mesh
    v = np.asarray(mesh.vertices)
    lo, hi = v.min(0), v.max(0)
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo) / 2)
    scene = _scene(mesh)
    tri_n = np.asarray(mesh.triangle_normals)
    colours = np.asarray(obj.colours, float)
    labels_t = np.asarray(obj.triangle_labels)
    poses = camera_poses(centre, radius, n_views, rng)
    focal = FOCAL
    for _attempt in range(4):
        pts, cols, labs = [], [], []
        for eye, R in poses:
            dirs, cos_axis = _rays(eye, R, lo, hi, focal)
            rays = np.concatenate([np.broadcast_to(eye, dirs.shape), dirs], 1).astype(np.float32)
            hit = scene.cast_rays(o3d.core.Tensor(rays))
            t = hit["t_hit"].numpy()
            ok = np.isfinite(t)
            prim = hit["primitive_ids"].numpy()[ok].astype(np.int64)
            d, t = dirs[ok], t[ok].astype(float)
            n = tri_n[prim]
            cos_in = np.abs(np.einsum("ij,ij->i", n, d))
            keep = cos_in > 0.12 + 0.05 * rng.random(len(cos_in))  # grazing returns are lost
            d, t, prim, cos_in = d[keep], t[keep], prim[keep], cos_in[keep]
            depth = t * cos_axis[ok][keep]
            sigma = noise * (depth / 0.5) ** 2
            t = t + rng.normal(0, 1, len(t)) * sigma / np.maximum(cos_axis[ok][keep], 0.5)
            p = eye + d * t[:, None]
            # small per-view registration error
            ang = rng.normal(0, noise * 0.25 / max(radius, 0.05), 3)
            K = np.array([[0, -ang[2], ang[1]], [ang[2], 0, -ang[0]], [-ang[1], ang[0], 0]])
            p = (p - centre) @ (np.eye(3) + K).T + centre + rng.normal(0, noise * 0.25, 3)
            lab = labels_t[prim]
            shade = 0.55 + 0.45 * cos_in
            c = colours[lab] * shade[:, None] + rng.normal(0, 5.0, (len(lab), 3))
            pts.append(p)
            cols.append(np.clip(c, 0, 255))
            labs.append(lab)
        p, c, lab = np.concatenate(pts), np.concatenate(cols), np.concatenate(labs)
        if len(p) >= 1.3 * min_points or _attempt == 3:
            break
        focal *= 1.6  # too few returns: a closer look (finer sampling of the surface)
    # thin on a voxel grid until at most max_points remain (one point per voxel)
    size = 0.0015
    idx = _voxel_thin(p, size, rng)
    for _ in range(8):  # surface samples scale as 1 / size**2
        if len(idx) <= max_points:
            break
        size *= max(1.03, np.sqrt(len(idx) / (0.85 * max_points)))
        idx = _voxel_thin(p, size, rng)
    while len(idx) < min_points and size > 0.0004 and len(p) >= min_points:  # small object: finer grid
        size /= 1.25
        idx = _voxel_thin(p, size, rng)
    if len(idx) > max_points:
        idx = np.sort(rng.choice(idx, size=max_points, replace=False))
    if len(idx) < min_points:  # thinned too far: keep a random subset of the raw points instead
        idx = np.sort(rng.choice(len(p), size=min(len(p), min_points), replace=False))
    cloud = np.concatenate([p[idx], c[idx]], 1)
    return cloud, lab[idx].astype(np.int64)


def render(obj, size: int = 220, azimuth: float = -55.0, elevation: float = 30.0, background=(255, 255, 255)) -> np.ndarray:
    """A shaded ``(size, size, 3) uint8`` picture of ``obj`` (part colours, one directional light)."""
    import open3d as o3d

    v = np.asarray(obj.mesh.vertices)
    lo, hi = v.min(0), v.max(0)
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo) / 2)
    az, el = np.radians(azimuth), np.radians(elevation)
    eye = centre + 3 * radius * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    R = _look_at(eye, centre)
    f = size / 2 / np.tan(np.arcsin(1 / 3) * 1.05)
    u, w = np.meshgrid(np.arange(size) + 0.5, np.arange(size) + 0.5)
    d = np.stack([(u.ravel() - size / 2) / f, (w.ravel() - size / 2) / f, np.ones(u.size)], 1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d @ R.T
    rays = np.concatenate([np.broadcast_to(eye, d.shape), d], 1).astype(np.float32)
    hit = _scene(obj.mesh).cast_rays(o3d.core.Tensor(rays))
    t = hit["t_hit"].numpy()
    ok = np.isfinite(t)
    prim = hit["primitive_ids"].numpy()[ok].astype(np.int64)
    n = np.asarray(obj.mesh.triangle_normals)[prim]
    light = np.array([0.3, -0.5, 0.8])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.45 * np.abs(n @ light) + 0.2 * np.abs(np.einsum("ij,ij->i", n, d[ok]))
    img = np.tile(np.asarray(background, float), (size * size, 1))
    img[ok] = np.asarray(obj.colours, float)[np.asarray(obj.triangle_labels)[prim]] * np.clip(shade, 0, 1.1)[:, None]
    return np.clip(img, 0, 255).astype(np.uint8).reshape(size, size, 3)


def contact_sheet(path, synsets=None, seeds=(0,), size: int = 200, cols: int = 10) -> str:
    """Write a PNG grid of :func:`render` pictures (one per synset and seed), grouped by family."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from grasp.objects.catalog import CATALOG, FAMILIES, make_instance

    names = list(synsets) if synsets is not None else sorted(CATALOG, key=lambda s: (FAMILIES.index(CATALOG[s].family), s))
    items = [(s, k) for s in names for k in seeds]
    rows = int(np.ceil(len(items) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(cols * 1.9, rows * 2.05))
    for ax in np.atleast_1d(axes).ravel():
        ax.axis("off")
    for ax, (s, k) in zip(np.atleast_1d(axes).ravel(), items):
        obj = make_instance(s, k)
        ax.imshow(render(obj, size=size))
        ax.set_title(f"{s} #{k}\n{obj.family}", fontsize=6.5)
    fig.tight_layout(pad=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def tabletop_scene(obj, seed: int = 0, table_half: float = 0.3, table_points: int = 6000):
    """A capture of ``obj`` standing on a table, turned about z and moved at random.

    Returns ``(cloud (N, 6) float, pose (4, 4) float)``: the fused object views plus a noisy
    table plane, and the rigid transform applied to the object (object frame -> scene).
    """
    rng = np.random.default_rng(seed)
    cloud, _ = fused_cloud(obj, seed=seed)
    a = rng.uniform(0, 2 * np.pi)
    pose = np.eye(4)
    pose[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    pose[:3, 3] = [rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 0.0]
    xyz = cloud[:, :3] @ pose[:3, :3].T + pose[:3, 3]
    table = np.c_[rng.uniform(-table_half, table_half, (table_points, 2)), rng.normal(0, 0.0008, table_points)]
    table[:, :2] += pose[:2, 3]
    rgb = np.concatenate([cloud[:, 3:], np.full((table_points, 3), 120.0)])
    return np.c_[np.concatenate([xyz, table]), rgb], pose


def cast_on_table(verts: np.ndarray, tris: np.ndarray, tri_normals: np.ndarray, rng: np.random.Generator,
                  n_views: int = 1, distance: float = 0.55, elevation=(40.0, 65.0), noise: float = 0.001,
                  second_view_azimuth=(60.0, 120.0)):
    """Ray cast ``n_views`` (1 or 2) VGA depth images of a mesh (``verts (V, 3)``, ``tris (T, 3)``,
    outward ``tri_normals (T, 3)``, standing on the table ``z = 0``) and the table.

    The camera stands ``distance`` (+-10 %) from the mesh's centre at an elevation drawn in
    ``elevation`` degrees and a random azimuth (a second one ``second_view_azimuth`` degrees
    around), aimed at the centre with a small error. Depth noise is Gaussian along the ray
    (``noise`` metres at 0.55 m, growing with the squared distance); grazing returns are lost.
    Returns ``(points (N, 3) float, triangle (N,) int (-1: the table), eyes (V, 3) float)``."""
    import open3d as o3d

    if n_views not in (1, 2):
        raise ValueError(f"n_views must be 1 or 2, got {n_views}")
    if not (0 < elevation[0] <= elevation[1] < 90):
        raise ValueError(f"elevation must be a range within (0, 90) degrees, got {elevation}")
    lo, hi = verts.min(0), verts.max(0)
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo) / 2)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(verts.astype(np.float32)), o3d.core.Tensor(tris.astype(np.uint32)))
    s = 2.0  # the table: a 4 m square at z = 0
    table_v = np.array([[-s, -s, 0.0], [s, -s, 0.0], [s, s, 0.0], [-s, s, 0.0]], np.float32)
    scene.add_triangles(o3d.core.Tensor(table_v), o3d.core.Tensor(np.array([[0, 1, 2], [0, 2, 3]], np.uint32)))
    u, v = np.meshgrid(np.arange(WIDTH) + 0.5, np.arange(HEIGHT) + 0.5)
    d_cam = np.stack([(u.ravel() - WIDTH / 2) / FOCAL, (v.ravel() - HEIGHT / 2) / FOCAL, np.ones(u.size)], 1)
    d_cam /= np.linalg.norm(d_cam, axis=1, keepdims=True)
    az0 = rng.uniform(0, 2 * np.pi)
    pts, tri, eyes = [], [], []
    for k in range(n_views):
        az = az0 if k == 0 else az0 + np.radians(rng.uniform(*second_view_azimuth)) * rng.choice([-1, 1])
        el = np.radians(rng.uniform(*elevation))
        eye = centre + distance * rng.uniform(0.9, 1.1) * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        R = _look_at(eye, centre + rng.normal(0, 0.15 * radius, 3))
        dirs = d_cam @ R.T
        hit = scene.cast_rays(o3d.core.Tensor(np.concatenate([np.broadcast_to(eye, dirs.shape), dirs], 1).astype(np.float32)))
        t = hit["t_hit"].numpy().astype(float)
        ok = np.isfinite(t)
        t, dirs_k, cos_axis = t[ok], dirs[ok], d_cam[ok, 2]
        on_obj = hit["geometry_ids"].numpy()[ok] == 0
        prim = np.where(on_obj, hit["primitive_ids"].numpy()[ok].astype(np.int64), -1)
        n = np.where(on_obj[:, None], tri_normals[np.maximum(prim, 0)], [0.0, 0.0, 1.0])
        cos_in = np.abs(np.einsum("ij,ij->i", n, dirs_k))
        keep = cos_in > 0.12 + 0.05 * rng.random(len(cos_in))  # grazing returns are lost
        t, prim, dirs_k, cos_axis = t[keep], prim[keep], dirs_k[keep], cos_axis[keep]
        t = t + rng.normal(0, 1, len(t)) * noise * (t * cos_axis / 0.55) ** 2 / cos_axis
        pts.append(eye + dirs_k * t[:, None])
        tri.append(prim)
        eyes.append(eye)
    return np.concatenate(pts), np.concatenate(tri), np.array(eyes)


def tabletop_view(obj, seed: int = 0, n_views: int = 1, keep_above: float = 0.003, noise: float = 0.001,
                  max_points: int = MAX_POINTS, min_points: int = 500):
    """A robot's capture of ``obj`` (a :class:`grasp.objects.catalog.SyntheticObject`, standing on
    ``z = 0``): one camera at a random azimuth (:func:`cast_on_table`), the table and the points
    within ``keep_above`` of it removed.

    Returns ``(cloud (N, 6) float64, labels (N,) int64, eyes (V, 3) float)`` like :func:`fused_cloud`
    (xyz in the object's frame, rgb 0..255 with Lambert shading, part labels), plus the camera
    centres in that frame. Thinned on a voxel grid to at most ``max_points``. Deterministic for
    ``seed``."""
    rng = np.random.default_rng(seed)
    mesh = obj.mesh
    verts = np.asarray(mesh.vertices).copy()
    shift = verts[:, 2].min()  # the object's lowest point on the table
    verts[:, 2] -= shift
    normals = np.asarray(mesh.triangle_normals)
    p, tri, eyes = cast_on_table(verts, np.asarray(mesh.triangles), normals, rng, n_views=n_views, noise=noise)
    keep = (tri >= 0) & (p[:, 2] > keep_above)
    if keep.sum() < min_points:
        raise ValueError(f"only {int(keep.sum())} points of the object are seen from the camera")
    p, tri = p[keep], tri[keep]
    idx = _voxel_thin(p, 0.0015, rng)
    size = 0.0015
    for _ in range(8):
        if len(idx) <= max_points:
            break
        size *= max(1.03, np.sqrt(len(idx) / (0.85 * max_points)))
        idx = _voxel_thin(p, size, rng)
    p, tri = p[idx], tri[idx]
    lab = np.asarray(obj.triangle_labels)[tri]
    eye_dir = eyes[0] - p
    cos_in = np.abs(np.einsum("ij,ij->i", normals[tri], eye_dir / np.linalg.norm(eye_dir, axis=1, keepdims=True)))
    col = np.asarray(obj.colours, float)[lab] * (0.55 + 0.45 * cos_in)[:, None] + rng.normal(0, 5.0, (len(lab), 3))
    up = np.array([0.0, 0.0, shift])  # back to the object's frame
    return np.concatenate([p + up, np.clip(col, 0, 255)], 1), lab.astype(np.int64), eyes + up
