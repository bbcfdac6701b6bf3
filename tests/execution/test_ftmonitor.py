"""The F/T gravity model, the payload estimate and the collision thresholds."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ega.execution import DEFAULT_THRESHOLDS, GraspExecutor, top_grasp


def test_at_rest_the_sensor_reads_gravity_alone_in_any_orientation(rx60, world_with):
    world, robot = world_with()
    kin = rx60.kinematics
    ex = GraspExecutor(robot)
    rng = np.random.default_rng(4)
    done = 0
    for q in kin.random_configuration(rng, 30):
        if kin.self_collision(q) or kin.fk(q)[2, 3] < 0.25:
            continue
        world.reset()
        world.data.qpos[robot.arm_qpos] = q
        robot.command_arm(q)
        mujoco.mj_forward(world.model, world.data)
        ex.runner.run(None, 0.5)
        ex.monitor.reset_filter()
        f, t = ex.monitor.residual("free")
        assert f < 0.05 and t < 0.005, (q, f, t)
        done += 1
    assert done >= 5


def test_payload_is_estimated_and_thresholds_scale_with_it(rx60, world_with):
    world, robot = world_with("can")
    g = top_grasp(world.objects[0], rx60.capabilities)
    ex = GraspExecutor(robot)
    res = ex.execute(g.tcp, g.aperture)
    assert res.label.value == "successful"
    assert abs(ex.monitor.payload_mass - world.objects[0].mass) < 0.02
    f_free, _ = ex.monitor.limits("free")
    f_held, _ = ex.monitor.limits("held")
    m_tool = robot.interface.tool_mass
    assert f_free == DEFAULT_THRESHOLDS.force
    assert abs(f_held - DEFAULT_THRESHOLDS.payload_force * (m_tool + 0.35) / m_tool) < 0.1


def test_the_held_torque_threshold_grows_with_the_payload_lever_arm(rx60, world_with):
    world, robot = world_with("can")
    g = top_grasp(world.objects[0], rx60.capabilities)
    ex = GraspExecutor(robot)
    assert ex.execute(g.tcp, g.aperture).label.value == "successful"
    mon = ex.monitor
    m_tool, th = robot.interface.tool_mass, DEFAULT_THRESHOLDS
    base = th.payload_torque * (m_tool + mon.payload_mass) / m_tool
    _, t_held = mon.limits("held")
    assert t_held == pytest.approx(base + th.lever_torque * mon.payload_lever_torque())
    # a can grasped on its axis hangs with a short lever; move its centre of mass 10 cm out
    short = mon.payload_lever_torque()
    assert short < 0.1 * mon.payload_mass * 9.81
    up = mon._up()
    side = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
    mon.payload_com = mon.payload_com + 0.1 * side / np.linalg.norm(side)
    assert mon.payload_lever_torque() > short + 0.05 * mon.payload_mass * 9.81
    assert mon.limits("held")[1] > t_held


def test_tool_mass_and_com_come_from_the_model(rx60):
    sim = rx60.simulation()
    assert abs(sim.tool_mass - 1.4) < 1e-9
    assert abs(sim.tool_com[2] - 0.0574) < 1e-3 and np.allclose(sim.tool_com[:2], 0, atol=1e-9)
