"""#13: rim and handle grasps on a decomposed mesh mug succeed like on the library mug.

The grasps are computed from the mugs' known geometry (:mod:`ega.execution.known_grasps`) and
executed on ``rx60_parallel`` (PG70, 68 mm) as ``ega grasp-test`` does: the mug at the
workspace centre, one :class:`GraspExecutor` attempt, the sensed label and the simulator's
ground truth. The mesh mug is :func:`ega.testing.solids.mug` (76 mm wide, 90 mm tall, 5 mm
wall, like the library's) written to an STL and loaded with a CoACD decomposition; with
``decompose=None`` it is the convex hull of each part (the body has no cavity).

Neither mug's body can be encompassed (76 mm > 68 mm), so the handle-side grasp is one on
the handle: top-down, the fingers closing across its 12 mm outer part.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ega.errors import EgaError
from ega.execution import AttemptResult, GraspExecutor, Outcome, Truth, robot_world
from ega.execution.known_grasps import (
    handle_grasp,
    reachable,
    rim_grasp,
    top_grasp,
    workspace_scene,
)
from ega.sim import build_world, library
from ega.sim.decompose import DEFAULT_PARAMS, DecomposeParams
from ega.sim.meshes import mesh_object
from ega.sim.objects import ObjectDef
from ega.sim.scene import Placement, Scene
from ega.testing import solids

FAST = DecomposeParams(threshold=0.2, max_pieces=8, resolution=300)
"""Low-resolution CoACD (as in tests/sim/test_decompose.py): ~2 s, 9 pieces."""
MASS = 0.30
"""The library mug's mass, given to the mesh mugs too [kg]."""
MESH_AXIS_X = solids.MUG_RADIUS - (solids.MUG_RADIUS + 0.066) / 2
"""The cup's axis in the mesh mug's frame (centred on the bounding box, which the handle
widens to +x up to 66 mm from the axis) [m]."""
LIB_WALL, LIB_RADIUS = 0.005, 0.038
"""The library mug's wall and outer radius (library._mug) [m]."""
LIB_GRIP = (0.066, 0.0, 0.05)
"""A point on the library mug's vertical grip (library._mug: ``handle(0.036, 0.02, 0.07,
0.03, 0.006)``: the grip capsule at x = 36 + 30 mm, z 20–70 mm), mug frame [m]."""
MESH_GRIP = (MESH_AXIS_X + solids.MUG_RADIUS - 0.003 + 0.025, 0.0, 0.05)
"""The mesh mug's handle at its outermost (solids.mug: half a torus of radius 25 mm centred
3 mm inside the wall at z = 50 mm), mesh frame [m]."""
HANDLE_THICKNESS = 0.012
"""Both handles are 12 mm thick (tube radius 6 mm) [m]."""
TURNS = (0.0, math.pi)
"""Turns about Z_TCP that keep a pinch or a handle grasp the same (a quarter turn would
close along the wall or the handle)."""


