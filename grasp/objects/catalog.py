"""The 75 TaskGrasp object classes as parameterised, part-labelled shape families.

    obj = make_instance("mug.n.04", seed=3)
    obj.mesh, obj.triangle_labels, obj.part_names, obj.part_roles, obj.colours

:data:`CATALOG` maps every class synset to a :class:`ClassShape`: its family (one of
:data:`FAMILIES`), the builder in :mod:`grasp.objects.families` and per-class parameter ranges. A range is
``U(lo, hi)`` (uniform float), ``I(lo, hi)`` (integer, both included), ``C(a, b, ...)`` (a choice)
or a plain value. Instances of one class draw their parameters from these ranges with a seed, so
they vary; classes differ by family, builder options and ranges. Dimensions are metres; every
graspable part fits a parallel jaw with 0.14 m opening and 0.06 m fingers (handles 1-3 cm).

Every part has a role in :data:`ROLES`: ``handle`` (where a person holds it), ``working`` (what
does the task: blade, bowl of a spoon, bristles, tines, hammer head, roller, jaws), ``opening``
(rim, mouth, spout) and ``body`` (the rest). Importing this module is cheap (numpy only); open3d
is imported when a mesh is built.
"""
from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from grasp.errors import UnknownObjectError
from grasp.objects.parts import ROLES

__all__ = ["CATALOG", "FAMILIES", "ROLES", "ClassShape", "SyntheticObject", "make_instance", "classes", "family_of", "U", "I", "C"]

FAMILIES = (
    "handled_container",
    "open_container",
    "long_tool",
    "bladed_tool",
    "two_limbed",
    "bottle_sprayer",
    "flat_soft",
    "cylinder",
)


# -- parameter ranges ---------------------------------------------------------------------------
@dataclass(frozen=True)
class U:
    lo: float
    hi: float

    def draw(self, rng):
        return float(rng.uniform(self.lo, self.hi))


@dataclass(frozen=True)
class I:  # noqa: E742 (a short name reads best in the table)
    lo: int
    hi: int

    def draw(self, rng):
        return int(rng.integers(self.lo, self.hi + 1))


class C:
    def __init__(self, *options):
        self.options = options

    def draw(self, rng):
        return self.options[int(rng.integers(len(self.options)))]

    def __repr__(self) -> str:
        return f"C{self.options!r}"


@dataclass(frozen=True)
class ClassShape:
    """How one class is built: ``family``, ``builder`` (a key of :data:`grasp.objects.families.BUILDERS`),
    parameter ranges and optional colour choices per part name (palette names, see :data:`PALETTE`)."""

    family: str
    builder: str
    params: dict
    colours: dict = field(default_factory=dict)


@dataclass
class SyntheticObject:
    """A part-labelled instance: ``mesh`` (open3d TriangleMesh, outward normals, resting on
    ``z = 0``, centred in x and y), ``triangle_labels`` ``(T,) int`` indexing ``part_names``,
    ``part_roles`` (one of :data:`ROLES` per part), ``colours`` ``(r, g, b)`` 0..255 per part."""

    synset: str
    seed: int
    family: str
    builder: str
    mesh: Any
    triangle_labels: np.ndarray
    part_names: tuple
    part_roles: tuple
    colours: tuple
    params: dict

    def parts_with_role(self, role: str) -> list[int]:
        """Labels of the parts with ``role``."""
        return [i for i, r in enumerate(self.part_roles) if r == role]


# -- colours ------------------------------------------------------------------------------------
PALETTE = {
    "steel": (176, 178, 184), "dark_steel": (110, 112, 118), "black": (34, 34, 38), "grey": (120, 120, 125),
    "white": (236, 236, 230), "cream": (232, 220, 190), "red": (186, 40, 38), "blue": (42, 82, 168),
    "green": (52, 138, 70), "yellow": (232, 192, 42), "orange": (228, 120, 32), "purple": (118, 60, 150),
    "pink": (224, 130, 160), "teal": (40, 150, 150), "wood": (158, 108, 60), "light_wood": (204, 164, 112),
    "glass": (150, 190, 172), "amber": (170, 110, 40), "paper": (244, 240, 224), "bristle": (222, 204, 150),
    "copper": (184, 112, 70), "wicker": (190, 150, 90), "rubber": (70, 70, 76),
}
_DEFAULT = {
    "handle": ("black", "red", "blue", "wood", "green", "grey"),
    "working": ("steel",),
    "body": ("white", "blue", "red", "yellow", "green", "cream", "black", "teal"),
    "opening": ("same:body",),
}
_PLASTIC = ("red", "blue", "green", "yellow", "orange", "purple", "teal", "white", "black")
_CERAMIC = ("white", "cream", "blue", "red", "green", "black", "yellow", "teal", "pink")


# -- the table ----------------------------------------------------------------------------------
def _mug(radius, height, wall=U(0.004, 0.006), **kw):
    p = dict(radius=radius, height=height, wall=wall, profile="straight", foot=C(0.9, 1.0), handle="loop",
             handle_r=U(0.005, 0.0065), handle_ext=U(0.025, 0.034), handle_top=U(0.75, 0.85), handle_bottom=U(0.25, 0.35))
    p.update(kw)
    return p


