"""Named scenes, usable wherever a scene file is expected, and :func:`load_scene`.

- ``default`` — four well-separated objects (cup, box, can, bowl).
- ``single:<object>[@K]`` — one library object; pose index K varies position and yaw
  (K = 0: workspace centre, yaw 0; every third K lays a non-hollow object on its side).
- ``clutter:<N>`` — N random library objects side by side (seed from ``--seed``, default 0).
- ``complex-1[:L]`` … ``complex-5[:L]`` — 8–12 objects with heavy occlusion, fixed seeds; layout
  L > 0 lays the same objects out anew (the bench's rounds, so that they differ).
- ``pile[:K]`` / ``packed[:K]`` — VGN-style round K of 5 objects: dropped in a heap / upright
  side by side.

Every preset is laid out in a placement region (``workspace``, default :class:`Workspace()`,
the world's 0.30 × 0.40 m region in front of a floor-standing arm): an embodiment that works at
its own counter passes its region (``SimulationInterface.placement``) and the objects are drawn
inside it, with the same random draws. The fixed ``default`` layout is centred on the region.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ega.errors import InputError, UnknownNameError
from ega.sim import library
from ega.sim.placing import (
    PILE_MAX_HEIGHT,
    PlacementError,
    UnplaceableDraw,
    beside,
    place_growing,
    place_pile,
)
from ega.sim.scene import Placement, Scene, Workspace

PRESET_FORMS = ["default", "single:<object>[@K]", "clutter:<N>", "complex-1[:L]", "complex-2[:L]",
                "complex-3[:L]", "complex-4[:L]", "complex-5[:L]", "pile[:K]", "packed[:K]"]
ROUND_OBJECTS = ["cup", "cup_small", "mug", "bowl", "box_small", "box_medium", "can", "tape",
                 "block", "block_long", "bar"]
"""Objects drawn for pile and packed rounds (small enough to heap up)."""
COMPLEX = {1: (8, 101), 2: (9, 102), 3: (10, 103), 4: (11, 104), 5: (12, 105)}
"""complex-k: (number of objects, seed)."""


def preset_names() -> list[str]:
    """The preset forms, as shown in error messages."""
    return list(PRESET_FORMS)


def load_scene(spec: str | Path, *, seed: int | None = None, pose: int | None = None,
               workspace: Workspace | None = None, redraw: int = 0) -> Scene:
    """A scene from a TOML file path or a preset name (see the module docstring).

    ``seed`` overrides the scene's seed (file, ``clutter``, a bare ``pile``/``packed``; the K of
    ``pile:K`` names the draw and wins over it); ``pose``
    the pose index of ``single:<object>``; ``workspace`` the region presets place objects in
    (scene files keep their own; see :func:`ega.sim.place_on.place_on`); ``redraw`` > 0 draws
    a drawn preset (``clutter``, ``pile``, ``packed``, and the layout of ``complex-k``) anew,
    from a generator seeded with (seed, redraw) — used when the first draw settled on the
    robot.
    """
    ws = workspace or Workspace()
    text = str(spec)
    if isinstance(spec, Path) or text.endswith(".toml") or Path(text).is_file():
        from ega.sim.scene_file import parse_scene_file

        return parse_scene_file(text, seed)
    name, _, arg = text.partition(":")
    if name == "default" and not arg:
        return _default(seed or 0, ws)
    if name == "single" and arg:
        obj, _, k_text = arg.partition("@")
        return single(obj, _int(text, k_text, "pose index") if k_text else (pose or 0), ws)
    if name == "clutter" and arg:
        return clutter(_int(text, arg, "number of objects"), seed or 0, ws, redraw)
    if name.startswith("complex-") and name[8:].isdigit() and int(name[8:]) in COMPLEX:
        layout = _int(text, arg, "layout") if arg else 0
        return complex_scene(int(name[8:]), ws, redraw, layout)
    if name in ("pile", "packed"):
        # pile:K names its draw; a bare pile takes the run's seed
        rnd = _int(text, arg, "round") if arg else (seed or 0)
        return pile(rnd, ws, redraw) if name == "pile" else packed(rnd, ws, redraw)
    raise UnknownNameError("scene", text, PRESET_FORMS + ["<file>.toml"])


def _int(text: str, value: str, what: str) -> int:
    if not value.isdigit():
        raise InputError(text, "scene", f"expected a non-negative integer {what}, got {value!r}")
    return int(value)


DEFAULT_LAYOUT = (("cup", 0.43, 0.12, 0.3), ("box_medium", 0.58, -0.10, 0.5),
                  ("can", 0.42, -0.12, 0.0), ("bowl", 0.60, 0.12, 0.0))
"""The ``default`` scene in the default region: (object, x [m], y [m], yaw [rad])."""


def _default(seed: int, ws: Workspace | None = None) -> Scene:
    dx = dy = 0.0
    if ws is not None and ws != Workspace():
        xs, ys = [e[1] for e in DEFAULT_LAYOUT], [e[2] for e in DEFAULT_LAYOUT]
        dx = ws.center[0] - 0.5 * (min(xs) + max(xs))
        dy = ws.center[1] - 0.5 * (min(ys) + max(ys))
    placements = tuple(Placement(library.get(n), (x + dx, y + dy, 0.0), (0.0, 0.0, yaw),
                                 f"default[{i}]")
                       for i, (n, x, y, yaw) in enumerate(DEFAULT_LAYOUT))
    return Scene("default", seed, placements, workspace=ws or Workspace())


def single(name: str, pose: int = 0, ws: Workspace | None = None) -> Scene:
    """One library object in pose variation ``pose`` (0: centred, upright, yaw 0) in the
    region ``ws`` (default :class:`Workspace()`)."""
    obj = library.get(name)
    ws = ws or Workspace()
    cx, cy = ws.center
    if pose == 0:
        p = Placement(obj, (cx, cy, 0.0), (0.0, 0.0, 0.0), "single")
    else:
        rng = np.random.default_rng(1000 + pose)
        dx, dy = rng.uniform(-0.05, 0.05, 2)
        yaw = float(rng.uniform(-math.pi, math.pi))
        roll = math.pi / 2 if pose % 3 == 2 and "hollow" not in obj.tags else 0.0
        p = Placement(obj, (cx + float(dx), cy + float(dy), 0.0), (roll, 0.0, yaw), "single")
    return Scene(f"single:{name}@{pose}", pose, (p,), workspace=ws)


def _rng(seed: int, redraw: int) -> np.random.Generator:
    """The generator of a drawn preset; redraw 0 is the original draw."""
    return np.random.default_rng(seed if redraw == 0 else [seed, redraw])


def clutter(n: int, seed: int = 0, ws: Workspace | None = None, redraw: int = 0) -> Scene:
    """``n`` random library objects side by side in ``ws``, none overlapping before the drop."""
    rng = _rng(seed, redraw)
    names = library.names()
    objs = [library.get(names[int(i)]) for i in rng.integers(len(names), size=n)]
    try:
        placed, ws = place_growing(objs, ws or Workspace(), rng, entry="clutter",
                                   bounds=_bounds(ws))
    except PlacementError as exc:
        raise UnplaceableDraw(f"clutter:{n}", "scene", f"{exc} (try fewer objects)") from None
    return Scene(f"clutter:{n}", seed, tuple(placed), workspace=ws)


COMPLEX_HALF_SIZE = (0.12, 0.16)
"""Half-size (x, y) of the complex scenes' cluster region [m], clipped to the placement
region."""


def complex_scene(k: int, region: Workspace | None = None, redraw: int = 0,
                  layout: int = 0) -> Scene:
    """complex-k: a tight cluster, some objects dropped on top of others (occlusion), centred
    in ``region`` (default :class:`Workspace()`); ``layout`` > 0 lays the same objects out
    anew (layout 0 is the fixed scene), ``redraw`` > 0 too (used when a layout settles on the
    robot)."""
    n, seed = COMPLEX[k]
    rng = np.random.default_rng(seed)
    names = [m for m in library.names() if m != "heavy"]
    objs = [library.get(names[int(i)]) for i in rng.integers(len(names), size=n)]
    if layout:
        rng = np.random.default_rng([seed, layout, redraw])
    elif redraw:
        rng = _rng(seed, redraw)
    n_floor = int(math.ceil(0.75 * n))
    region = region or Workspace()
    (rx, ry), half = region.center, COMPLEX_HALF_SIZE
    hx = min(half[0], 0.5 * (region.x[1] - region.x[0]))
    hy = min(half[1], 0.5 * (region.y[1] - region.y[0]))
    ws = Workspace((round(rx - hx, 6), round(rx + hx, 6)), (round(ry - hy, 6), round(ry + hy, 6)))
    floor, ws, n_floor = _complex_floor(objs, n_floor, ws, rng, _bounds(region))
    cx, cy = ws.center
    floor_top = top = max(p.z_range()[1] for p in floor) + 0.01
    above: list[Placement] = []
    for i, obj in enumerate(objs[n_floor:]):
        xy = rng.uniform([cx - 0.08, cy - 0.1], [cx + 0.08, cy + 0.1])
        p = Placement(obj, (float(xy[0]), float(xy[1]), top),
                      (0.0, 0.0, float(rng.uniform(-math.pi, math.pi))),
                      f"complex[{n_floor + i}]")
        moved = None
        if top > floor_top and p.z_range()[1] > PILE_MAX_HEIGHT:  # not onto the waiting hand
            moved = beside(p, above, (cx, cy), rng, floor_top, reach=min(0.1, hx, hy),
                           max_top=PILE_MAX_HEIGHT)
        above.append(moved or p)
        if moved is None:
            top = p.z_range()[1] + 0.01
    corral = None
    if redraw and _bounds(region) is not None:  # a small region: keep the heap on it
        corral = _walls_around(floor, region)
    return Scene(f"complex-{k}:{layout}" if layout else f"complex-{k}", seed,
                 tuple(floor + above), workspace=ws, corral=corral)


def _walls_around(placed: list[Placement], region: Workspace) -> tuple[float, ...]:
    """(x, y, half_x, half_y) [m] of temporary walls around ``placed``'s outlines and the
    centres' ``region``, 1 cm clear of both: what tumbles off the heap while it settles stays
    on the region (a redraw of a complex scene whose objects settled on the robot)."""
    xy = np.vstack([p.polygon for p in placed]
                   + [np.array([[region.x[0], region.y[0]], [region.x[1], region.y[1]]])])
    lo, hi = xy.min(axis=0) - 0.01, xy.max(axis=0) + 0.01
    c, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    return (round(float(c[0]), 6), round(float(c[1]), 6), round(float(half[0]), 6),
            round(float(half[1]), 6))


PILE_CORRAL = 0.1
"""Half-size of the pile's temporary walls [m] (at most half the placement region's width)."""


def _bounds(region: Workspace | None) -> Workspace | None:
    """The limit a placement region sets to growing layouts: none for the default region
    (whose layouts may grow, as they always did), else the region itself."""
    return None if region is None or region == Workspace() else region


def _complex_floor(objs: list, n_floor: int, ws: Workspace, rng: np.random.Generator,
                   bounds: Workspace | None) -> tuple[list[Placement], Workspace, int]:
    """The complex scene's objects side by side on the surface; in a bounded region, those
    that do not fit go onto the pile above instead (one more each try)."""
    state = rng.bit_generator.state
    while True:
        try:
            floor, grown = place_growing(objs[:n_floor], ws, rng, margin=0.0, entry="complex",
                                         bounds=bounds)
            return floor, grown, n_floor
        except PlacementError:
            if bounds is None or n_floor <= 1:
                raise
            n_floor -= 1
            rng.bit_generator.state = state


def _round(rng: np.random.Generator) -> list:
    return [library.get(ROUND_OBJECTS[int(i)])
            for i in rng.choice(len(ROUND_OBJECTS), size=5, replace=False)]


def pile(k: int = 0, region: Workspace | None = None, redraw: int = 0) -> Scene:
    """Pile round ``k``: 5 objects dropped in a heap at the centre of ``region`` (default
    :class:`Workspace()`), inside temporary walls (removed before the final settle, as in
    VGN)."""
    rng = _rng(2000 + k, redraw)
    objs = _round(rng)
    region = region or Workspace()
    c = region.center
    half = min(PILE_CORRAL, 0.5 * (region.x[1] - region.x[0]), 0.5 * (region.y[1] - region.y[0]))
    return Scene(f"pile:{k}", k, tuple(place_pile(objs, c, rng, radius=0.03, reach=half)),
                 workspace=region, corral=(c[0], c[1], half))


def packed(k: int = 0, region: Workspace | None = None, redraw: int = 0) -> Scene:
    """Packed round ``k``: 5 upright objects side by side in a small square at the centre of
    ``region`` (default :class:`Workspace()`)."""
    rng = _rng(3000 + k, redraw)
    objs = _round(rng)
    cx, cy = (region or Workspace()).center
    ws = Workspace((cx - 0.07, cx + 0.07), (cy - 0.07, cy + 0.07))
    placed, ws = place_growing(objs, ws, rng, margin=0.003, entry="packed", max_grow=10,
                               bounds=_bounds(region))
    return Scene(f"packed:{k}", k, tuple(placed), workspace=ws)