@pytest.fixture(scope="module")
def mug_stl(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("meshes") / "mug.stl"
    solids.mug().export(path)
    return path


@pytest.fixture(scope="module")
def decomposed(mug_stl) -> ObjectDef:
    mug = mesh_object(mug_stl, mass=MASS, decompose=FAST)
    assert len(mug.pieces) > 2 and len(mug.visual) == 1  # really decomposed
    return mug


@pytest.fixture(scope="module")
def hulled(mug_stl) -> ObjectDef:
    mug = mesh_object(mug_stl, mass=MASS, decompose=None)
    assert len(mug.pieces) == 2  # body and handle, one hull each
    return mug


def _mug(which: str, request) -> tuple[ObjectDef, tuple[float, float], float, float]:
    """(object, axis x-y in its frame [m], wall [m], outer radius [m]) of ``which`` mug."""
    if which == "library":
        return library.get("mug"), (0.0, 0.0), LIB_WALL, LIB_RADIUS
    return (request.getfixturevalue(which), (MESH_AXIS_X, 0.0), solids.MUG_WALL,
            solids.MUG_RADIUS)


def _attempt(rx60, obj: ObjectDef, grasp_of, yaw: float = 0.0) -> AttemptResult:
    """Place ``obj`` at the workspace centre turned by ``yaw`` [rad], compute the grasp with
    ``grasp_of(placed, surface_height)`` and execute it once."""
    c = 0.5 * np.sum(np.asarray(rx60.workspace, float), axis=0)
    scene = workspace_scene(rx60.workspace, ((obj, c[0], c[1], yaw),), "mug-grasp")
    world, robot = robot_world(rx60, scene)
    try:
        grasp = grasp_of(world.objects[0], world.scene.surface_height)
        tcp = reachable(rx60, grasp.tcp, TURNS)
        return GraspExecutor(robot).execute(tcp, grasp.aperture)
    finally:
        world.close()


def _rim(rx60, obj, axis_xy, wall, radius, angle) -> AttemptResult:
    """A rim pinch at azimuth ``angle`` [rad] (0: towards the handle, +x)."""
    return _attempt(rx60, obj, lambda placed, surface: rim_grasp(
        placed, rx60.capabilities, angle, wall, surface, axis_xy=axis_xy, radius=radius))


def _held(res: AttemptResult) -> bool:
    return res.label is Outcome.SUCCESSFUL and res.ground_truth.truth is Truth.HELD


# --- (a) the rim pinch -------------------------------------------------------------------------

@pytest.mark.parametrize("which", ["library", "decomposed"])
@pytest.mark.parametrize("angle", [math.pi, math.pi / 2], ids=["opposite-handle", "side"])
def test_a_rim_pinch_holds_the_mug(rx60, request, which, angle):
    """The pinch on the wall away from the handle (towards the robot) and on its side lifts
    the mug: held, sensed successful, the pads closed on one wall (not on the whole body)."""
    obj, axis_xy, wall, radius = _mug(which, request)
    res = _rim(rx60, obj, axis_xy, wall, radius, angle)
    assert _held(res), (res.label, res.reason, res.ground_truth)
    assert res.ground_truth.lift_height > 0.08
    assert wall < res.apertures["closed"] < 0.02, res.apertures


@pytest.mark.parametrize("which", ["library", "decomposed"])
def test_a_rim_pinch_on_the_handle_side_hits_the_handle(rx60, request, which):
    """At the handle's azimuth the outer finger (its pad 50 mm from the axis, going down to
    50 mm high) comes down on the handle's upper part (the library's upper arm spans 30–72 mm
    out at 64–76 mm high; the mesh's torus passes 50 mm out at 70 mm high): a collision on
    the approach, sensed and true, on both mugs."""
    obj, axis_xy, wall, radius = _mug(which, request)
    res = _rim(rx60, obj, axis_xy, wall, radius, 0.0)
    assert res.label is Outcome.COLLISION and res.ground_truth.truth is Truth.COLLISION, \
        (res.label, res.reason, res.ground_truth)
    assert "in phase 'approach'" in res.reason and "close" not in res.timings, res.reason


@pytest.mark.parametrize("angle", [math.pi, math.pi / 2], ids=["opposite-handle", "side"])
def test_without_decomposition_the_inner_finger_lands_on_the_hull(rx60, hulled, angle):
    """``decompose = false``: the body is its convex hull, solid up to the rim, so the finger
    that should go into the cavity (20 mm from the axis) meets the hull's top: a collision
    on the approach, sensed and true, nothing closed on or lifted."""
    res = _rim(rx60, hulled, (MESH_AXIS_X, 0.0), solids.MUG_WALL, solids.MUG_RADIUS, angle)
    assert res.label is Outcome.COLLISION and res.ground_truth.truth is Truth.COLLISION, \
        (res.label, res.reason, res.ground_truth)
    assert "in phase 'approach'" in res.reason and "close" not in res.timings, res.reason
    assert res.ground_truth.lifted_object is None and res.ground_truth.lift_height < 0.005


@pytest.mark.slow
def test_with_the_default_decomposition_the_wall_pinches_like_the_library_mug(
        rx60, mug_stl):
    """With CoACD's default parameters (22 pieces, ~8 s) the pads close on the mesh mug's wall
    within 2.5 mm of where they close on the library mug's (the low-resolution ``FAST``
    pieces thicken the 5 mm wall to 9–13 mm at the pinch)."""
    fine = mesh_object(mug_stl, mass=MASS, decompose=DEFAULT_PARAMS)
    lib = library.get("mug")
    for angle in (math.pi, math.pi / 2, -math.pi / 2):
        ref = _rim(rx60, lib, (0.0, 0.0), LIB_WALL, LIB_RADIUS, angle)
        res = _rim(rx60, fine, (MESH_AXIS_X, 0.0), solids.MUG_WALL, solids.MUG_RADIUS, angle)
        assert _held(ref) and _held(res), (angle, res.label, res.reason, res.ground_truth)
        assert abs(res.apertures["closed"] - ref.apertures["closed"]) < 0.0025, \
            (angle, res.apertures, ref.apertures)


# --- (b) the handle side -----------------------------------------------------------------------

@pytest.mark.parametrize("which", ["library", "decomposed"])
def test_the_body_is_too_wide_to_encompass(rx60, request, which):
    """A 68 mm hand cannot close across the 76 mm body whichever way the handle points: the
    reference top-down encompassing grasp refuses both mugs."""
    obj = _mug(which, request)[0]
    world = build_world(Scene("mug", placements=(Placement(obj, (0.5, 0.0, 0.0)),)))
    try:
        with pytest.raises(EgaError, match=r"is 76 mm wide at its narrowest; the hand opens "
                                           r"68 mm"):
            top_grasp(world.objects[0], rx60.capabilities, world.scene.surface_height)
    finally:
        world.close()


@pytest.mark.parametrize("which", ["library", "decomposed"])
@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, math.pi], ids=["away", "left", "towards"])
def test_a_grasp_across_the_handle_holds_the_mug(rx60, request, which, yaw):
    """Top-down, the fingers closing across the handle's outer part, with the handle pointing
    away from the robot, to its left and towards it: held and sensed successful, the pads
    closed on the 12 mm handle."""
    obj, axis_xy = _mug(which, request)[:2]
    grip = LIB_GRIP if which == "library" else MESH_GRIP
    res = _attempt(rx60, obj, lambda placed, surface: handle_grasp(
        placed, rx60.capabilities, grip, HANDLE_THICKNESS, axis_xy, surface), yaw)
    assert _held(res), (res.label, res.reason, res.ground_truth)
    assert res.ground_truth.lift_height > 0.08
    assert abs(res.apertures["closed"] - HANDLE_THICKNESS) < 0.003, res.apertures
