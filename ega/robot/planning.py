"""Joint-space motion planning: OMPL RRT-Connect over a validity check, time-bounded, shortcut.

The validity check is any ``q -> bool`` (normally ``not CollisionWorld.in_collision(q)``). OMPL
objects live only inside :func:`plan_path`, so nothing of theirs is alive at interpreter exit
(their nanobind bindings otherwise print leak reports).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class PlannerOptions:
    """RRT-Connect settings."""

    timeout: float = 1.0
    """Planning time budget [s]."""
    resolution: float = 0.01
    """Motion validity checking resolution, a fraction of the state space's extent."""
    simplify_time: float = 0.2
    """Time for shortcutting the path [s]."""
    waypoints: int = 30
    """Waypoints of the returned path (after interpolation)."""
    check_straight_first: bool = True
    """Try the straight joint-space segment before planning (it often is free)."""
    seed: int = 1
    """Seed of OMPL's random generator, set before every plan (``ompl.util.RNG.setSeed``;
    each plan's samplers are created after it), so a query gives the same path whatever was
    planned before it in the process. OMPL ignores 0, so 0 is taken as 1."""


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A planned path (``path`` is (K, n) [rad], start to goal) or the reason there is none."""

    path: NDArray[np.float64] | None
    seconds: float
    reason: str = ""

    @property
    def success(self) -> bool:
        """True when a path was found."""
        return self.path is not None


def straight_line_free(is_valid: Callable[[NDArray], bool], a: NDArray, b: NDArray,
                       step: float = 0.02) -> bool:
    """True when every configuration on the joint-space segment a→b is valid (``step`` [rad])."""
    n = max(int(np.ceil(np.max(np.abs(b - a)) / step)), 1)
    return all(is_valid(a + (b - a) * t) for t in np.linspace(0.0, 1.0, n + 1))


def plan_path(is_valid: Callable[[NDArray], bool], start: ArrayLike, goal: ArrayLike,
              lower: ArrayLike, upper: ArrayLike,
              options: PlannerOptions | None = None) -> PlanResult:
    """A collision-free joint-space path from ``start`` to ``goal`` within the limits."""
    options = options or PlannerOptions()
    t0 = time.perf_counter()
    a, b = np.asarray(start, float), np.asarray(goal, float)
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    if not is_valid(a):
        return PlanResult(None, time.perf_counter() - t0, "start configuration in collision")
    if not is_valid(b):
        return PlanResult(None, time.perf_counter() - t0, "goal configuration in collision")
    if options.check_straight_first and straight_line_free(is_valid, a, b):
        n = max(options.waypoints, 2)
        path = a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]
        return PlanResult(path, time.perf_counter() - t0)
    path = _rrt_connect(is_valid, a, b, lo, hi, options)
    if path is None:
        return PlanResult(None, time.perf_counter() - t0,
                          f"no path within {options.timeout:.2f} s")
    return PlanResult(path, time.perf_counter() - t0)


def _rrt_connect(is_valid: Callable[[NDArray], bool], a: NDArray, b: NDArray, lo: NDArray,
                 hi: NDArray, options: PlannerOptions) -> NDArray | None:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)  # also silences "changing the seed now ..."
    ou.RNG.setSeed(max(1, int(options.seed)))
    n = len(a)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(
        lambda s: bool(is_valid(np.fromiter((s[i] for i in range(n)), float, n))))
    info = setup.getSpaceInformation()
    info.setStateValidityCheckingResolution(options.resolution)
    setup.setPlanner(og.RRTConnect(info))
    start, goal = space.allocState(), space.allocState()
    for i in range(n):
        start[i], goal[i] = float(a[i]), float(b[i])
    setup.setStartAndGoalStates(start, goal)
    setup.solve(options.timeout)
    if not setup.haveExactSolutionPath():
        return None
    setup.simplifySolution(options.simplify_time)
    solution = setup.getSolutionPath()
    solution.interpolate(max(options.waypoints, 2))
    path = np.array([[s[i] for i in range(n)] for s in solution.getStates()])
    del solution, setup, space
    return path
