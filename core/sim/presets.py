"""Named scenes, usable wherever a scene file is expected, and :func:`load_scene`.

- ``default`` — four well-separated objects (cup, box, can, bowl).
- ``single:<object>[@K]`` — one library object; pose index K varies position and yaw
  (K = 0: workspace centre, yaw 0; every third K lays a non-hollow object on its side).
- ``clutter:<N>`` — N random library objects side by side (seed from ``--seed``, default 0).
- ``complex-1`` … ``complex-5`` — 8–12 objects with heavy occlusion, fixed seeds.
- ``pile[:K]`` / ``packed[:K]`` — VGN-style round K of 5 objects: dropped in a heap / upright
  side by side.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ega.errors import InputError, UnknownNameError
from ega.sim import library
from ega.sim.placing import PlacementError, place_growing, place_pile
from ega.sim.scene import Placement, Scene, Workspace

PRESET_FORMS = ["default", "single:<object>[@K]", "clutter:<N>", "complex-1", "complex-2",
                "complex-3", "complex-4", "complex-5", "pile[:K]", "packed[:K]"]
ROUND_OBJECTS = ["cup", "cup_small", "mug", "bowl", "box_small", "box_medium", "can", "tape",
                 "block", "block_long", "bar"]
"""Objects drawn for pile and packed rounds (small enough to heap up)."""
COMPLEX = {1: (8, 101), 2: (9, 102), 3: (10, 103), 4: (11, 104), 5: (12, 105)}
"""complex-k: (number of objects, seed)."""


def preset_names() -> list[str]:
    """The preset forms, as shown in error messages."""
    return list(PRESET_FORMS)


def load_scene(spec: str | Path, *, seed: int | None = None, pose: int | None = None) -> Scene:
    """A scene from a TOML file path or a preset name (see the module docstring).

    ``seed`` overrides the scene's seed (file, ``clutter``, ``pile``, ``packed``); ``pose``
    the pose index of ``single:<object>``.
    """
    text = str(spec)
    if isinstance(spec, Path) or text.endswith(".toml") or Path(text).is_file():
        from ega.sim.scene_file import parse_scene_file

        return parse_scene_file(text, seed)
    name, _, arg = text.partition(":")
    if name == "default" and not arg:
        return _default(seed or 0)
    if name == "single" and arg:
        obj, _, k_text = arg.partition("@")
        return single(obj, _int(text, k_text, "pose index") if k_text else (pose or 0))
    if name == "clutter" and arg:
        return clutter(_int(text, arg, "number of objects"), seed or 0)
    if name.startswith("complex-") and not arg and name[8:].isdigit() and \
            int(name[8:]) in COMPLEX:
        return complex_scene(int(name[8:]))
    if name in ("pile", "packed"):
        rnd = _int(text, arg, "round") if arg else 0
        rnd = rnd if seed is None else seed
        return pile(rnd) if name == "pile" else packed(rnd)
    raise UnknownNameError("scene", text, PRESET_FORMS + ["<file>.toml"])


def _int(text: str, value: str, what: str) -> int:
    if not value.isdigit():
        raise InputError(text, "scene", f"expected a non-negative integer {what}, got {value!r}")
    return int(value)


def _default(seed: int) -> Scene:
    layout = [("cup", 0.43, 0.12, 0.3), ("box_medium", 0.58, -0.10, 0.5),
              ("can", 0.42, -0.12, 0.0), ("bowl", 0.60, 0.12, 0.0)]
    placements = tuple(Placement(library.get(n), (x, y, 0.0), (0.0, 0.0, yaw), f"default[{i}]")
                       for i, (n, x, y, yaw) in enumerate(layout))
    return Scene("default", seed, placements)


def single(name: str, pose: int = 0) -> Scene:
    """One library object in pose variation ``pose`` (0: centred, upright, yaw 0)."""
    obj = library.get(name)
    ws = Workspace()
    cx, cy = ws.center
    if pose == 0:
        p = Placement(obj, (cx, cy, 0.0), (0.0, 0.0, 0.0), "single")
    else:
        rng = np.random.default_rng(1000 + pose)
        dx, dy = rng.uniform(-0.05, 0.05, 2)
        yaw = float(rng.uniform(-math.pi, math.pi))
        roll = math.pi / 2 if pose % 3 == 2 and "hollow" not in obj.tags else 0.0
        p = Placement(obj, (cx + float(dx), cy + float(dy), 0.0), (roll, 0.0, yaw), "single")
    return Scene(f"single:{name}@{pose}", pose, (p,))


def clutter(n: int, seed: int = 0) -> Scene:
    """``n`` random library objects side by side, none overlapping before the drop."""
    rng = np.random.default_rng(seed)
    names = library.names()
    objs = [library.get(names[int(i)]) for i in rng.integers(len(names), size=n)]
    try:
        placed, ws = place_growing(objs, Workspace(), rng, entry="clutter")
    except PlacementError as exc:
        raise InputError(f"clutter:{n}", "scene", f"{exc} (try fewer objects)") from None
    return Scene(f"clutter:{n}", seed, tuple(placed), workspace=ws)


def complex_scene(k: int) -> Scene:
    """complex-k: a tight cluster, some objects dropped on top of others (occlusion)."""
    n, seed = COMPLEX[k]
    rng = np.random.default_rng(seed)
    names = [m for m in library.names() if m != "heavy"]
    objs = [library.get(names[int(i)]) for i in rng.integers(len(names), size=n)]
    n_floor = int(math.ceil(0.75 * n))
    ws = Workspace((0.38, 0.62), (-0.16, 0.16))
    floor, ws = place_growing(objs[:n_floor], ws, rng, margin=0.0, entry="complex")
    cx, cy = ws.center
    top = max(p.z_range()[1] for p in floor) + 0.01
    above = []
    for i, obj in enumerate(objs[n_floor:]):
        xy = rng.uniform([cx - 0.08, cy - 0.1], [cx + 0.08, cy + 0.1])
        p = Placement(obj, (float(xy[0]), float(xy[1]), top),
                      (0.0, 0.0, float(rng.uniform(-math.pi, math.pi))),
                      f"complex[{n_floor + i}]")
        above.append(p)
        top = p.z_range()[1] + 0.01
    return Scene(f"complex-{k}", seed, tuple(floor + above), workspace=ws)


def _round(rng: np.random.Generator) -> list:
    return [library.get(ROUND_OBJECTS[int(i)])
            for i in rng.choice(len(ROUND_OBJECTS), size=5, replace=False)]


def pile(k: int = 0) -> Scene:
    """Pile round ``k``: 5 objects dropped in a heap at the workspace centre, inside temporary
    walls (removed before the final settle, as in VGN)."""
    rng = np.random.default_rng(2000 + k)
    objs = _round(rng)
    c = Workspace().center
    return Scene(f"pile:{k}", k, tuple(place_pile(objs, c, rng, radius=0.03)),
                 corral=(c[0], c[1], 0.1))


def packed(k: int = 0) -> Scene:
    """Packed round ``k``: 5 upright objects side by side in a small square."""
    rng = np.random.default_rng(3000 + k)
    objs = _round(rng)
    cx, cy = Workspace().center
    ws = Workspace((cx - 0.07, cx + 0.07), (cy - 0.07, cy + 0.07))
    placed, ws = place_growing(objs, ws, rng, margin=0.003, entry="packed", max_grow=10)
    return Scene(f"packed:{k}", k, tuple(placed), workspace=ws)
