"""Scene files (TOML, see docs/scenes.md): parsing and validation with one-line errors."""

from __future__ import annotations

import glob
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ega.errors import InputError
from ega.io.jsonio import finite_number
from ega.sim import library
from ega.sim.decompose import DecomposeParams
from ega.sim.meshes import mesh_object
from ega.sim.objects import ObjectDef
from ega.sim.placing import PlacementError, place_growing
from ega.sim.rig import RigConfig
from ega.sim.scene import Placement, Scene, TableConfig, Workspace
from ega.sim.textures import LOOKS

TOP_KEYS = {"seed", "object", "random", "table", "camera", "workspace", "look"}
OBJECT_KEYS = {"library", "mesh", "name", "position", "rpy", "scale", "color", "mass", "friction",
               "decompose"}
DECOMPOSE_KEYS = {"threshold", "max_pieces", "resolution"}
RANDOM_KEYS = {"count", "from", "mass", "scale", "decompose"}
TABLE_KEYS = {"center", "size", "height", "color"}
CAMERA_KEYS = {"position", "look_at", "up", "width", "height", "focal", "baseline"}
WORKSPACE_KEYS = {"x", "y"}


class _Reader:
    """Typed access to a TOML table with errors naming the file and the entry."""

    def __init__(self, source: str, entry: str, table: Any, allowed: set[str]) -> None:
        self.source, self.entry = source, entry
        if not isinstance(table, dict):
            self.fail("", "expected a table")
        self.table = table
        for key in table:
            if key not in allowed:
                self.fail(key, f"unknown key; valid: {', '.join(sorted(allowed))}")

    def fail(self, key: str, problem: str) -> None:
        where = f"{self.entry}.{key}" if key and self.entry else (key or self.entry)
        raise InputError(self.source, where, problem)

    def number(self, key: str, default: float | None = None, positive: bool = False,
               within: tuple[float, float, str] | None = None) -> float:
        """A finite number (> 0 when ``positive``; in [lo, hi] when ``within`` = (lo, hi,
        unit): a physically sensible range, so that a typo cannot build a 1e30 kg object)."""
        v = self.table.get(key, default)
        ok = isinstance(v, int | float) and finite_number(v)
        if not ok or (positive and v <= 0):
            self.fail(key, "expected a positive number" if positive else "expected a number")
        if within is not None and not within[0] <= v <= within[1]:  # type: ignore[operator]
            self.fail(key, f"expected a number in [{within[0]:g}, {within[1]:g}] {within[2]}, "
                           f"got {v:g}")
        return float(v)  # type: ignore[arg-type]

    def vector(self, key: str, n: tuple[int, ...], default: Any = None,
               unit: bool = False, within: tuple[float, float, str] | None = None
               ) -> tuple[float, ...]:
        v = self.table.get(key, default)
        ok = isinstance(v, list | tuple) and len(v) in n and all(
            finite_number(a) for a in v)
        if ok and unit:
            ok = all(0.0 <= a <= 1.0 for a in v)
        if not ok:
            what = " or ".join(str(k) for k in n)
            self.fail(key, f"expected a list of {what} numbers" + (" in [0, 1]" if unit else ""))
        if within is not None and not all(within[0] <= a <= within[1] for a in v):
            self.fail(key, f"expected numbers in [{within[0]:g}, {within[1]:g}] {within[2]}, "
                           f"got {list(v)}")
        return tuple(float(a) for a in v)

    def vector3(self, key: str, default: Any = None, unit: bool = False
                ) -> tuple[float, float, float]:
        """:meth:`vector` of exactly three numbers."""
        x, y, z = self.vector(key, (3,), default, unit)
        return x, y, z


MASS = (0.005, 50.0, "kg")
"""Object masses a scene may give: a paper clip to a heavy box (the library's heaviest: 15 kg)."""
FRICTION = (0.01, 5.0, "")
SCALE = (1e-4, 100.0, "")
PLACE = (-10.0, 10.0, "m")
HEIGHT = (0.0, 2.0, "m")
TABLE_SIZE = (0.05, 10.0, "m")
FOCAL = (50.0, 20000.0, "px")
BASELINE = (0.005, 2.0, "m")
RIG = (-20.0, 20.0, "m")


