"""The built-in object library, modelled on the paper's office and toy-kitchen objects (Fig. 12).

Every object is built procedurally from convex pieces (no meshes are downloaded). Sizes suit a
parallel gripper opening 68 mm: boxes, the can and blocks fit between the fingers in at least
one direction; cups, bowls, pans and the tape roll are hollow so a finger can go inside and
pinch the wall. ``heavy`` (:data:`HEAVY_MASS`) cannot be lifted.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ega.errors import UnknownNameError
from ega.sim.objects import ObjectDef, Piece, box, capsule, cylinder, handle, ring

HEAVY_MASS = 15.0
"""Mass of ``heavy`` [kg]: too heavy for a friction grip of 2 × 40 N (the PG70's constant
force per jaw) with rubber pads (μ = 1.2, MuJoCo takes the larger of the two coefficients):
friction holds at most 2 · 1.2 · 40 N = 96 N ≈ 9.8 kg, the weight is 147 N (1.5×). At 5 kg it
was held. A dense block (31 g/cm³, beyond any metal): the point is the test, not the alloy."""
RED = (0.80, 0.12, 0.10)
BLUE = (0.12, 0.30, 0.75)
YELLOW = (0.92, 0.78, 0.12)
GREEN = (0.15, 0.60, 0.25)
WHITE = (0.90, 0.90, 0.88)
ORANGE = (0.95, 0.50, 0.10)
BLACK = (0.10, 0.10, 0.10)
PALETTE = (RED, BLUE, YELLOW, GREEN, WHITE, ORANGE)


def _vessel(radius: float, height: float, wall: float, bottom: float = 0.005, n: int = 16,
            flare: float = 0.0) -> list[Piece]:
    """Disc bottom plus a ring wall; ``radius`` is the outer radius at the bottom [m]."""
    return [cylinder(radius - 0.5 * wall, 0.5 * bottom, (0, 0, 0.5 * bottom)),
            *ring(radius - 0.5 * wall, wall, 0.0, height, n=n, flare=flare)]


def _cup() -> ObjectDef:
    return ObjectDef("cup", tuple(_vessel(0.035, 0.09, 0.004)), 0.12, 0.8, RED,
                     "red cup, 70 mm wide, 90 mm tall; pinch the wall", frozenset({"hollow"}))


def _cup_small() -> ObjectDef:
    return ObjectDef("cup_small", tuple(_vessel(0.028, 0.07, 0.004, n=14)), 0.08, 0.8, BLUE,
                     "blue cup, 56 mm wide, 70 mm tall; fits between the fingers",
                     frozenset({"hollow"}))


def _mug() -> ObjectDef:
    pieces = _vessel(0.038, 0.09, 0.005) + handle(0.036, 0.02, 0.07, 0.03, 0.006)
    return ObjectDef("mug", tuple(pieces), 0.30, 0.8, YELLOW,
                     "yellow mug with a handle, 76 mm wide, 90 mm tall", frozenset({"hollow"}))


def _pan() -> ObjectDef:
    pieces = _vessel(0.07, 0.035, 0.004, n=20) + [box(0.05, 0.01, 0.004, (0.12, 0, 0.03))]
    return ObjectDef("pan", tuple(pieces), 0.35, 0.8, BLACK,
                     "black toy frying pan, 140 mm wide, 35 mm deep, a 100 mm handle",
                     frozenset({"hollow"}))


def _pot() -> ObjectDef:
    pieces = _vessel(0.06, 0.08, 0.004, n=20)
    for side in (-1, 1):
        pieces.append(box(0.012, 0.02, 0.004, (side * 0.07, 0, 0.07)))
    return ObjectDef("pot", tuple(pieces), 0.45, 0.8, GREEN,
                     "green toy pot, 120 mm wide, 80 mm tall, two side handles",
                     frozenset({"hollow"}))


def _bowl() -> ObjectDef:
    pieces = _vessel(0.035, 0.05, 0.004, n=18, flare=math.radians(30))
    return ObjectDef("bowl", tuple(pieces), 0.20, 0.8, BLUE,
                     "blue bowl, 70 mm base flaring to 130 mm, 50 mm deep", frozenset({"hollow"}))


def _plate() -> ObjectDef:
    pieces = [cylinder(0.07, 0.003, (0, 0, 0.003)),
              *ring(0.07, 0.004, 0.0, 0.015, n=24, flare=math.radians(60))]
    return ObjectDef("plate", tuple(pieces), 0.25, 0.8, WHITE,
                     "white plate, 190 mm wide, 15 mm rim", frozenset({"hollow", "flat"}))


def _solid_box(name: str, sx: float, sy: float, sz: float, mass: float, color, what: str
               ) -> Callable[[], ObjectDef]:
    def make() -> ObjectDef:
        return ObjectDef(name, (box(sx / 2, sy / 2, sz / 2, (0, 0, sz / 2)),), mass, 0.8, color,
                         what, frozenset({"box"}))
    return make


def _can() -> ObjectDef:
    return ObjectDef("can", (cylinder(0.0265, 0.05, (0, 0, 0.05)),), 0.35, 0.7, RED,
                     "red drinks can, 53 mm wide, 100 mm tall")


def _tape() -> ObjectDef:
    return ObjectDef("tape", tuple(ring(0.0395, 0.015, 0.0, 0.05, n=16)), 0.10, 0.9, WHITE,
                     "white roll of tape, 94 mm wide, 65 mm hole, 50 mm tall; pinch the wall",
                     frozenset({"hollow"}))


def _jug() -> ObjectDef:
    pieces = _vessel(0.045, 0.15, 0.005, n=18) + handle(0.043, 0.04, 0.13, 0.035, 0.007)
    pieces.append(box(0.012, 0.015, 0.003, (-0.05, 0, 0.147)))  # spout lip
    return ObjectDef("jug", tuple(pieces), 0.40, 0.8, YELLOW,
                     "yellow jug with a handle, 90 mm wide, 150 mm tall", frozenset({"hollow"}))


def _bar() -> ObjectDef:
    return ObjectDef("bar", (capsule(0.015, 0.05, (0, 0, 0.015),
                                     (math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0)),),
                     0.08, 0.8, ORANGE, "orange rounded bar lying down, 130 mm long, 30 mm thick")


BUILDERS: dict[str, Callable[[], ObjectDef]] = {
    "cup": _cup,
    "cup_small": _cup_small,
    "mug": _mug,
    "pan": _pan,
    "pot": _pot,
    "bowl": _bowl,
    "plate": _plate,
    "box_small": _solid_box("box_small", 0.04, 0.06, 0.04, 0.05, YELLOW,
                            "yellow small box, 40 x 60 x 40 mm"),
    "box_medium": _solid_box("box_medium", 0.06, 0.09, 0.06, 0.12, GREEN,
                             "green box, 60 x 90 x 60 mm"),
    "box_large": _solid_box("box_large", 0.06, 0.14, 0.10, 0.30, RED,
                            "red large box, 60 x 140 x 100 mm; graspable across its 60 mm"),
    "box_flat": _solid_box("box_flat", 0.10, 0.15, 0.03, 0.15, BLUE,
                           "blue flat box, 100 x 150 x 30 mm; graspable across its height"),
    "can": _can,
    "tape": _tape,
    "jug": _jug,
    "block": _solid_box("block", 0.04, 0.04, 0.04, 0.05, GREEN, "green toy block, 40 mm cube"),
    "block_long": _solid_box("block_long", 0.03, 0.10, 0.03, 0.06, YELLOW,
                             "yellow toy block, 30 x 100 x 30 mm"),
    "bar": _bar,
    "heavy": _solid_box("heavy", 0.06, 0.08, 0.10, HEAVY_MASS, BLACK,
                        "black 15 kg weight, 60 x 80 x 100 mm; too heavy to lift"),
}
"""Library name → builder."""

_CACHE: dict[str, ObjectDef] = {}


def names() -> list[str]:
    """The library's object names."""
    return list(BUILDERS)


def get(name: str) -> ObjectDef:
    """The library object ``name``; raises :class:`UnknownNameError` listing the valid names."""
    if name not in BUILDERS:
        raise UnknownNameError("library object", name, BUILDERS)
    if name not in _CACHE:
        _CACHE[name] = BUILDERS[name]()
    return _CACHE[name]
