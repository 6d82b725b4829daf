"""Antipodal 6-DOF grasp sampling on object point clouds (GPD / agile_grasp style), vectorised.

Seeds are surface points, the first ones spread out by farthest point sampling, the later ones
drawn preferably next to seeds that gave grasps, the least crowded by successful seeds first
(adaptive: a pan's wide body stops eating the seed budget once its handle and rim are known to
work, and a small handle is not drowned by the body's many successes). Seeds are processed in batches; every
numpy call works on all hands of a batch at once (flat, hand-after-hand arrays of the points
each hand sees, reduced per hand with ``ufunc.reduceat``):

1. **frame**: the normals of a seed's neighbours give a local frame: the surface normal ``n``
   (largest eigenvector of ``sum n_i n_i^T``), the curvature axis ``a`` (smallest: the direction
   the normals vary least, e.g. along a handle) and the binormal ``b = a x n``; flat patches get
   a random tangent axis;
2. **orientations**: for each hand axis of ``SamplerConfig.hand_axes`` (default the curvature
   axis *and* the binormal, as GPD 2's ``hand_axes``; the second one finds the grasps that
   straddle a rim or a wall from above) hands with that height axis and ``n_orientations``
   approach directions all around it (normal signs from a cloud are unreliable);
3. **collision**: in the slab of points the fingers sweep, every lateral finger placement is
   pushed along the approach as deep as fingers and palm stay free of points (the approach
   corridor behind the hand must be free too), via a per-hand histogram of the nearest point
   per 2 mm lateral bin and sliding-window minima; the deepest placement that still has the
   seed between the jaws is kept, and also shallower copies with the finger tips
   ``SamplerConfig.shallow_tips`` past the seed (collision-free too): where the deepest hand
   closes on a body behind a thin part (a mug handle, a rim), these hold the thin part alone;
   only the closing-region points near each jaw's extreme are gathered for the next step (the
   deepest hand's closing region is scanned once, the shallower copies' are subsets of it). The
   palm face and the fingers' height are checked with wider margins (``palm_margin``,
   ``height_margin``) than the finger faces: the gaps of a random cloud are widest under them;
4. **antipodal** (on the contact *patch*, not single points): the closing region grown by the
   collision margin (a surface clipped by the jaw's edge counts) gives each jaw's first-touch
   points; normals are re-fitted on each point's own surface layer (thin walls and blades);
   each jaw needs ``min_contacts`` contacts inside the friction cone, at least
   ``first_touch_fraction`` of the points within ``first_touch`` of its extreme inside the
   ``first_touch_deg`` cone (a tilted box face or a protruding corner fails here), and the line
   between the two contact patches must lie in the cone (optional, off by default: distrust
   normals whose neighbours disagree, ``edge_agreement``, and require ``min_cone_fraction`` of
   each band inside the cone);
5. **poses**: at most ``max_per_seed`` hands per seed are kept (best quality first); only those
   get their closing axis turned onto the mean contact normal, then are placed (re-centred on
   what they hold) and tested again from scratch; sampling stops once ``n`` grasps are found.

On a table (``sample_grasps(cloud, table=plane, viewpoint=camera, capture=scene)``, see
:mod:`~grasp.sampler.tabletop`): the plane stays an obstacle (a depth window per hand,
:mod:`~grasp.sampler.table`), two more hand axes come from the table (level fingers from the
side, straight down onto low parts), the hidden side of a single view is completed by mirror
symmetry (a second plane across the line of sight for objects with more than one, a bowl or a
cup), low parts get walls under their outline and rims short skirts (their undersides are
never seen), and, with the camera known, hands stay in the space it saw or whose mirror image it
saw (:mod:`~grasp.sampler.completion`). When the strict pass finds fewer than
``SamplerConfig.widen_below`` grasps, the search widens once: orientations between the first
ones, fingertip depths, fresh seeds on the parts with the fewest grasps (never a hand the
checks reject), and, if that still finds almost nothing, once more without the mirrored points
(a wrong symmetry plane's phantom points can block every hand). :func:`~grasp.sampler.coverage.select_covering` keeps a few
grasps that cover the object's regions. Without ``table`` nothing of this runs and the results
are those of the sampler without it.

Poses follow :mod:`grasp.geometry` (approach +x, closing y). Everything is deterministic for a
given ``seed``. Quality in [0, 1] measures how well the contact normals align with the closing
direction (1: perfectly antipodal). ``GraspSamples.timings`` accounts for all the time spent,
split over ``STAGES`` (their sum is ``"total"`` up to microseconds).

Stages, one module each: :mod:`~grasp.sampler.normals` (normals and local frames),
:mod:`~grasp.sampler.seeds` (seed schedule, farthest point sampling, :func:`select`),
:mod:`~grasp.sampler.collision` (collision-free placement), :mod:`~grasp.sampler.antipodal`
(the antipodal test), :mod:`~grasp.sampler.evaluate` (placing and testing hands),
:mod:`~grasp.sampler.table`, :mod:`~grasp.sampler.completion`, :mod:`~grasp.sampler.tabletop`
(the table-aware preparation), :mod:`~grasp.sampler.coverage` (covering selection),
:mod:`~grasp.sampler.driver` (:func:`sample_grasps`); tuning and results in
:mod:`~grasp.sampler.config`, per-hand reductions in :mod:`~grasp.sampler.ragged`.
"""
from __future__ import annotations

from grasp.sampler.config import STAGES, GraspSamples, SamplerConfig
from grasp.sampler.coverage import select_covering
from grasp.sampler.driver import sample_grasps
from grasp.sampler.normals import estimate_normals, normal_reliability, refine_normals
from grasp.sampler.seeds import farthest_point_order, select

__all__ = [
    "SamplerConfig",
    "GraspSamples",
    "sample_grasps",
    "select",
    "select_covering",
    "farthest_point_order",
    "estimate_normals",
    "normal_reliability",
    "refine_normals",
    "STAGES",
]
