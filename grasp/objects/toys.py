"""The small toy set: four part-labelled objects (mug, knife, spatula, pan) for tests and benches.

Every object is a union of closed (watertight) solids (:mod:`grasp.objects.primitives`):
surfaces of revolution (mug and pan bodies with a real cavity), swept tubes (mug handle), boxes
and cylinders. Every triangle carries a part label; ``part_names[label]`` names it.

    mesh, labels, names = make_object("mug", seed=0)      # labels: (T,) int
    points, tri = sample_cloud(mesh, 4096, seed=0)         # grasp.objects.mesh; (4096, 3), (4096,)
    point_labels = labels[tri]

Dimensions vary with ``seed`` within plausible ranges (metres); objects stand on ``z = 0`` in
their canonical pose. open3d is imported only when a mesh is built. The 75 TaskGrasp classes are
in :mod:`grasp.objects.catalog`.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from grasp.errors import UnknownObjectError
from grasp.objects.mesh import merge_solids
from grasp.objects.primitives import Solid, box, lathe, tube

__all__ = ["KINDS", "make_object"]

_SEGMENTS = 64  # facets around a surface of revolution


def _rod(start, length: float, radius: float, label: int, sides: int = 24) -> Solid:
    """A closed cylinder along +x from ``start`` ``(3,)``."""
    x = np.linspace(0.0, length, 9)
    path = np.asarray(start, float) + x[:, None] * np.array([1.0, 0.0, 0.0])
    return tube(path, radius, label, np.array([0.0, 0.0, 1.0]), sides)


def _vessel_profile(radius: float, height: float, wall: float, bottom: float, rim_band: float) -> tuple[np.ndarray, np.ndarray]:
    """Profile of an open vessel with a solid wall; segment labels 0 = body, 1 = rim band."""
    r_in, z_band = radius - wall, height - rim_band
    prof = np.array(
        [[0, 0], [radius, 0], [radius, z_band], [radius, height], [r_in, height], [r_in, z_band], [r_in, bottom], [0, bottom]],
        float,
    )
    labels = np.array([0, 0, 1, 1, 1, 0, 0])
    return prof, labels


def _mug(rng: np.random.Generator):
    radius, height = rng.uniform(0.035, 0.045), rng.uniform(0.085, 0.11)
    wall, tube_r = rng.uniform(0.005, 0.007), rng.uniform(0.005, 0.0065)
    rho, gap = rng.uniform(0.028, 0.034), rng.uniform(0.006, 0.012)
    body = lathe(*_vessel_profile(radius, height, wall, 0.006, 0.012), segments=_SEGMENTS)
    # Handle: an arc of a circle in the x-z plane whose ends sit half-way into the wall.
    depth = wall / 2.0
    cos0 = -(gap + depth) / rho
    phi0 = np.arccos(cos0)
    tube_r = min(tube_r, 0.9 * depth / abs(cos0))
    zc = height * 0.5
    phi = np.linspace(phi0, -phi0, 48)
    path = np.stack([radius + gap + rho * np.cos(phi), np.zeros_like(phi), zc + rho * np.sin(phi)], axis=1)
    handle = tube(path, tube_r, 2, np.array([0.0, 1.0, 0.0]))
    return [body, handle], ["body", "rim", "handle"]


def _knife(rng: np.random.Generator):
    hl, hw, ht = rng.uniform(0.09, 0.11), rng.uniform(0.018, 0.024), rng.uniform(0.013, 0.017)
    bl, bw, bt = rng.uniform(0.11, 0.14), rng.uniform(0.022, 0.03), rng.uniform(0.0018, 0.0025)
    handle = box([-hl, -hw / 2, 0.0], [0.0, hw / 2, ht], 0)
    zc = ht / 2
    blade = box([-0.005, -bw / 2, zc - bt / 2], [bl, bw / 2, zc + bt / 2], 1)
    return [handle, blade], ["handle", "blade"]


def _spatula(rng: np.random.Generator):
    hl, hr = rng.uniform(0.14, 0.17), rng.uniform(0.008, 0.011)
    bl, bw, bt = rng.uniform(0.08, 0.1), rng.uniform(0.06, 0.075), rng.uniform(0.0025, 0.0035)
    handle = _rod([-hl, 0.0, hr], hl, hr, 0)
    blade = box([-0.005, -bw / 2, hr - bt / 2], [bl, bw / 2, hr + bt / 2], 1)
    return [handle, blade], ["handle", "blade"]


def _pan(rng: np.random.Generator):
    radius, height = rng.uniform(0.1, 0.12), rng.uniform(0.04, 0.055)
    wall, hl, hr = rng.uniform(0.005, 0.007), rng.uniform(0.14, 0.17), rng.uniform(0.009, 0.012)
    body = lathe(*_vessel_profile(radius, height, wall, 0.005, 0.012), segments=_SEGMENTS)
    handle = _rod([radius - wall / 2, 0.0, height * 0.55], hl + wall / 2, hr, 2)
    return [body, handle], ["body", "rim", "handle"]


_BUILDERS: dict[str, Callable] = {"mug": _mug, "knife": _knife, "spatula": _spatula, "pan": _pan}
KINDS: tuple[str, ...] = tuple(_BUILDERS)


def make_object(kind: str, seed: int = 0):
    """Build a part-labelled synthetic object.

    Returns ``(mesh, triangle_part_labels, part_names)``: an ``open3d.geometry.TriangleMesh``
    (outward triangle normals computed), ``(T,) int64`` labels indexing ``part_names``
    (``list[str]``). Raises :class:`~grasp.errors.UnknownObjectError` for an unknown ``kind``.
    """
    if kind not in _BUILDERS:
        raise UnknownObjectError(f"unknown synthetic object {kind!r}; choose one of: {', '.join(KINDS)}")
    rng = np.random.default_rng(seed)
    solids, names = _BUILDERS[kind](rng)
    mesh, labels = merge_solids(solids)
    return mesh, labels, list(names)