def parse_scene_file(path: str | Path, seed: int | None = None) -> Scene:
    """Read and resolve a scene file; ``seed`` overrides the file's seed."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise InputError(source, "scene", "no such scene file")
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(source, "toml", str(exc).splitlines()[0]) from None
    top = _Reader(source, "", doc, TOP_KEYS)
    file_seed = doc.get("seed", 0)
    if not isinstance(file_seed, int) or isinstance(file_seed, bool) or file_seed < 0:
        top.fail("seed", "expected a non-negative integer")
    seed = file_seed if seed is None else seed
    table = _table(source, doc["table"]) if "table" in doc else None
    rig = _camera(source, doc["camera"]) if "camera" in doc else RigConfig()
    workspace = _workspace(source, doc["workspace"]) if "workspace" in doc else Workspace()
    entries = doc.get("object", [])
    if not isinstance(entries, list):
        top.fail("object", "expected an array of tables [[object]]")
    placements = [_object(source, path.parent, i, e) for i, e in enumerate(entries)]
    if "random" in doc:
        rng = np.random.default_rng(seed)
        placements += _random(source, path.parent, doc["random"], workspace, rng, placements)
    look = doc.get("look", "textured")
    if look not in LOOKS:
        top.fail("look", f"expected one of {', '.join(LOOKS)}, got {look!r}")
    return Scene(source, seed, tuple(placements), table, rig, workspace, look=look)


def _object(source: str, base: Path, i: int, entry: Any) -> Placement:
    r = _Reader(source, f"object[{i}]", entry, OBJECT_KEYS)
    t = r.table
    if ("library" in t) == ("mesh" in t):
        r.fail("", "expected exactly one of 'library' or 'mesh'")
    mass = r.number("mass", positive=True, within=MASS) if "mass" in t else None
    friction = r.number("friction", positive=True, within=FRICTION) if "friction" in t else None
    color = r.vector3("color", unit=True) if "color" in t else None
    if "library" in t:
        for key in ("scale", "decompose"):
            if key in t:
                r.fail(key, "only for meshes")
        name = t["library"]
        if not isinstance(name, str) or name not in library.BUILDERS:
            r.fail("library", f"unknown library object {name!r}; valid: "
                   + ", ".join(library.names()))
        obj = library.get(name)
        changes: dict[str, object] = {
            k: v for k, v in (("mass", mass), ("friction", friction), ("color", color))
            if v is not None}
        if "name" in t:
            changes["name"] = str(t["name"])
        obj = replace(obj, **changes) if changes else obj  # type: ignore[arg-type]
    else:
        if not isinstance(t["mesh"], str):
            r.fail("mesh", "expected a path (string)")
        obj = mesh_object(base / t["mesh"], scale=r.number("scale", 1.0, positive=True,
                                                           within=SCALE),
                          mass=mass or 0.1, friction=friction or 0.8,
                          color=color or (0.5, 0.5, 0.5), name=t.get("name"), source=source,
                          entry=r.entry, decompose=decompose_params(source, r.entry, t))
    pos = r.vector("position", (2, 3), within=PLACE)
    if len(pos) == 2:
        pos = (*pos, 0.0)
    if not HEIGHT[0] <= pos[2] <= HEIGHT[1]:
        r.fail("position", "expected z in [0, 2] m (height above the surface)")
    rpy = r.vector("rpy", (3,), (0.0, 0.0, 0.0))
    return Placement(obj, pos, rpy, r.entry)  # type: ignore[arg-type]


THRESHOLD = (0.01, 1.0, "")
MAX_PIECES = 256
RESOLUTION = (100, 20000)


def decompose_params(source: str, entry: str, t: dict[str, Any]) -> DecomposeParams | None:
    """The ``decompose`` field: ``true`` or absent (the defaults), ``false`` (one convex hull
    per part) or a table of :class:`DecomposeParams` fields."""
    value = t.get("decompose", True)
    if isinstance(value, bool):
        return DecomposeParams() if value else None
    if not isinstance(value, dict):
        raise InputError(source, f"{entry}.decompose", "expected true, false or a table "
                         "{ threshold = ..., max_pieces = ..., resolution = ... }")
    r = _Reader(source, f"{entry}.decompose", value, DECOMPOSE_KEYS)
    d = DecomposeParams()
    threshold = r.number("threshold", d.threshold, positive=True, within=THRESHOLD)
    ints = {}
    for key, lo, hi in (("max_pieces", 1, MAX_PIECES), ("resolution", *RESOLUTION)):
        v = value.get(key, getattr(d, key))
        if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
            r.fail(key, f"expected an integer in [{lo}, {hi}], got {v!r}")
        ints[key] = v
    return DecomposeParams(threshold, ints["max_pieces"], ints["resolution"])


def _random(source: str, base: Path, table: Any, workspace: Workspace,
            rng: np.random.Generator, existing: list[Placement]) -> list[Placement]:
    r = _Reader(source, "random", table, RANDOM_KEYS)
    count = table.get("count")
    if not isinstance(count, int) or isinstance(count, bool) or count < 0:
        r.fail("count", "expected a non-negative integer")
    pool = table.get("from", ["library"])
    if not isinstance(pool, list) or not pool or not all(isinstance(p, str) for p in pool):
        r.fail("from", "expected a list of 'library', library names or mesh globs")
    candidates: list[ObjectDef | Path] = []
    for item in pool:
        if item == "library":
            candidates += [library.get(n) for n in library.names()]
        elif item in library.BUILDERS:
            candidates.append(library.get(item))
        else:
            found = sorted(glob.glob(str(base / item)))
            if not found:
                r.fail("from", f"{item!r} is no library name and matches no file")
            candidates += [Path(f) for f in found]
    mass = r.number("mass", 0.1, positive=True, within=MASS)
    scale = r.number("scale", 1.0, positive=True, within=SCALE)
    decompose = decompose_params(source, "random", table)
    palette = library.PALETTE
    objects = []
    for _ in range(count):
        c = candidates[int(rng.integers(len(candidates)))]
        if isinstance(c, Path):
            color = palette[int(rng.integers(len(palette)))]
            c = mesh_object(c, scale=scale, mass=mass, color=color, source=source,
                            entry=f"random.from[{c.name}]", decompose=decompose)
        objects.append(c)
    try:
        placed, _ = place_growing(objects, workspace, rng, existing, entry="random",
                                  max_grow=0)
    except PlacementError as exc:
        r.fail("count", f"{exc} in the workspace")
    return placed


def _table(source: str, t: Any) -> TableConfig:
    r = _Reader(source, "table", t, TABLE_KEYS)
    d = TableConfig()
    return TableConfig(center=r.vector("center", (2,), d.center,  # type: ignore[arg-type]
                                       within=PLACE),
                       size=r.vector("size", (2,), d.size,  # type: ignore[arg-type]
                                     within=TABLE_SIZE),
                       height=r.number("height", d.height, positive=True, within=HEIGHT),
                       color=r.vector("color", (3,), d.color, unit=True))  # type: ignore


def _camera(source: str, t: Any) -> RigConfig:
    r = _Reader(source, "camera", t, CAMERA_KEYS)
    d = RigConfig()
    for key in ("width", "height"):
        v = t.get(key, getattr(d, key))
        if not isinstance(v, int) or isinstance(v, bool) or not 16 <= v <= 4096:
            r.fail(key, "expected an integer number of pixels in [16, 4096]")
    cfg = RigConfig(position=r.vector("position", (3,), d.position,  # type: ignore[arg-type]
                                      within=RIG),
                    look_at=r.vector("look_at", (3,), d.look_at,  # type: ignore[arg-type]
                                     within=RIG),
                    up=r.vector("up", (3,), d.up),  # type: ignore[arg-type]
                    width=t.get("width", d.width), height=t.get("height", d.height),
                    focal=r.number("focal", d.focal, positive=True, within=FOCAL),
                    baseline=r.number("baseline", d.baseline, positive=True, within=BASELINE))
    try:
        cfg.camera_poses()
    except ValueError as exc:
        r.fail("up", str(exc))
    return cfg


def _workspace(source: str, t: Any) -> Workspace:
    r = _Reader(source, "workspace", t, WORKSPACE_KEYS)
    d = Workspace()
    x, y = r.vector("x", (2,), d.x), r.vector("y", (2,), d.y)
    for key, v in (("x", x), ("y", y)):
        if v[0] >= v[1]:
            r.fail(key, "expected [low, high] with low < high")
    return Workspace(x, y)  # type: ignore[arg-type]