_SAME = {"handle": ("same:body",), "rim": ("same:body",), "spout": ("same:body",)}
_METAL_POT = {"body": ("steel", "dark_steel", "black", "red", "copper"), "rim": ("same:body",), "handle": ("black", "wood", "steel", "red")}
_SPOON = dict(head="spoon", neck_len=U(0.035, 0.045), handle_slope=U(-4.0, -1.0), handle_p=3.0, bowl_wall=0.0015)
_BRISTLES = ("bristle", "white", "black", "bristle")

CATALOG: dict[str, ClassShape] = {
    # ---- handled containers (vessel: body, rim, handle [, spout]) ----
    "mug.n.04": ClassShape("handled_container", "vessel", _mug(U(0.035, 0.045), U(0.085, 0.105)), {"body": _CERAMIC, **_SAME}),
    "coffee_mug.n.01": ClassShape("handled_container", "vessel", _mug(U(0.04, 0.048), U(0.09, 0.115), profile="taper", foot=U(0.8, 0.9)), {"body": _CERAMIC, **_SAME}),
    "beer_mug.n.01": ClassShape("handled_container", "vessel", _mug(U(0.042, 0.05), U(0.13, 0.16), wall=U(0.007, 0.009), handle_r=U(0.008, 0.01), handle_ext=U(0.035, 0.045), handle_flat=1.4), {"body": ("glass", "amber"), **_SAME}),
    "cup.n.01": ClassShape("handled_container", "vessel", _mug(U(0.035, 0.05), U(0.06, 0.09), profile="taper", foot=U(0.6, 0.75), handle=C("loop", "loop", "none"), handle_r=U(0.004, 0.005), handle_ext=U(0.02, 0.028), handle_top=U(0.8, 0.88), handle_bottom=U(0.4, 0.5)), {"body": _CERAMIC + _PLASTIC, **_SAME}),
    "pitcher.n.02": ClassShape("handled_container", "vessel", _mug(U(0.055, 0.075), U(0.16, 0.22), profile="bulge", foot=U(0.75, 0.85), handle_r=U(0.008, 0.01), handle_ext=U(0.04, 0.05), handle_top=0.85, handle_bottom=0.35, spout="lip", spout_len=U(0.025, 0.035), spout_w=U(0.025, 0.035)), {"body": ("glass", "white", "blue", "cream"), **_SAME}),
    "measuring_cup.n.01": ClassShape("handled_container", "vessel", dict(radius=U(0.04, 0.055), height=U(0.06, 0.08), wall=0.003, profile=C("straight", "taper"), foot=U(0.85, 0.95), handle="rod", handle_len=U(0.08, 0.11), handle_rise=U(0.0, 10.0), handle_z=0.85, handle_w=U(0.01, 0.012), handle_t=0.006, spout="lip", spout_len=0.015, spout_w=0.02), {"body": ("glass", "steel", "red", "white"), **_SAME}),
    "saucepan.n.01": ClassShape("handled_container", "vessel", dict(radius=U(0.07, 0.09), height=U(0.07, 0.1), wall=0.004, profile="straight", foot=1.0, handle="rod", handle_len=U(0.15, 0.19), handle_rise=U(8.0, 15.0), handle_z=0.8, handle_w=U(0.011, 0.013), handle_t=U(0.007, 0.009)), _METAL_POT),
    "frying_pan.n.01": ClassShape("handled_container", "vessel", dict(radius=U(0.1, 0.13), height=U(0.035, 0.05), wall=0.005, bottom=0.005, profile="taper", foot=U(0.8, 0.85), handle="rod", handle_len=U(0.16, 0.2), handle_rise=U(12.0, 22.0), handle_z=0.75, handle_w=U(0.011, 0.013), handle_t=U(0.008, 0.01)), _METAL_POT),
    "saucepot.n.01": ClassShape("handled_container", "vessel", dict(radius=U(0.09, 0.11), height=U(0.1, 0.13), wall=0.004, profile="straight", foot=1.0, handle=C("two_tabs", "two_loops"), handle_name="handles", tab_len=U(0.025, 0.035), tab_w=U(0.025, 0.035), handle_r=0.005, handle_ext=0.022, handle_top=0.92, handle_bottom=0.55), _METAL_POT),
    "watering_can.n.01": ClassShape("handled_container", "vessel", dict(radius=U(0.06, 0.08), height=U(0.15, 0.2), wall=0.003, profile="straight", foot=0.92, handle="loop", handle_r=U(0.008, 0.01), handle_ext=U(0.045, 0.06), handle_top=0.95, handle_bottom=0.55, spout="tube", spout_len=U(0.18, 0.24), spout_angle=U(35.0, 45.0), spout_r=U(0.008, 0.01)), {"body": ("green", "red", "blue", "steel", "yellow"), **_SAME}),
    "sifter.n.01": ClassShape("handled_container", "vessel", dict(radius=U(0.06, 0.075), height=U(0.09, 0.12), wall=0.003, profile="straight", foot=1.0, interior="mesh", handle="loop", handle_r=0.006, handle_ext=U(0.03, 0.04), handle_top=0.85, handle_bottom=0.35), {"body": ("steel",), "mesh": ("dark_steel",), **_SAME}),
    # ---- open containers (vessel: body, rim [, handles, interior, spout, cone]) ----
    "cereal_bowl.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.07, 0.085), height=U(0.05, 0.07), wall=U(0.004, 0.006), profile="bowl", foot=U(0.45, 0.55), foot_ring=True), {"body": _CERAMIC}),
    "mixing_bowl.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.11, 0.14), height=U(0.08, 0.11), wall=0.004, profile="bowl", foot=U(0.4, 0.5)), {"body": ("steel", "glass", "white", "red")}),
    "basket.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.1, 0.13), height=U(0.08, 0.12), wall=U(0.006, 0.01), profile="taper", foot=U(0.75, 0.85), rim_band=0.02, handle="arc", arc_height=U(0.08, 0.12), handle_r=U(0.006, 0.008)), {"body": ("wicker", "light_wood"), **_SAME}),
    "colander.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.1, 0.12), height=U(0.08, 0.1), wall=0.003, profile="bowl", foot=U(0.55, 0.65), foot_ring=True, handle=C("two_tabs", "two_loops"), handle_name="handles", tab_len=0.03, tab_w=0.03, handle_r=0.0045, handle_ext=0.022, handle_top=0.95, handle_bottom=0.6, body_name="mesh", body_role="working"), {"mesh": ("steel", "red", "white", "green"), "handles": ("same:mesh",)}),
    "sieve.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.07, 0.09), height=U(0.045, 0.06), wall=0.002, profile="bowl", foot=U(0.2, 0.3), rim_band=0.006, handle="rod", handle_len=U(0.12, 0.15), handle_w=0.008, handle_t=0.006, handle_rise=U(5.0, 10.0), handle_z=0.92, body_name="mesh", body_role="working"), {"mesh": ("dark_steel", "steel")}),
    "strainer.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.09, 0.11), height=U(0.055, 0.07), wall=0.002, profile="bowl", foot=U(0.25, 0.35), rim_band=0.006, handle="rod", handle_len=U(0.15, 0.18), handle_w=0.01, handle_t=0.007, handle_rise=U(5.0, 12.0), handle_z=0.92, body_name="mesh", body_role="working"), {"mesh": ("dark_steel", "steel")}),
    "vase.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.05, 0.07), height=U(0.18, 0.26), wall=0.004, profile="vase", neck=U(0.4, 0.5), foot=U(0.55, 0.65), bands=(("neck", "handle", 0.68, 0.9),)), {"body": ("glass", "white", "blue", "teal", "red"), "neck": ("same:body",)}),
    "mortar.n.03": ClassShape("open_container", "vessel", dict(radius=U(0.06, 0.075), height=U(0.06, 0.08), wall=U(0.015, 0.02), bottom=U(0.02, 0.025), profile="bowl", foot=0.8, interior="bowl"), {"body": ("grey", "white", "black", "light_wood"), "bowl": ("same:body",)}),
    "funnel.n.02": ClassShape("open_container", "vessel", dict(radius=U(0.06, 0.08), height=U(0.1, 0.13), wall=0.002, profile="cone", spout_radius=U(0.008, 0.01), spout_len=U(0.03, 0.045), handle=C("tab", "none"), tab_len=U(0.015, 0.025), tab_w=U(0.012, 0.018)), {"body": ("red", "blue", "white", "steel", "green")}),
    "reamer.n.01": ClassShape("open_container", "vessel", dict(radius=U(0.07, 0.09), height=U(0.025, 0.035), wall=0.004, bottom=0.004, rim_band=0.006, profile="bowl", foot=0.7, cone=True, cone_r=U(0.03, 0.04), cone_h=U(0.05, 0.065), handle="rod", handle_len=U(0.035, 0.05), handle_w=0.015, handle_t=0.005, handle_rise=0.0, handle_z=0.85, spout="lip", spout_len=0.02, spout_w=0.02), {"body": ("glass", "white", "yellow", "green"), "cone": ("same:body",), **_SAME}),
    # ---- long-handled tools with a working head (tool: handle [, neck], head) ----
    "tablespoon.n.02": ClassShape("long_tool", "tool", dict(_SPOON, bowl_r=U(0.018, 0.022), bowl_depth=U(0.006, 0.009), bowl_elong=U(1.4, 1.6), handle_len=U(0.1, 0.13), handle_w=U(0.006, 0.008), handle_t=U(0.0025, 0.003), handle_rise=U(12.0, 18.0)), {"handle": ("steel",), "neck": ("steel",)}),
    "wooden_spoon.n.02": ClassShape("long_tool", "tool", dict(_SPOON, bowl_r=U(0.022, 0.028), bowl_depth=U(0.008, 0.012), bowl_wall=0.004, bowl_elong=U(1.3, 1.5), neck_len=0.03, neck_part=False, handle_len=U(0.2, 0.26), handle_w=U(0.007, 0.009), handle_t=U(0.005, 0.006), handle_rise=U(8.0, 12.0)), {"handle": ("wood", "light_wood"), "bowl": ("same:handle",)}),
    "ladle.n.01": ClassShape("long_tool", "tool", dict(head="ladle", bowl_r=U(0.035, 0.045), bowl_depth=U(0.03, 0.04), bowl_wall=0.002, bowl_flat=0.4, neck_len=U(0.05, 0.07), handle_len=U(0.18, 0.23), handle_w=U(0.007, 0.009), handle_t=0.003, handle_rise=U(55.0, 65.0), handle_slope=U(30.0, 40.0), hook=C(0.0, 0.02)), {"handle": ("steel", "black", "red"), "neck": ("steel",)}),
    "scoop.n.06": ClassShape("long_tool", "tool", dict(head="ladle", head_name="scoop", bowl_r=U(0.045, 0.055), bowl_depth=U(0.04, 0.05), bowl_wall=0.002, bowl_flat=0.4, neck_len=0.06, handle_len=U(0.22, 0.28), handle_w=0.009, handle_t=0.004, handle_rise=U(50.0, 60.0), handle_slope=U(30.0, 40.0)), {"handle": ("steel", "wood"), "neck": ("steel",)}),
    "skimmer.n.02": ClassShape("long_tool", "tool", dict(head="skimmer", head_name="mesh", bowl_r=U(0.05, 0.06), bowl_depth=U(0.008, 0.012), bowl_flat=0.6, bowl_wall=0.002, neck_len=0.06, handle_len=U(0.2, 0.24), handle_w=0.008, handle_t=0.003, handle_rise=U(20.0, 30.0), handle_slope=U(5.0, 10.0)), {"handle": ("steel", "black", "wood"), "neck": ("steel",)}),
    "scoop.n.05": ClassShape("long_tool", "tool", dict(head="scoop", head_name="scoop", bowl_r=U(0.035, 0.042), bowl_depth=U(0.045, 0.055), bowl_elong=U(1.25, 1.4), bowl_wall=0.002, bowl_flat=0.6, neck_len=0.02, neck_part=False, handle_len=U(0.09, 0.11), handle_w=U(0.012, 0.014), handle_t=0.012, handle_p=2.0, handle_rise=U(8.0, 12.0), handle_slope=0.0), {"scoop": ("steel", "red", "white"), "handle": ("same:scoop", "black", "wood")}),
    "fork.n.01": ClassShape("long_tool", "tool", dict(head="tines", n_tines=I(3, 4), tine_len=U(0.035, 0.045), head_w=U(0.022, 0.026), tine_t=0.0012, palm_len=0.02, tine_curl=0.004, neck_len=0.03, neck_r=0.003, neck_flat=1.6, neck_drop=0.004, handle_len=U(0.1, 0.12), handle_w=U(0.006, 0.007), handle_t=U(0.0025, 0.003), handle_p=3.0), {"handle": ("steel", "black", "wood"), "neck": ("steel",)}),
    "fork.n.04": ClassShape("long_tool", "tool", dict(head="tines", n_tines=I(3, 4), tine_len=U(0.08, 0.1), head_w=U(0.05, 0.06), tine_w=0.004, tine_t=0.003, palm_len=0.03, tine_curl=U(0.01, 0.02), neck_len=0.04, neck_r=0.005, handle_len=U(0.11, 0.13), handle_w=U(0.013, 0.015), handle_p=2.0, handle_bulge=True, handle_taper=0.8), {"tines": ("dark_steel", "steel"), "handle": ("wood", "green", "black")}),
    "whisk.n.01": ClassShape("long_tool", "tool", dict(head="whisk", whisk_len=U(0.14, 0.18), whisk_r=U(0.025, 0.035), n_wires=I(4, 6), handle_len=U(0.1, 0.13), handle_w=U(0.011, 0.013), handle_p=2.0), {"handle": ("steel", "black", "wood", "red")}),
    "scrub_brush.n.01": ClassShape("long_tool", "scrub_brush", dict(style=C("block", "block", "handled"), block_len=U(0.1, 0.15), block_w=U(0.05, 0.07), block_t=U(0.018, 0.028), block_p=C(3.0, 6.0), bristle_h=U(0.018, 0.026), grip=C(False, True), tuft_r=U(0.02, 0.026), tuft_len=U(0.025, 0.04), handle_len=U(0.16, 0.2), handle_w=U(0.01, 0.012), handle_p=2.4), {"block": ("wood", "light_wood", "blue", "red", "green"), "bristles": _BRISTLES, "head": ("same:handle",), "grip": ("same:block",), "handle": _PLASTIC + ("wood",)}),
    "bottlebrush.n.01": ClassShape("long_tool", "tool", dict(head="bristle_cyl", bristle_len=U(0.08, 0.12), bristle_r=U(0.015, 0.025), wire_len=U(0.04, 0.06), handle_len=U(0.1, 0.12), handle_w=U(0.006, 0.008), handle_p=2.0), {"bristles": _BRISTLES, "wire": ("steel",), "handle": _PLASTIC}),
    "brush.n.02": ClassShape("long_tool", "tool", dict(head="paintbrush", brush_w=U(0.04, 0.06), brush_t=U(0.012, 0.016), bristle_len=U(0.045, 0.06), ferrule_len=0.025, handle_len=U(0.12, 0.16), handle_w=U(0.008, 0.01), handle_t=U(0.006, 0.007), handle_bulge=True, handle_taper=0.7), {"ferrule": ("steel",), "bristles": ("bristle", "black", "white"), "handle": ("wood", "light_wood", "red", "black")}),
    "masher.n.02": ClassShape("long_tool", "masher", dict(style=C("plate", "wire"), head_w=U(0.08, 0.1), shank_h=U(0.1, 0.13), handle_len=U(0.1, 0.12), handle_r=U(0.014, 0.017)), {"head": ("steel",), "shank": ("steel",), "handle": ("black", "wood", "red")}),
    "hammer.n.02": ClassShape("long_tool", "tool", dict(head="hammer", head_len=U(0.1, 0.13), head_r=U(0.012, 0.016), head_p=C(2.0, 4.0), claw=C(True, False), handle_len=U(0.24, 0.3), handle_w=U(0.011, 0.013), handle_t=U(0.015, 0.018), handle_taper=0.8), {"head": ("dark_steel", "steel"), "handle": ("wood", "black", "red", "yellow")}),
    "screwdriver.n.01": ClassShape("long_tool", "tool", dict(head="shaft_tip", shaft_len=U(0.08, 0.12), shaft_r=U(0.0028, 0.0035), handle_len=U(0.09, 0.11), handle_w=U(0.014, 0.016), handle_p=2.0, handle_bulge=True, handle_taper=0.75), {"shaft": ("steel",), "tip": ("dark_steel",), "handle": ("red", "yellow", "black", "blue")}),
    "squeegee.n.01": ClassShape("long_tool", "tool", dict(head="squeegee", head_w=U(0.2, 0.28), handle_len=U(0.15, 0.2), handle_w=U(0.011, 0.013), handle_p=2.0), {"holder": ("black", "steel", "blue"), "blade": ("rubber",), "handle": ("black", "steel", "blue", "red")}),
    "paint_roller.n.01": ClassShape("long_tool", "tool", dict(head="roller", roller_w=U(0.1, 0.18), roller_r=U(0.022, 0.028), frame_len=U(0.05, 0.07), handle_len=U(0.11, 0.14), handle_w=U(0.013, 0.015), handle_p=2.0, handle_bulge=True, handle_taper=0.8), {"roller": ("white", "cream", "yellow", "grey"), "frame": ("steel",), "handle": _PLASTIC + ("wood",)}),
    "dustpan.n.02": ClassShape("long_tool", "tool", dict(head="dustpan", pan_len=U(0.18, 0.24), pan_w=U(0.22, 0.28), wall_h=U(0.05, 0.07), handle_len=U(0.1, 0.15), handle_w=U(0.012, 0.014), handle_t=0.012, handle_z=0.045), {"pan": _PLASTIC, "lip": ("rubber", "black"), "handle": ("same:pan",)}),
    "backscratcher.n.02": ClassShape("long_tool", "tool", dict(head="claw", head_w=U(0.035, 0.045), handle_len=U(0.35, 0.42), handle_w=U(0.006, 0.008), handle_p=2.0, handle_taper=0.9), {"claw": ("wood", "light_wood", "black"), "handle": ("same:claw",)}),
    "baster.n.03": ClassShape("long_tool", "tool", dict(head="bulb_tube", handle_name="bulb", tube_len=U(0.2, 0.26), tube_r=U(0.008, 0.011), handle_len=U(0.06, 0.08), handle_w=U(0.02, 0.025), handle_p=2.0, handle_bulge=True, handle_taper=0.45), {"bulb": ("red", "black", "blue", "rubber"), "tube": ("glass", "steel", "white"), "tip": ("same:tube",)}),
    "trowel.n.01": ClassShape("long_tool", "tool", dict(head="blade", blade_shape="point", blade_len=U(0.13, 0.16), blade_w=U(0.07, 0.085), blade_t=0.002, blade_curl=U(4.0, 6.0), neck_len=0.05, neck_r=0.005, neck_drop=0.02, handle_len=U(0.11, 0.13), handle_w=0.014, handle_p=2.0, handle_bulge=True, handle_taper=0.8), {"blade": ("steel", "dark_steel", "green"), "neck": ("steel",), "handle": ("wood", "green", "black")}),
    # ---- bladed tools (tool: handle [, bolster/neck/frame], blade) ----
    "knife.n.01": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="knife", blade_len=U(0.12, 0.2), blade_w=U(0.022, 0.04), blade_t=U(0.0018, 0.0025), bolster=C(True, False), handle_len=U(0.1, 0.12), handle_w=U(0.009, 0.012), handle_t=U(0.007, 0.009), handle_p=2.6), {"handle": ("black", "wood", "red", "white"), "bolster": ("steel",)}),
    "slicer.n.03": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="rect", blade_len=U(0.07, 0.09), blade_w=U(0.06, 0.07), blade_t=0.002, neck_len=0.03, neck_r=0.004, neck_flat=1.8, neck_drop=0.01, handle_len=U(0.1, 0.12), handle_w=U(0.01, 0.012), handle_t=0.008), {"handle": ("black", "wood", "steel"), "neck": ("steel",)}),
    "scraper.n.01": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="rect", blade_len=U(0.06, 0.09), blade_w=U(0.05, 0.08), blade_t=U(0.001, 0.0015), bolster=True, handle_len=U(0.1, 0.12), handle_w=U(0.011, 0.014), handle_t=U(0.009, 0.011), handle_p=2.4), {"handle": ("yellow", "red", "wood", "black", "blue"), "bolster": ("steel",)}),
    "peeler.n.03": ClassShape("bladed_tool", "tool", dict(head="peeler", blade_len=U(0.06, 0.07), blade_w=U(0.018, 0.022), handle_len=U(0.09, 0.11), handle_w=U(0.01, 0.012), handle_t=0.008, handle_p=2.4), {"frame": ("steel",), "handle": _PLASTIC}),
    "pancake_turner.n.01": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="rect", blade_len=U(0.09, 0.12), blade_w=U(0.07, 0.09), blade_t=U(0.002, 0.003), neck_len=U(0.05, 0.07), neck_r=0.004, neck_flat=2.5, neck_drop=U(0.02, 0.035), handle_len=U(0.12, 0.16), handle_w=U(0.01, 0.013), handle_t=U(0.007, 0.009)), {"blade": ("steel", "black", "red"), "neck": ("same:blade",), "handle": ("black", "wood", "red")}),
    "spatula.n.01": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="rect", blade_len=U(0.1, 0.13), blade_w=U(0.035, 0.05), blade_t=0.0015, neck_len=0.04, neck_r=0.0035, neck_flat=2.0, neck_drop=0.015, handle_len=U(0.12, 0.15), handle_w=U(0.01, 0.012), handle_t=0.008), {"handle": ("black", "wood", "blue")}),
    "spatula.n.02": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="round", blade_len=U(0.06, 0.08), blade_w=U(0.045, 0.055), blade_t=U(0.003, 0.004), handle_len=U(0.16, 0.2), handle_w=0.008, handle_t=0.005, handle_p=3.0), {"blade": ("red", "white", "blue", "grey"), "handle": ("white", "black", "wood", "red")}),
    "server.n.04": ClassShape("bladed_tool", "tool", dict(head="blade", blade_shape="tri", blade_len=U(0.1, 0.12), blade_w=U(0.06, 0.07), blade_t=0.0015, neck_len=0.04, neck_r=0.0035, neck_flat=2.0, neck_drop=0.015, handle_len=U(0.1, 0.12), handle_w=U(0.009, 0.011), handle_t=0.007), {"handle": ("steel", "black", "wood", "white"), "neck": ("steel",)}),
    "grater.n.01": ClassShape("bladed_tool", "grater", dict(height=U(0.19, 0.24), base_x=U(0.09, 0.11), base_y=U(0.07, 0.085), top_frac=U(0.72, 0.8), handle_h=U(0.035, 0.045)), {"grating": ("steel",), "top": ("black", "steel", "red"), "handle": ("same:top",)}),
    # ---- two-limbed tools (limbs: handles, working jaws/blades/grips, pivot or hinge) ----
    "tongs.n.01": ClassShape("two_limbed", "limbs", dict(style="tongs", length=U(0.22, 0.32), spread=U(0.04, 0.07), limb_w=U(0.009, 0.012), limb_t=U(0.003, 0.004), grip_frac=U(0.25, 0.3)), {"handles": ("steel", "black", "red"), "grips": ("same:handles", "black"), "hinge": ("steel",)}),
    "scissors.n.01": ClassShape("two_limbed", "limbs", dict(style="scissors", blade_len=U(0.09, 0.12), blade_w=U(0.016, 0.02), open_deg=U(8.0, 20.0), loop_r=U(0.011, 0.013), shank_len=U(0.012, 0.018)), {"handles": ("black", "red", "blue", "orange", "green"), "pivot": ("steel",)}),
    "clamp.n.01": ClassShape("two_limbed", "limbs", dict(style="clamp", handle_len=U(0.08, 0.11), handle_w=U(0.014, 0.018), handle_t=U(0.007, 0.009), jaw_len=U(0.04, 0.05), open_deg=U(15.0, 25.0)), {"handles": ("orange", "red", "black", "yellow"), "jaws": ("same:handles",), "spring": ("steel",), "pivot": ("steel",)}),
    "garlic_press.n.01": ClassShape("two_limbed", "limbs", dict(style="press", handle_len=U(0.1, 0.13), handle_w=U(0.014, 0.018), handle_t=U(0.007, 0.009), chamber_len=U(0.035, 0.045), open_deg=U(8.0, 16.0)), {"handles": ("steel", "black", "red"), "chamber": ("steel",), "pivot": ("steel",)}),
    "can_opener.n.01": ClassShape("two_limbed", "limbs", dict(style="can_opener", handle_len=U(0.12, 0.15), handle_w=U(0.012, 0.014), handle_t=0.007, open_deg=U(6.0, 12.0)), {"handles": ("black", "red", "blue", "steel", "white"), "head": ("steel",), "wheel": ("dark_steel",), "key": ("same:handles",), "pivot": ("steel",)}),
    "squeezer.n.01": ClassShape("two_limbed", "limbs", dict(style="squeezer", cup_r=U(0.03, 0.04), handle_len=U(0.1, 0.13), handle_w=U(0.014, 0.017), handle_t=0.008, open_deg=U(10.0, 20.0)), {"handles": ("yellow", "green", "steel"), "cups": ("same:handles",), "pivot": ("steel",)}),
    "straightener.n.01": ClassShape("two_limbed", "limbs", dict(style="straightener", length=U(0.24, 0.3), arm_h=U(0.013, 0.016), arm_t=U(0.006, 0.008), gap=U(0.003, 0.008), plate_frac=U(0.45, 0.55)), {"arms": ("black", "pink", "purple", "white"), "plates": ("dark_steel", "grey"), "hinge": ("same:arms",), "cord": ("black",)}),
    # ---- bottles and sprayers (bottle: body [, neck], mouth / cap / sprayer) ----
    "bottle.n.01": ClassShape("bottle_sprayer", "bottle", dict(style="bottle", radius=U(0.03, 0.045), height=U(0.18, 0.28), neck_r=U(0.011, 0.014), neck_h=U(0.04, 0.07), shoulder=U(0.03, 0.05), cap_h=U(0.01, 0.02)), {"body": ("glass", "amber", "blue", "white", "green"), "neck": ("same:body",), "mouth": ("white", "red", "blue", "black", "steel")}),
    "atomizer.n.01": ClassShape("bottle_sprayer", "bottle", dict(style="atomizer", radius=U(0.025, 0.04), height=U(0.08, 0.2), neck_r=U(0.01, 0.013), neck_h=U(0.005, 0.01), shoulder=U(0.015, 0.025), head_h=U(0.018, 0.022), trigger=C(False, True)), {"body": ("glass", "white", "blue", "green"), "collar": ("steel", "white", "black"), "sprayer": ("white", "black", "steel"), "nozzle": ("black",)}),
    "hair_spray.n.01": ClassShape("bottle_sprayer", "bottle", dict(style="aerosol", radius=U(0.025, 0.032), height=U(0.18, 0.23), neck_r=U(0.017, 0.02), neck_h=0.0, shoulder=0.025, cap_h=0.01, head_r=0.013, head_h=0.02), {"body": ("pink", "purple", "blue", "steel", "white"), "collar": ("steel",), "sprayer": ("white", "black"), "nozzle": ("black",)}),
    "saltshaker.n.01": ClassShape("bottle_sprayer", "bottle", dict(style="shaker", radius=U(0.02, 0.03), height=U(0.07, 0.1), neck_r=U(0.017, 0.022), neck_h=0.0, shoulder=0.01, cap_h=U(0.015, 0.025)), {"body": ("glass", "white"), "cap": ("steel", "white", "black")}),
    "pepper_mill.n.01": ClassShape("bottle_sprayer", "bottle", dict(style="mill", radius=U(0.025, 0.032), height=U(0.15, 0.22), waist=U(0.15, 0.25), neck_r=U(0.018, 0.022), neck_h=0.0, shoulder=0.015, cap_h=U(0.025, 0.035)), {"body": ("wood", "black", "light_wood", "steel"), "crown": ("same:body", "steel"), "base": ("same:body",)}),
    "keg.n.02": ClassShape("bottle_sprayer", "bottle", dict(style="keg", radius=U(0.08, 0.1), height=U(0.22, 0.27)), {"body": ("steel", "green", "red"), "rim": ("steel", "dark_steel"), "tap": ("black", "red")}),
    "nozzle.n.01": ClassShape("bottle_sprayer", "spray_gun", dict(barrel_len=U(0.1, 0.13), barrel_r=U(0.012, 0.015), grip_len=U(0.09, 0.11), grip_w=U(0.012, 0.014), grip_angle=U(100.0, 115.0)), {"grip": ("black", "green", "yellow", "red"), "barrel": ("steel", "same:grip"), "tip": ("steel", "dark_steel"), "trigger": ("black", "steel")}),
    # ---- flat or soft objects ----
    "book.n.02": ClassShape("flat_soft", "flat", dict(style="book", length=U(0.2, 0.25), width=U(0.13, 0.17), thick=U(0.02, 0.04)), {"cover": ("red", "blue", "green", "black", "yellow", "purple"), "pages": ("paper",), "spine": ("same:cover",)}),
    "sponge.n.01": ClassShape("flat_soft", "flat", dict(style="sponge", length=U(0.09, 0.12), width=U(0.06, 0.075), thick=U(0.02, 0.03), pad_t=U(0.005, 0.008)), {"sponge": ("yellow", "pink", "blue", "orange"), "scourer": ("green", "dark_steel", "white")}),
    "dustcloth.n.01": ClassShape("flat_soft", "flat", dict(style="cloth", length=U(0.2, 0.28), width=U(0.16, 0.22), thick=U(0.003, 0.005), hump=U(0.02, 0.04), gather=U(0.3, 0.4)), {"cloth": ("yellow", "blue", "pink", "green", "white"), "gathered": ("same:cloth",)}),
    "coat_hanger.n.01": ClassShape("flat_soft", "flat", dict(style="hanger", width=U(0.38, 0.44), height=U(0.1, 0.14), wire_r=U(0.0035, 0.005), flatness=C(1.0, 2.0), hook_r=U(0.018, 0.022)), {"frame": ("steel", "wood", "black", "white", "red"), "hook": ("steel",)}),
    "charger.n.02": ClassShape("flat_soft", "flat", dict(style="charger", length=U(0.04, 0.06), width=U(0.035, 0.05), thick=U(0.02, 0.03), cord=C(False, True)), {"case": ("white", "black"), "prongs": ("steel",), "cord": ("same:case",)}),
    "control.n.09": ClassShape("flat_soft", "flat", dict(style="remote", length=U(0.15, 0.2), width=U(0.04, 0.055), thick=U(0.015, 0.022), rows=I(5, 7)), {"case": ("black", "grey", "white"), "buttons": ("grey", "red", "rubber", "white")}),
    "flashlight.n.01": ClassShape("flat_soft", "flat", dict(style="flashlight", length=U(0.15, 0.22), radius=U(0.013, 0.017), head_r=U(0.02, 0.026), head_len=U(0.04, 0.05)), {"barrel": ("black", "red", "blue", "steel", "yellow"), "head": ("same:barrel", "steel"), "tail": ("same:barrel", "black")}),
    "cookie_cutter.n.01": ClassShape("flat_soft", "flat", dict(style="cookie_cutter", radius=U(0.035, 0.05), height=U(0.02, 0.03), shape=C("star", "oval", "flower", "circle")), {"edge": ("steel", "red", "blue", "green"), "rim": ("same:edge",)}),
    # ---- cylinders ----
    "rolling_pin.n.01": ClassShape("cylinder", "cylinder", dict(style=C("pin", "pin", "french"), length=U(0.25, 0.34), radius=U(0.024, 0.032), handle_len=U(0.07, 0.09), handle_r=U(0.011, 0.014)), {"barrel": ("light_wood", "wood", "white", "steel"), "handles": ("same:barrel", "red", "wood"), "ends": ("same:barrel",)}),
    "roller.n.04": ClassShape("cylinder", "cylinder", dict(style="roller", length=U(0.09, 0.11), radius=U(0.025, 0.032), handle_len=U(0.1, 0.12), handle_r=U(0.012, 0.014)), {"roller": ("white", "cream", "grey"), "frame": ("black", "steel"), "handle": _PLASTIC}),
}


