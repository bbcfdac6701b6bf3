"""Shared helpers of the rx60_parallel tests."""

from __future__ import annotations

import mujoco
import numpy as np

from ega.embodiments.rx60_parallel import Rx60Parallel


def rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Angle of the rotation between two rotation matrices [rad]."""
    c = (np.trace(Ra.T @ Rb) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def load_mjcf(robot: Rx60Parallel, recommended: bool = False
              ) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The robot's MJCF compiled on its own (the base fixed at the origin), with MuJoCo's
    default options or with the robot's recommended ones."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    if recommended:
        o = robot.mujoco.recommended_options
        spec.option.timestep = o["timestep"]
        spec.option.integrator = getattr(mujoco.mjtIntegrator, "mjINT_" + o["integrator"].upper())
        spec.option.cone = getattr(mujoco.mjtCone, "mjCONE_" + o["cone"].upper())
        spec.option.impratio = o["impratio"]
    model = spec.compile()
    return model, mujoco.MjData(model)


def at_home(robot: Rx60Parallel, model: mujoco.MjModel, aperture: float) -> mujoco.MjData:
    """Fresh data with the arm at and commanded to ``home`` and the jaws at ``aperture``."""
    data = mujoco.MjData(model)
    arm = [model.joint(n).qposadr[0] for n in robot.arm_joints]
    data.qpos[arm] = robot.home
    for n in robot.gripper.jaw_joints:
        data.qpos[model.joint(n).qposadr[0]] = aperture / 2
    for n, q in zip(robot.mujoco.arm_actuators, robot.home, strict=True):
        data.ctrl[model.actuator(n).id] = q
    data.ctrl[model.actuator(robot.gripper.actuator).id] = robot.gripper.preshape_ctrl(aperture)
    mujoco.mj_forward(model, data)
    return data


def sensed_aperture(robot: Rx60Parallel, data: mujoco.MjData) -> float:
    """Aperture [m] read from the two jaw ``jointpos`` sensors."""
    return robot.gripper.aperture([data.sensor(n).data[0] for n in robot.gripper.jaw_sensors])


def warnings(data: mujoco.MjData) -> dict[str, int]:
    """MuJoCo warnings raised so far, by name."""
    return {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning)
            if w.number}
