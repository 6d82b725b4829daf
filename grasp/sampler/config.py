"""Tuning and result types of the grasp sampler: :class:`SamplerConfig`, :class:`GraspSamples`,
the timing ``STAGES`` and the ``HAND_AXES`` a hand can be built around."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasp.sampler.table import TABLE_AXES

__all__ = ["STAGES", "HAND_AXES", "SamplerConfig", "GraspSamples"]


#: Stages of :attr:`GraspSamples.timings`: normal estimation (and edge detection), seed
#: scheduling and local frames, collision-free placement, antipodal tests, and the rest
#: (per-seed selection, jaw alignment, pose assembly).
STAGES = ("normals", "frames", "collision", "antipodal", "poses")
HAND_AXES = ("curvature", "binormal", "normal")


@dataclass(frozen=True)
class SamplerConfig:
    """Tuning of :func:`sample_grasps` (lengths in metres, angles in degrees)."""

    n_orientations: int = 12  # approach directions about each hand axis (full circle)
    hand_axes: tuple[str, ...] = ("curvature", "binormal")  # height axes tried (see HAND_AXES)
    offset_step: float = 0.006  # step of the lateral finger placements
    normal_neighbours: int = 20  # k of the k-NN normal estimation (local frames)
    contact_neighbours: int = 8  # k of the normals used in the antipodal test (0: the same; unused when refined)
    refine_normals: bool = True  # re-fit normals on each point's own surface layer (thin walls)
    refine_neighbours: int = 12
    layer_tolerance: float = 0.0015  # neighbours this far from the tangent plane are another layer
    frame_radius: float = 0.015  # neighbourhood of the local frame
    frame_neighbours: int = 32
    friction_deg: float = 15.0  # half angle of the friction cone (the mesh check uses 20)
    contact_band: float = 0.003  # points this close to a jaw's extreme are its contact patch
    first_touch: float = 0.0015  # points this close to a jaw's extreme touch it first
    first_touch_fraction: float = 0.5  # of the first-touch points: trusted and inside their cone
    first_touch_deg: float = 20.0  # cone of the first-touch points (the mesh check's friction cone)
    first_touch_height_cos: float = 1.0  # first-touch points with |normal . height axis| above this are left out (1: none)
    min_contacts: int = 3  # trusted contacts inside the friction cone, per jaw
    min_support: int = 10  # points between the jaws
    margin: float = 0.002  # the hand (and its closing region) is grown by this in the checks
    # the palm face and the fingers' height (z) are grown more: a random cloud leaves gaps of a few
    # millimetres between its points, which the wide palm face and the finger edges find (rims,
    # the wall-bottom corner of a pan); also makes the antipodal test see the surface just beyond
    # the jaws' edges (a tilted wall there is the first touch on the real object)
    palm_margin: float = 0.004  # (the larger of this and margin is used)
    height_margin: float = 0.003  # (likewise)
    bin_size: float = 0.002  # resolution of the lateral placement search
    corridor: float = 0.25  # points farther than this from the seed are ignored
    max_seed_factor: float = 3.0  # at most this many seeds per requested grasp
    spread_fraction: float = 0.25  # seeds spread by farthest point sampling, per requested grasp
    max_per_seed: int = 4  # grasps kept per seed (0: all that pass)
    batch_seeds: int = 48  # largest batch of seeds per vectorised step
    edge_agreement: float = 0.0  # neighbour normals must agree this much to be trusted (0: off)
    min_cone_fraction: float = 0.0  # of each jaw's trusted band points inside the cone
    align_jaws: bool = True  # turn the closing axis onto the contact normals before the final test
    shallow_tips: tuple[float, ...] = (0.015, 0.03)  # also test hands with the tips this far past the seed
    # with a support plane (sample_grasps(..., table=plane)): the hand's lowest corner stays this
    # far above it (at least the table-removal distance: the object's points below it are gone),
    # also when retreated table_retreat back along the approach; the table families are tried too
    table_clearance: float = 0.004
    table_retreat: float = 0.05
    table_hand_axes: tuple[str, ...] = ("vertical", "horizontal")  # see grasp.sampler.table
    # with a table: hands that the points of every screen_stride-th cloud point (and the seeds) already
    # block are dropped before the full collision search (exact: a subset's nearest points are never
    # nearer; only speed; 1: off)
    screen_stride: int = 8
    unseen_occupied: bool = True  # with a viewpoint: hands must stay in the space the camera(s) saw free
    mirror_visibility: bool = True  # ... or whose mirror image they saw free (the completion's planes)
    second_mirror: bool = True  # with a viewpoint: a second symmetry plane across the line of sight (bowls, cups)
    second_mirror_visibility: bool = True  # ... which also frees the unseen space (mirror_visibility)
    # ... and, with two planes and a round footprint (a bowl, a cup standing), so do turns by
    # multiples of 360 / turn_visibility degrees about their common axis, over the footprint (0: none;
    # see Visibility.set_mirror)
    turn_visibility: int = 12
    # with a viewpoint and the whole capture: where no second mirror plane passes, the planes are judged
    # again with the table seen only along rays that returned something (a wall at a grazing angle
    # returns nothing and shows no table behind it)
    lost_returns: bool = True
    # with a table, when fewer than widen_below grasps are found (a bowl's slanted walls, thin
    # parts): one more pass with widen_orientations times the orientations (between the first
    # ones), the widen_tips shallow depths too, and widen_seed_factor seeds per requested grasp on
    # the parts farther than widen_crowd from every grasp found (0: no widening)
    widen_below: int = 100
    widen_orientations: int = 2
    widen_tips: tuple[float, ...] = (0.008, 0.015, 0.022, 0.03, 0.04)
    widen_seed_factor: float = 0.75
    widen_crowd: float = 0.02
    voxel: float = 0.0  # with a table: thin the (completed) cloud to one point per cube of this edge (0: off)
    support_skirt: float = 0.01  # ... and skirts this deep under higher outlines (0: none)
    # ... whose points are contacts only for hands whose fingers' height spans the skirt's outline (the
    # widest part seen from above): under a cup's rolled lip the real wall lies millimetres inward, and
    # fingers held below the lip press on its underside (False: always contacts, as walls; the last,
    # unmirrored pass takes them as contacts too)
    skirt_span: bool = True
    support_walls: float = 0.025  # with a table: walls under outlines at most this high (0: none; completion.support_walls)
    # with a table, after the passes above: up to edge_grasps more grasps (or up to widen_below // 4
    # in all, where the passes above found fewer) seeded on the parts farther than widen_crowd from
    # every grasp's seed, on the cloud with a band edge_band deep under the outline of low plates and
    # shells (their edges' thickness, unseen from above: a spatula's head, scissors' blades); last and
    # capped, as on bevelled or rounded edges (a knife's blade, a spoon's bowl) most such grasps fail
    # (0: no edge pass)
    edge_grasps: int = 10
    edge_band: float = 0.004

    def __post_init__(self) -> None:
        if self.n_orientations < 1 or self.min_contacts < 1 or self.min_support < 1:
            raise ValueError("n_orientations, min_contacts and min_support must be positive")
        if not 0 < self.friction_deg < 90:
            raise ValueError(f"friction_deg must be in (0, 90), got {self.friction_deg}")
        if not self.hand_axes or any(a not in HAND_AXES for a in self.hand_axes):
            raise ValueError(f"hand_axes must be a non-empty subset of {HAND_AXES}, got {self.hand_axes!r}")
        if min(self.margin, self.palm_margin, self.height_margin) < 0:
            raise ValueError("margin, palm_margin and height_margin must be non-negative")
        if any(a not in TABLE_AXES for a in self.table_hand_axes):
            raise ValueError(f"table_hand_axes must be a subset of {TABLE_AXES}, got {self.table_hand_axes!r}")
        if self.table_clearance < 0 or self.table_retreat < 0:
            raise ValueError("table_clearance and table_retreat must be non-negative")
        if self.screen_stride < 1:
            raise ValueError(f"screen_stride must be a positive number of points, got {self.screen_stride}")
        if self.turn_visibility < 0:
            raise ValueError("turn_visibility must be a non-negative number of turns")
        if self.edge_grasps < 0 or self.edge_band < 0:
            raise ValueError("edge_grasps and edge_band must be non-negative")
        if self.batch_seeds < 1 or self.max_per_seed < 0 or self.max_seed_factor <= 0:
            raise ValueError("batch_seeds must be positive, max_per_seed and max_seed_factor non-negative")


@dataclass
class GraspSamples:
    """Result of :func:`sample_grasps`; unpacks as ``poses, quality = result``.

    poses:   ``(K, 4, 4) float`` grasp poses in the cloud's frame (K <= n).
    quality: ``(K,) float`` in [0, 1], alignment of the contact normals with the closing axis.
    seeds:   ``(K,) int`` index of the cloud point each grasp was grown from.
    timings: seconds per stage (``STAGES``) plus ``"total"`` (wall clock of the whole call).
    n_seeds: seed points tried; ``n_hypotheses``: hands evaluated (first tests and re-tests).
    completed: ``(M, 3) float`` points the symmetry completion added (with a viewpoint), else None.
    from_edges: ``(K,) bool`` the grasps of the last pass, on the unseen edges of low plates
    (``SamplerConfig.edge_grasps``): less sure than the others (bevelled and rounded edges often
    fail), so a planner may rank them last; None where not recorded.
    """

    poses: np.ndarray
    quality: np.ndarray
    seeds: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    n_seeds: int = 0
    n_hypotheses: int = 0
    completed: np.ndarray | None = None  # (M, 3) points added by symmetry completion (viewpoint given)
    from_edges: np.ndarray | None = None  # (K,) bool: grasps of the edge pass

    def __iter__(self):
        return iter((self.poses, self.quality))

    def __len__(self) -> int:
        return len(self.poses)