# -- building -----------------------------------------------------------------------------------
def classes() -> tuple[str, ...]:
    """The class synsets of the catalog, sorted."""
    return tuple(sorted(CATALOG))


def family_of(synset: str) -> str:
    return _entry(synset).family


def _entry(synset: str) -> ClassShape:
    try:
        return CATALOG[synset]
    except KeyError:
        close = [s for s in CATALOG if s.split(".")[0] == str(synset).split(".")[0]]
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise UnknownObjectError(
            f"no synthetic shape for object class {synset!r}{hint}; the catalog has {len(CATALOG)} classes, "
            f"from {min(CATALOG)} to {max(CATALOG)} (grasp.objects.catalog.classes())"
        ) from None


def draw_params(synset: str, seed: int) -> dict:
    """The parameters of instance ``seed`` of ``synset`` (ranges drawn with a seeded generator)."""
    entry = _entry(synset)
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(synset.encode())])
    return {k: (v.draw(rng) if hasattr(v, "draw") else v) for k, v in entry.params.items()}


def _colours(entry: ClassShape, parts: list[tuple[str, str]], rng) -> tuple:
    chosen: dict[str, tuple] = {}
    pending = []
    for name, role in parts:
        options = entry.colours.get(name, _DEFAULT[role])
        pick = options[int(rng.integers(len(options)))]
        pending.append((name, role, pick))
    # resolve "same:<part>" after every plain colour is known
    for name, role, pick in pending:
        if not pick.startswith("same:"):
            chosen[name] = PALETTE[pick]
    for _ in range(3):
        for name, role, pick in pending:
            if pick.startswith("same:") and name not in chosen:
                ref = pick[5:]
                if ref in chosen:
                    base = np.array(chosen[ref], float)
                    shade = 1.08 if role == "opening" else 0.94
                    chosen[name] = tuple(int(v) for v in np.clip(base * shade, 0, 255))
    out = []
    for name, role, _ in pending:
        if name not in chosen:  # "same:" pointing at a part this instance lacks
            chosen[name] = PALETTE[_DEFAULT["handle" if role == "opening" else role][0]] if role != "opening" else PALETTE["white"]
        out.append(tuple(int(c) for c in chosen[name]))
    return tuple(out)


