"""Whether any good grasp exists on each part of a real object resting on the table: a dense search
over the true mesh (offline, no cloud), the ceiling of part coverage in
``bench/bench_real_objects.py``.

"Good on a part" is what the bench counts (:class:`~grasp.realobjects.checks.SceneChecker`):
collision-free against the full mesh and the table (also retreated along the approach),
antipodal on the mesh's first-touch points, and most of the surface between the fingers on the
part. The search:

1. contact points spread over the part (the checker's dense surface samples, farthest first in
   position and ``normal_weight`` times the normal: a plate's rare edge normals are tried too);
2. from each, rays into the solid along the inward normal give the opposite jaw's contact: the
   first exit (a wall, a blade, a handle) and the exit after the next solid (across a gap: a mug's
   body); pairs wider than the opening, or whose normals are not both inside the friction cone
   of the closing axis (from one contact normal to the other), are dropped;
3. hands closing along that axis, centred between the contacts, ``n_angles`` approach directions
   all around it, the contacts at several depths between the palm face and the finger tips and
   several heights across the fingers;
4. cheap filters that never drop a grasp the checker accepts: the hand above the table (the
   checker's own test) and free of a subset of the surface samples; then the checker itself on
   a random ``budget`` of what is left, in chunks, stopping at the first good grasp on the part.

A part with no good grasp found is *unreachable by this search* (a lower bound on what a sampler
could reach: the search is dense, not exhaustive). An object's captures differ only by a turn
about the table's normal and a shift along it (one resting pose), which change none of the
checks: one search per object serves all its captures.

    reach = part_reachability(checker, capture.object_pose)   # [PartReach] in part order
    [r.reachable for r in reach]
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp.geometry import invert_poses
from grasp.sampler.seeds import farthest_point_order

__all__ = ["PartReach", "part_reachability", "contact_pairs", "hands_about", "same_resting"]

#: local x of the point between the contacts (hand frame: the palm face at -0.03, the tips at +0.03)
DEPTHS = (0.0295, 0.029, 0.028, 0.026, 0.023, 0.018, 0.01, 0.0, -0.012, -0.024)  # fine at the tips: thin parts on the table
#: local z of that point (the fingers are 0.02 high)
HEIGHTS = (0.0, -0.006, 0.006)


@dataclass
class PartReach:
    """The search on one part: ``reachable``; ``witness`` ``(4, 4)`` a good grasp on it (scene
    frame) or None; ``candidates`` hands generated, ``filtered`` left after the cheap filters,
    ``checked`` checked with the full checker (the filters run in blocks, in a random order, until a
    good grasp is found or ``budget`` are checked: ``filtered`` counts the blocks filtered)."""

    part: str
    reachable: bool
    witness: np.ndarray | None
    candidates: int
    filtered: int
    checked: int


def contact_pairs(scene, points: np.ndarray, normals: np.ndarray, opening: float, cos_mu: float, layers: int = 2):
    """Jaw contact pairs from contact ``points`` ``(K, 3)`` with outward ``normals`` ``(K, 3)``
    on a mesh (open3d ``RaycastingScene`` of all its triangles): rays into the solid find the
    exit of the first ``layers`` solids crossed. Returns ``(c (P, 3), c_opposite (P, 3), closing
    axis (P, 3))``: the axis from the opposite contact to the first, both contacts' normals inside
    the friction cone of it (``cos_mu``), at most ``opening`` apart."""
    import open3d as o3d

    cs, ops, ys = [], [], []
    origin = points - 1e-5 * normals
    direction = -normals
    travelled = np.zeros(len(points))
    alive = np.ones(len(points), bool)
    for layer in range(2 * layers - 1):  # exits at hits 0, 2, ...; hit 1 enters the next solid
        rays = np.concatenate([origin, direction], 1).astype(np.float32)
        hit = scene.cast_rays(o3d.core.Tensor(rays))
        t = hit["t_hit"].numpy().astype(float)
        n_hit = hit["primitive_normals"].numpy().astype(float)
        alive &= np.isfinite(t)
        travelled = travelled + np.where(alive, t, 0.0)
        alive &= travelled <= opening
        if layer % 2 == 0:
            ok = alive.copy()
            y = normals - n_hit
            y /= np.maximum(np.linalg.norm(y, axis=1, keepdims=True), 1e-12)
            ok &= (np.sum(normals * y, 1) >= cos_mu) & (np.sum(-n_hit * y, 1) >= cos_mu)
            cs.append(points[ok]), ops.append((points - travelled[:, None] * normals)[ok]), ys.append(y[ok])
        origin = origin + np.where(alive, t, 0.0)[:, None] * direction + 1e-5 * direction
    return np.concatenate(cs), np.concatenate(ops), np.concatenate(ys)


def hands_about(c: np.ndarray, c_opp: np.ndarray, y: np.ndarray, n_angles: int, depths=DEPTHS, heights=HEIGHTS) -> np.ndarray:
    """``(P * n_angles * D * Z, 4, 4)`` hand poses closing along ``y`` ``(P, 3)`` between contacts
    ``c`` and ``c_opp``: approach directions every ``360 / n_angles`` degrees about the axis, the
    point between the contacts at local x ``depths`` and local z ``heights`` (contact-major)."""
    e1 = np.cross(y, np.eye(3)[np.argmin(np.abs(y), axis=1)])
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(y, e1)
    a = 2 * np.pi * np.arange(n_angles) / n_angles
    x = np.cos(a)[None, :, None] * e1[:, None] + np.sin(a)[None, :, None] * e2[:, None]  # (P, A, 3)
    yy = np.broadcast_to(y[:, None], x.shape)
    z = np.cross(x, yy)
    mid = 0.5 * (c + c_opp)[:, None, None, None]  # (P, 1, 1, 1, 3)
    d = np.asarray(depths, float)[None, None, :, None, None]
    h = np.asarray(heights, float)[None, None, None, :, None]
    origin = mid - d * x[:, :, None, None] - h * z[:, :, None, None]  # (P, A, D, Z, 3)
    shape = origin.shape[:-1]
    poses = np.zeros(shape + (4, 4))
    poses[..., :3, 0] = x[:, :, None, None]
    poses[..., :3, 1] = yy[:, :, None, None]
    poses[..., :3, 2] = z[:, :, None, None]
    poses[..., :3, 3] = origin
    poses[..., 3, 3] = 1.0
    return poses.reshape(-1, 4, 4)


def _above_table(poses: np.ndarray, hand, retreat: float) -> np.ndarray:
    """``(K,) bool``: every corner of the fingers and the palm of ``poses`` (scene frame) at
    ``z >= 0``, also retreated ``retreat`` back along the approach (the checker's table test,
    from each box's lowest corner: a linear function is lowest at a corner of a box; a 1e-9 m
    tolerance keeps it from dropping what the checker accepts)."""
    r = poses[:, 2, :3]  # the rows of z = r . local + t_z
    low = np.full(len(poses), np.inf)
    for b in hand.boxes():
        lo, hi = np.asarray(b.lo, float), np.asarray(b.hi, float)
        low = np.minimum(low, np.minimum(r * lo, r * hi).sum(1))
    z = poses[:, 2, 3] + low
    return (z >= -1e-9) & (z - retreat * poses[:, 2, 0] >= -1e-9)


def _free_of(points: np.ndarray, poses: np.ndarray, hand, chunk: int = 512) -> np.ndarray:
    """``(K,) bool``: no point of ``points`` ``(N, 3)`` inside a finger or the palm of ``poses``
    (the checker's collision test on fewer points: never False where the checker finds it free)."""
    out = np.ones(len(poses), bool)
    o, w, hh = hand.half_opening, hand.outer_half_width, hand.hand_height / 2
    pts = np.asarray(points, float)
    for s in range(0, len(poses), chunk):
        P = poses[s : s + chunk]
        loc = np.matmul(pts[None] - P[:, None, :3, 3], P[:, :3, :3])  # (k, N, 3) hand frame
        x, ay = loc[..., 0], np.abs(loc[..., 1])
        hit = (np.abs(loc[..., 2]) <= hh) & (ay <= w) & (x >= hand.back_x) & (x <= hand.tip_x)
        hit &= (x < hand.palm_x) | (ay >= o)  # the palm, or a finger
        out[s : s + chunk] = ~hit.any(1)
    return out


def part_reachability(checker, object_pose: np.ndarray, n_points: int = 1000, n_angles: int = 36, budget: int = 3000,
                      n_filter_points: int = 8000, normal_weight: float = 0.03, seed: int = 0, chunk: int = 64) -> list[PartReach]:
    """The search (see the module) on every part of ``checker.obj`` placed by ``object_pose``
    ``(4, 4)`` (mesh -> scene, the table ``z = 0``); ``n_points`` contacts per part, ``budget``
    full checks at most per part, ``n_filter_points`` surface samples in the cheap collision filter. Returns one :class:`PartReach` per part, in part order."""
    import open3d as o3d

    obj, mesh, hand = checker.obj, checker.mesh, checker.hand
    rng = np.random.default_rng(seed)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(obj.mesh.vertices, np.float32)),
                        o3d.core.Tensor(np.asarray(obj.mesh.triangles, np.uint32)))
    T = np.asarray(object_pose, float)
    surf = mesh.points[rng.choice(len(mesh.points), min(n_filter_points, len(mesh.points)), replace=False)]
    out = []
    for k, name in enumerate(obj.part_names):
        on = np.flatnonzero(mesh.point_labels == k)
        if len(on) == 0:
            out.append(PartReach(name, False, None, 0, 0, 0))
            continue
        pool = on if len(on) <= 20000 else rng.choice(on, 20000, replace=False)
        # farthest first in position and normal: the rare directions (a plate's edge) get contacts too
        feats = np.concatenate([mesh.points[pool], normal_weight * mesh.normals[pool]], 1)  # (P, 6)
        pick = pool[farthest_point_order(feats, n_points, start=int(rng.integers(len(feats))))]
        c, c_opp, y = contact_pairs(scene, mesh.points[pick], mesh.normals[pick], hand.opening, mesh.cos_mu)
        local = hands_about(c, c_opp, y, n_angles)  # mesh frame
        n_cand = len(local)
        scene_poses = T[None] @ local if n_cand else local
        above = np.flatnonzero(_above_table(scene_poses, hand, checker.retreat))
        witness, checked, n_free = None, 0, 0
        for block in np.array_split(rng.permutation(above), max(1, int(np.ceil(len(above) / 512)))):
            free = block[_free_of(surf, local[block], hand)] if len(block) else block
            n_free += len(free)
            for s in range(0, len(free), chunk):  # in a random order: the first good grasp on the part ends it
                if checked >= budget:
                    break
                P = scene_poses[free[s : min(s + chunk, s + budget - checked)]]
                res = checker.check(P, T)
                checked += len(P)
                hit = np.flatnonzero(res.good & (res.held_part == k))
                if len(hit):
                    witness = P[hit[0]]
                    break
            if witness is not None or checked >= budget:
                break
        out.append(PartReach(name, witness is not None, witness, int(n_cand), int(n_free), checked))
    return out


def same_resting(pose_a: np.ndarray, pose_b: np.ndarray, tol: float = 1e-6) -> bool:
    """Whether two object poses (mesh -> scene, ``(4, 4)``) differ only by a turn about the table
    normal (z) and a shift along the table (the checks above cannot tell them apart)."""
    d = np.asarray(pose_b, float) @ invert_poses(np.asarray(pose_a, float))
    return bool(abs(d[2, 2] - 1.0) < tol and abs(d[2, 3]) < tol)
