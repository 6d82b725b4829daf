"""From a capture to the grasp candidates a model scores: the robot pipeline up to scoring.

    load -> table (RANSAC) -> objects (DBSCAN) -> one object -> sample 600 grasps -> keep 50

Table-aware by default (``table_aware=True``): the table stays an obstacle for the sampler,
objects keep their points down to ``keep_above`` over it (a knife lying on the table is only
15 mm tall), and the kept candidates cover the object's regions
(:func:`grasp.sampler.coverage.select_covering`). With the camera centre(s) (``viewpoint``),
the hidden side is completed by symmetry and hands stay out of the unseen space beneath the
object (see :func:`grasp.sampler.sample_grasps`). ``table_aware=False`` is the former pipeline
(the object alone, farthest point sampling over poses).

    c = tabletop_candidates(cloud, viewpoint=camera_centre, seed=0)
    c.poses          # (K, 4, 4) kept candidates, input frame (K <= n_kept)
    c.object_cloud   # (M, C) the segmented object
    c.timings        # {"segmentation": s, "sampling": s}
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Candidates", "tabletop_candidates", "tabletop_config", "tabletop_config_json", "TABLETOP", "KEEP_ABOVE", "OBJECT_EPS", "SAMPLER_POINTS"]

KEEP_ABOVE = 0.003  # metres over the table plane: above this, a point is the objects' (depth noise ~1 mm)
OBJECT_EPS = 0.015  # DBSCAN distance between neighbours of one object (a mug's handle seen over its rim)
SAMPLER_POINTS = 4096  # the sampler sees a random subset of the object of this size


#: SamplerConfig changes on a table (bench/bench_real_objects.py): the completed cloud thinned to one
#: point per 3 mm cube (the collision checks' resolution), 8 approach directions per hand axis (the
#: table's families add two axes), seeds up to 1.5 per requested grasp, and first-touch points whose
#: normal lies along the fingers' height left out of the first-touch test (a cup's lip seen from
#: above, across from a level hand at its rim; since 20 December 2026, see the README)
TABLETOP = {"voxel": 0.003, "n_orientations": 8, "max_seed_factor": 1.5, "first_touch_height_cos": 0.7}


def tabletop_config(**changes):
    """The :class:`~grasp.sampler.SamplerConfig` used on a table (:data:`TABLETOP`), ``changes`` applied."""
    from grasp.sampler import SamplerConfig

    return SamplerConfig(**{**TABLETOP, **changes})


def tabletop_config_json(text: str):
    """:func:`tabletop_config` with the changes given as a JSON object (lists become tuples), as the
    benchmarks take them; raises ValueError with one line on bad JSON or an unknown field."""
    import json
    from dataclasses import fields

    from grasp.sampler import SamplerConfig

    try:
        changes = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"sampler config is not JSON: {exc}") from None
    if not isinstance(changes, dict):
        raise ValueError("sampler config must be a JSON object of SamplerConfig fields")
    unknown = sorted(set(changes) - {f.name for f in fields(SamplerConfig)})
    if unknown:
        raise ValueError(f"unknown SamplerConfig field(s): {', '.join(unknown)}")
    try:
        return tabletop_config(**{k: tuple(v) if isinstance(v, list) else v for k, v in changes.items()})
    except TypeError as exc:  # a value of the wrong type, met by a check in SamplerConfig
        raise ValueError(f"bad sampler config: {exc}") from None


@dataclass
class Candidates:
    object_cloud: np.ndarray  # (M, C) the segmented object, input frame
    poses: np.ndarray  # (K, 4, 4) the kept candidates
    sampled: object  # grasp.sampler.GraspSamples: every candidate sampled
    kept: np.ndarray  # (K,) int indices of the kept ones into sampled.poses
    plane: np.ndarray | None  # (4,) the table plane, object side positive; None without one
    info: object  # grasp.scene.SceneInfo
    timings: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    @property
    def up(self) -> np.ndarray:
        """``(3,)`` the up direction of the capture: the table's unit normal on the objects' side, or
        the input's +z where no table was found (what :mod:`grasp.model.support` measures against)."""
        if self.plane is None:
            return np.array([0.0, 0.0, 1.0])
        n = np.asarray(self.plane, float)[:3]
        return n / np.linalg.norm(n)


def tabletop_candidates(cloud: np.ndarray, *, n_candidates: int = 600, n_kept: int = 50, seed: int = 0,
                        voxel: float | None = None, remove_table: bool = True, index: int | None = None, bbox=None,
                        viewpoint=None, table_aware: bool = True, config=None,
                        sampler_points: int = SAMPLER_POINTS) -> Candidates:
    """Segment ``cloud`` ``(N, 3|6)`` (metres) and sample candidates on the chosen object; see the
    module. ``viewpoint``: ``(3,)`` or ``(V, 3)`` camera centre(s) in the cloud's frame, or None.
    Raises :class:`~grasp.errors.GraspError` subclasses on bad input or when nothing is found."""
    from grasp import scene
    from grasp.errors import NoGraspsError
    from grasp.sampler import sample_grasps, select
    from grasp.heap import keep_freed_memory
    from grasp.sampler.coverage import select_covering

    keep_freed_memory()  # the sampler's large temporary arrays reuse freed heap memory (grasp.heap)
    t, warnings = {}, []
    t0 = time.perf_counter()
    keep_above = KEEP_ABOVE if table_aware else None
    eps = OBJECT_EPS if table_aware else 0.01
    obj, info = scene.extract_object(cloud, voxel=voxel, remove_table=remove_table, index=index, bbox=bbox, seed=seed,
                                     eps=eps, keep_above=keep_above)
    plane = None if info.plane is None else np.asarray(info.plane, float)
    if remove_table and plane is None:
        warnings.append("no support plane found: the cloud was used as it is")
    scene.check_object_extent(obj)
    t["segmentation"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    sub = obj[rng.choice(len(obj), size=min(sampler_points, len(obj)), replace=False)]
    if table_aware and plane is not None:
        found = sample_grasps(sub[:, :3], n=n_candidates, seed=seed, table=plane, config=config or tabletop_config(),
                              viewpoint=viewpoint, capture=None if viewpoint is None else cloud)
    else:
        found = sample_grasps(sub[:, :3], n=n_candidates, seed=seed, config=config)
    if len(found.poses) == 0:
        raise NoGraspsError("no stable grasp found on the object (is it larger than the 0.14 m gripper opening?)")
    if len(found.poses) < n_candidates:
        warnings.append(f"the sampler found {len(found.poses)} of {n_candidates} grasps")
    k = min(n_kept, len(found.poses))
    kept = select_covering(found.poses, sub, k, seed=seed) if table_aware else select(found.poses, k, seed=seed)
    t["sampling"] = time.perf_counter() - t0
    return Candidates(object_cloud=obj, poses=found.poses[kept], sampled=found, kept=kept, plane=plane, info=info,
                      timings=t, warnings=warnings)
