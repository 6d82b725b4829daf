"""Shape families of part-labelled closed solids, one module per family (numpy only, no open3d).

Each builder takes ``p`` (a dict of sampled parameters, see :mod:`grasp.objects.catalog`) and
``rng`` (``numpy.random.Generator``, for small extra variation) and returns ``(solids, parts)``:
``solids`` is a list of ``(vertices (V, 3), triangles (T, 3), labels (T,))`` closed surfaces with
outward orientation (:mod:`grasp.objects.primitives`), ``parts`` a list of ``(name, role)`` pairs
indexed by the labels (roles: :data:`grasp.objects.parts.ROLES`). Solids may overlap but share no
vertices, so each is one connected, closed component.

Conventions (metres): long tools lie along +x with the handle at negative x; containers stand on
``z = 0`` with their opening up (+z). :func:`grasp.objects.catalog.make_instance` moves every
object so that it rests on ``z = 0`` centred in x and y.

Families (modules: builders): :mod:`~.vessels` (``vessel``: handled and open containers),
:mod:`~.tools` (``tool``: long-handled tools with a working head and bladed tools; ``masher``,
``scrub_brush``, ``grater``), :mod:`~.limbs` (``limbs``: two-limbed tools), :mod:`~.bottles`
(``bottle``: bottles and sprayers; ``spray_gun``), :mod:`~.flat` (``flat``: flat or soft objects),
:mod:`~.cylinders` (``cylinder``: rolling pins, rollers).
"""
from __future__ import annotations

from grasp.objects.families.bottles import bottle, spray_gun
from grasp.objects.families.cylinders import cylinder
from grasp.objects.families.flat import flat
from grasp.objects.families.limbs import limbs
from grasp.objects.families.tools import grater, masher, scrub_brush, tool
from grasp.objects.families.vessels import vessel

__all__ = ["BUILDERS"]

BUILDERS = {
    "scrub_brush": scrub_brush,
    "grater": grater,
    "vessel": vessel,
    "tool": tool,
    "masher": masher,
    "spray_gun": spray_gun,
    "limbs": limbs,
    "bottle": bottle,
    "flat": flat,
    "cylinder": cylinder,
}
