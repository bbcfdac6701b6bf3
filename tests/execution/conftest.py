"""Fixtures of the execution tests: the built-in embodiment and a world builder."""

from __future__ import annotations

import pytest

from ega.embodiments.rx60_parallel import Rx60Parallel
from ega.execution import robot_world
from ega.sim import Placement, Scene, library


@pytest.fixture(scope="session")
def rx60() -> Rx60Parallel:
    return Rx60Parallel()


@pytest.fixture
def world_with(rx60):
    """world_with(name, x, y, yaw) -> (world, robot): one library object on the floor."""
    made = []

    def make(name: str | None = None, x: float = 0.45, y: float = 0.0, yaw: float = 0.0):
        placements = () if name is None else (
            Placement(library.get(name), (x, y, 0.0), (0.0, 0.0, yaw)),)
        world, robot = robot_world(rx60, Scene("test", 0, placements))
        made.append(world)
        return world, robot

    yield make
    for w in made:
        w.close()
