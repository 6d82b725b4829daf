"""Stage-2 labels from part rules per task intent (the embedded procedural dataset).

A grasp is described by what the hand holds: the share of points between the fingers on
each part *role* (``handle``, ``working`` = blade/bowl/bristles/jaws/head, ``opening`` = rim
or mouth, ``body``) and how far the grasp centre is from the working part. Each task has one
*intent*; each intent is one rule. Tasks that share an intent get the same grasps, which is
what lets semantic knowledge carry grasps over to tasks held out of training.

========================  ==========================================================  =========
intent                    suitable grasp                                              tasks
========================  ==========================================================  =========
``use_working``           on the handle (on the body if there is no handle), working  cut, stir, scoop, ...
                          part free
``strike``                on the handle, far from the working part                    hammer, pound, ...
``hold_contents``         on the handle or body, opening (rim) free                   drink, pour, ...
``operate``               on the body or handle, working part and opening free        turn on, plug in, lock
``handover``              away from the handle (any grasp if there is none)           handover
``any``                   any stable grasp                                            pick up, lift, hang
========================  ==========================================================  =========
"""
from __future__ import annotations

from dataclasses import dataclass

from grasp.objects.parts import ROLES

INTENT_OF_TASK = {
    # using the working part: hold the handle, keep the working part free
    **{t: "use_working" for t in (
        "brush", "clean", "clip", "curl", "cut", "dig", "dust", "flip", "grate", "ladle", "mix", "open",
        "paint", "peel", "poke", "roll", "saute", "scoop", "scrape", "scratch", "screw", "scrub", "sharpen",
        "sift", "skewer", "skim", "slice", "squeegee", "squeeze", "stab", "stir", "strain", "sweep", "till",
    )},
    # striking or pressing hard: hold the handle far from the head
    **{t: "strike" for t in ("crush", "flatten", "grind", "hammer", "juice", "mash", "pound", "tenderize")},
    # containers in use: keep the rim free
    **{t: "hold_contents" for t in ("dispense", "drink", "funnel", "pour", "shake", "spray")},
    # devices: hold the body, keep working part and opening free
    **{t: "operate" for t in ("lock", "plug_in", "turn_on")},
    "handover": "handover",
    **{t: "any" for t in ("hang", "lift", "pick_up", "straighten")},
}

STRIKE_FAR = 0.35  # "far from the head": grasp centre at least this share of the object's length away
AMBIGUOUS_SHARE = 0.25  # a grasp holding at least this share of a disallowed role is ambiguous


@dataclass(frozen=True)
class HeldParts:
    """What a grasp holds: ``share[role]`` of the points between the fingers (sums to 1),
    ``working_distance`` = distance from the grasp centre to the working part / object length,
    ``roles`` = the roles the object has at all."""

    share: dict
    working_distance: float
    roles: frozenset

    @property
    def main(self) -> str:
        return max(ROLES, key=lambda r: self.share.get(r, 0.0))


def suitability(intent: str, held: HeldParts) -> float:
    """Probability that a careful annotator calls the grasp suitable: 1, 0, or 0.5 when the
    grasp straddles an allowed and a disallowed part."""
    has_handle = "handle" in held.roles
    if intent == "any":
        return 1.0
    if intent == "handover":
        allowed = {"working", "opening", "body"} if has_handle else set(ROLES)
    elif intent in ("use_working", "strike"):
        allowed = {"handle"} if has_handle else {"body", "opening"}
    elif intent == "hold_contents":
        allowed = {"handle", "body"}
    elif intent == "operate":
        allowed = {"handle", "body"}
    else:
        raise KeyError(f"unknown intent {intent!r}")
    good = sum(held.share.get(r, 0.0) for r in allowed)
    if intent == "strike" and has_handle and good > 0.5 and held.working_distance < STRIKE_FAR:
        return 0.5 if held.working_distance > STRIKE_FAR / 2 else 0.0
    if good >= 1.0 - 1e-9:
        return 1.0
    if good <= AMBIGUOUS_SHARE:
        return 0.0
    return 0.5 if good < 1.0 - AMBIGUOUS_SHARE else 0.75


def intent(task: str) -> str:
    """The intent of a task; a task the table does not know (added by a user) counts as ``any``."""
    return INTENT_OF_TASK.get(task, "any")
