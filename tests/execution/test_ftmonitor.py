"""The F/T gravity model, the payload estimate and the collision thresholds."""

from __future__ import annotations

import mujoco
import numpy as np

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


def test_tool_mass_and_com_come_from_the_model(rx60):
    sim = rx60.simulation()
    assert abs(sim.tool_mass - 1.4) < 1e-9
    assert abs(sim.tool_com[2] - 0.0574) < 1e-3 and np.allclose(sim.tool_com[:2], 0, atol=1e-9)
