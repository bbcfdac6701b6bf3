"""Grasp execution in simulation and outcome sensing, for any :class:`SimulatedEmbodiment`.

- :func:`robot_world` — a scene with the embodiment's robot attached, bound as a
  :class:`SimRobot`;
- :class:`GraspExecutor` — approach, close (open), lift, hold, carry, release, home; the
  paper's sensed label and the simulator's ground truth in an :class:`AttemptResult`;
- :func:`top_grasp` — a grasp computed from an object's known geometry (smoke tests);
- :mod:`ega.robot.trajectory` — time-parameterisation within joint speed limits.
"""

from ega.execution.executor import ExecutionConfig, GraspExecutor
from ega.execution.ftmonitor import DEFAULT_THRESHOLDS, CollisionThresholds, FTMonitor
from ega.execution.known_grasps import top_grasp
from ega.execution.outcome import AttemptResult, GroundTruth, Outcome, Truth
from ega.execution.robot import SimRobot, robot_world
from ega.robot.trajectory import MotionLimits, TimedPath, time_parameterise

__all__ = [
    "DEFAULT_THRESHOLDS", "AttemptResult", "CollisionThresholds", "ExecutionConfig",
    "FTMonitor", "GraspExecutor", "GroundTruth", "MotionLimits", "Outcome", "SimRobot",
    "TimedPath", "Truth", "robot_world", "time_parameterise", "top_grasp",
]