def make_instance(synset: str, seed: int = 0) -> SyntheticObject:
    """Build instance ``seed`` of class ``synset`` (deterministic for the pair).

    Raises :class:`~grasp.errors.UnknownObjectError` for a synset not in :data:`CATALOG`.
    """
    from grasp.objects.families import BUILDERS
    from grasp.objects.mesh import merge_solids

    entry = _entry(synset)
    params = draw_params(synset, seed)
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(synset.encode()), 1])
    solids, parts = BUILDERS[entry.builder](dict(params), rng)
    # compact labels (a part every triangle of which was dropped keeps no name)
    used = sorted(set(np.concatenate([s[2] for s in solids]).tolist()))
    remap = {old: new for new, old in enumerate(used)}
    parts = [parts[i] for i in used]
    allv = np.concatenate([s[0] for s in solids])
    lo, hi = allv.min(0), allv.max(0)
    shift = np.array([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    solids = [(v + shift, t, np.vectorize(remap.get, otypes=[np.int64])(lab)) for v, t, lab in solids]
    mesh, labels = merge_solids(solids)
    colours = _colours(entry, parts, np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(synset.encode()), 2]))
    return SyntheticObject(
        synset=synset,
        seed=int(seed),
        family=entry.family,
        builder=entry.builder,
        mesh=mesh,
        triangle_labels=labels,
        part_names=tuple(n for n, _ in parts),
        part_roles=tuple(r for _, r in parts),
        colours=colours,
        params=params,
    )
