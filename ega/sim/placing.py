"""Drawing object placements: side by side without overlap, packed, or in a pile."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ega.errors import EgaError, InputError
from ega.sim.objects import ObjectDef
from ega.sim.scene import Placement, Workspace


class PlacementError(EgaError, ValueError):
    """Could not place the objects without overlap."""


class UnplaceableDraw(InputError):
    """A drawn preset (``clutter:N``) whose objects of this draw do not fit its region; another
    draw (``redraw``) may fit."""


def _free(candidate: Placement, placed: Sequence[Placement], margin: float) -> bool:
    return not any(candidate.overlaps(p, margin) for p in placed)


def place_side_by_side(objects: Sequence[ObjectDef], workspace: Workspace,
                       rng: np.random.Generator, existing: Sequence[Placement] = (),
                       margin: float = 0.01, entry: str = "random", tries: int = 400
                       ) -> list[Placement]:
    """Upright objects at random positions and yaws in ``workspace``, none overlapping
    (``margin`` [m] between footprints), nor overlapping ``existing``; largest first."""
    placed = list(existing)
    out: list[Placement | None] = [None] * len(objects)
    order = sorted(range(len(objects)), key=lambda i: -float(np.max(objects[i].size[:2])))
    for i in order:
        for _ in range(tries):
            xy = rng.uniform([workspace.x[0], workspace.y[0]], [workspace.x[1], workspace.y[1]])
            cand = Placement(objects[i], (float(xy[0]), float(xy[1]), 0.0),
                             (0.0, 0.0, float(rng.uniform(-math.pi, math.pi))), f"{entry}[{i}]")
            if _free(cand, placed, margin):
                placed.append(cand)
                out[i] = cand
                break
        else:
            raise PlacementError(f"could not place {objects[i].name!r} without overlap")
    return [p for p in out if p is not None]


def place_growing(objects: Sequence[ObjectDef], workspace: Workspace, rng: np.random.Generator,
                  existing: Sequence[Placement] = (), margin: float = 0.01,
                  entry: str = "random", max_grow: int = 4, bounds: Workspace | None = None
                  ) -> tuple[list[Placement], Workspace]:
    """As :func:`place_side_by_side`, enlarging the workspace by 15 % (at most ``max_grow``
    times, never beyond ``bounds`` when given) until all fit."""
    ws = workspace
    for _ in range(max_grow + 1):
        try:
            return place_side_by_side(objects, ws, rng, existing, margin, entry), ws
        except PlacementError:
            cx, cy = ws.center
            hx, hy = 0.575 * (ws.x[1] - ws.x[0]), 0.575 * (ws.y[1] - ws.y[0])
            grown = Workspace((cx - hx, cx + hx), (cy - hy, cy + hy))
            if bounds is not None:
                grown = Workspace((max(grown.x[0], bounds.x[0]), min(grown.x[1], bounds.x[1])),
                                  (max(grown.y[0], bounds.y[0]), min(grown.y[1], bounds.y[1])))
                if grown == ws:
                    break
            ws = grown
    where = "" if bounds is None else " inside the placement region"
    raise PlacementError(f"could not place {len(objects)} objects without overlap{where}")


PILE_MAX_HEIGHT = 0.22
"""Objects of a pile start below this height above the surface [m]: a robot's hand waits above
the work surface (the RX60's at 0.32 m), and a heap dropped onto it scatters."""


def place_pile(objects: Sequence[ObjectDef], center: tuple[float, float],
               rng: np.random.Generator, radius: float = 0.04, gap: float = 0.01,
               entry: str = "pile", max_height: float = PILE_MAX_HEIGHT,
               reach: float = 0.12) -> list[Placement]:
    """A heap: random orientations within ``radius`` [m] of ``center``, stacked in height so
    nothing overlaps before the drop (each starts ``gap`` [m] above the one below). An object
    that would reach above ``max_height`` [m] is dropped beside the heap instead, at most
    ``reach`` [m] from ``center`` (:func:`beside`)."""
    out: list[Placement] = []
    z = 0.0
    for i, obj in enumerate(objects):
        rpy = tuple(float(a) for a in rng.uniform(-math.pi, math.pi, 3))
        r, phi = radius * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        p = Placement(obj, (center[0] + r * math.cos(phi), center[1] + r * math.sin(phi), z),
                      rpy, f"{entry}[{i}]")  # type: ignore[arg-type]
        while any(p.overlaps(o, margin=0.0) for o in out):  # one dropped beside, in the way
            p = Placement(p.obj, (p.position[0], p.position[1], p.position[2] + gap), p.rpy,
                          p.entry)
        moved = beside(p, out, center, rng, 0.0, reach, max_top=max_height) \
            if z > 0 and p.z_range()[1] > max_height else None
        out.append(moved or p)
        if moved is None:
            z = p.z_range()[1] + gap
    return out


def beside(p: Placement, placed: Sequence[Placement], center: tuple[float, float],
           rng: np.random.Generator, z: float, reach: float = 0.12, tries: int = 40,
           max_top: float = math.inf, step: float = 0.02) -> Placement | None:
    """``p`` moved to a random spot up to ``reach`` [m] from ``center``, at the lowest height
    from ``z`` [m] up (in ``step``s) where it overlaps nothing ``placed`` and its top stays
    below ``max_top`` [m]; None when ``tries`` spots all fail."""
    for k in range(tries):
        d = reach * (0.3 + 0.7 * (k + 1) / tries)
        a = rng.uniform(0, 2 * math.pi)
        xy = (center[0] + d * math.cos(a), center[1] + d * math.sin(a))
        h = z
        while True:
            q = Placement(p.obj, (xy[0], xy[1], h), p.rpy, p.entry)
            if q.z_range()[1] > max_top and h > z:
                break
            if not any(q.overlaps(o) for o in placed):
                return q
            h += step
            if not math.isfinite(max_top) and h > z + 10 * step:
                break
    return None
