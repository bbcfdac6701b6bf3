"""The drop zone is a bin: walls around its footprint that the planner knows as surfaces, and
that keep what the hand releases near its edge inside (without them, objects released on
ARMAR-III's counter corner rolled off onto the floor)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ega.behaviour.exploration import surfaces_of
from ega.embodiments.armar3_hand import Armar3Hand
from ega.execution import robot_world
from ega.execution.robot import BIN_HEIGHT, drop_bin
from ega.sim import Placement, Scene, library
from ega.sim.builder import bin_wall_names
from ega.sim.embodiment import in_drop_zone


def test_an_empty_zone_has_no_bin():
    assert drop_bin(np.zeros((2, 3))) is None
    assert drop_bin(np.array([[0.0, 0.0, 0.0], [0.2, 0.3, 0.1]])) == (0.0, 0.0, 0.2, 0.3, 0.0,
                                                                      BIN_HEIGHT)


def test_the_bin_stands_around_the_drop_zone_and_is_a_surface(rx60):
    world, robot = robot_world(rx60, Scene("empty", 0, ()))
    zone = robot.interface.drop_zone
    ids = [mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in bin_wall_names()]
    assert min(ids) >= 0 and set(ids) <= set(world.surface_geom_ids)
    walls = world.data.geom_xpos[ids]
    centre = zone[:, :2].mean(axis=0)
    assert np.all(np.abs(walls[:, :2] - centre) <= (zone[1, :2] - zone[0, :2]) / 2 + 0.01)
    tops = walls[:, 2] + world.model.geom_size[ids, 2]
    np.testing.assert_allclose(tops, zone[0, 2] + BIN_HEIGHT)
    assert len(surfaces_of(world)) == 1 + len(ids)  # the floor and the four walls
    world.close()


@pytest.mark.parametrize("embodiment", ["rx60", "armar3"])
def test_an_object_released_near_the_edge_stays_in_the_bin(rx60, embodiment):
    """A can lying on its side, dropped 5 cm above the zone, 3 cm inside its edge and rolling
    outwards at 0.4 m/s, stays in the zone: it stops against the wall (without the walls it
    rolled out, off ARMAR-III's counter onto the floor)."""
    emb = rx60 if embodiment == "rx60" else Armar3Hand()
    world, robot = robot_world(emb, Scene("empty", 0, ()))
    zone = robot.interface.drop_zone
    world.close()
    can = library.get("can")
    lying = (np.pi / 2, 0.0, 0.0)  # its axis along y: it rolls along x
    radius = float(np.abs(can.hull_points[:, :2]).max())
    x = zone[0, 0] + 0.03 + radius
    y = float(zone[:, 1].mean())
    world, robot = robot_world(emb, Scene("drop", 0, (Placement(can, (x, y, 0.0), lying),)),
                               settle=False)
    obj = world.objects[0]
    joint = world.model.body_jntadr[obj.body_id]
    adr, vel = world.model.jnt_qposadr[joint], world.model.jnt_dofadr[joint]
    # the world's own coordinates (robot_world moves a resolved scene onto its placement)
    world.data.qpos[adr:adr + 3] = (x, y, zone[0, 2] + 0.01 + radius + 0.05)
    world.data.qvel[vel:vel + 3] = (-0.4, 0.0, 0.0)  # towards the zone's near edge
    mujoco.mj_forward(world.model, world.data)
    world.step(2000)  # 4 s
    p = obj.pose()[:3, 3]
    assert in_drop_zone(p, zone)[0], (p, zone)
    world.close()
