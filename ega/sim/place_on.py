"""Put a resolved scene onto an embodiment's own work surface (a counter) and region.

An embodiment that works at a table of its own (``SimulationInterface.table``) gives the
region its objects must lie in (``SimulationInterface.placement``). Presets draw their objects
inside that region directly (``load_scene(..., workspace=region)``); a scene resolved for
another region (a scene file, or a preset loaded without it) is translated so that its
workspace centre lands on the region's centre. Heights are relative to the surface
(:attr:`Placement.position`), so nothing else changes.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ega.sim.scene import Placement, Scene, TableConfig, Workspace

SAME_REGION_TOL = 1e-6
"""Two regions whose ranges differ by less than this are the same [m]."""


def same_region(a: Workspace, b: Workspace) -> bool:
    """True when ``a`` and ``b`` cover the same x and y ranges (within 1 µm)."""
    return bool(np.allclose([*a.x, *a.y], [*b.x, *b.y], atol=SAME_REGION_TOL, rtol=0.0))


def translate(scene: Scene, dx: float, dy: float) -> Scene:
    """``scene`` with every placement, its workspace and its corral moved by (dx, dy) [m]."""
    placements = tuple(dataclasses.replace(p, position=(p.position[0] + dx, p.position[1] + dy,
                                                        p.position[2]))
                       for p in scene.placements)
    ws = scene.workspace
    moved = Workspace((ws.x[0] + dx, ws.x[1] + dx), (ws.y[0] + dy, ws.y[1] + dy))
    corral = None if scene.corral is None else \
        (scene.corral[0] + dx, scene.corral[1] + dy, *scene.corral[2:])
    return dataclasses.replace(scene, placements=placements, workspace=moved, corral=corral)


def place_on(scene: Scene, table: TableConfig | None, region: Workspace | None) -> Scene:
    """``scene`` on ``table`` (None: keep the scene's own) with its objects in ``region``
    (None: where they are). A scene laid out in ``region``, or whose objects all lie in it
    already, is not moved."""
    out = scene if table is None else dataclasses.replace(scene, table=table)
    if region is None or same_region(scene.workspace, region) or \
            not outside(scene.placements, region):
        return out
    (cx, cy), (sx, sy) = region.center, scene.workspace.center
    return translate(out, cx - sx, cy - sy)


def region_of_box(box: np.ndarray) -> Workspace:
    """The x, y ranges of a (2, 3) world box [min, max] [m] as a :class:`Workspace`."""
    lo, hi = np.asarray(box, float)
    return Workspace((float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1])))


def outside(placements: tuple[Placement, ...] | list[Placement], region: Workspace,
            tol: float = 1e-6) -> list[Placement]:
    """The placements whose (x, y) lies outside ``region`` (by more than ``tol`` [m])."""
    return [p for p in placements
            if not (region.x[0] - tol <= p.position[0] <= region.x[1] + tol
                    and region.y[0] - tol <= p.position[1] <= region.y[1] + tol)]
