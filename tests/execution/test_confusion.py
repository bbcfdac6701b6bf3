"""Sensed labels agree with the simulator's ground truth over good and deliberately bad grasps."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from ega.execution import GraspExecutor, robot_world
from ega.sim import load_scene

AGREE = {("successful", "held"), ("unstable", "slipped"), ("unsuccessful", "missed"),
         ("collision", "collision")}
BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_grasps.py"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_grasps", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(rx60, n: int, seed: int) -> list[tuple[str, str, str]]:
    bench = _bench()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        scene, kind, make = bench.trial(rx60, rng)
        world, robot = robot_world(rx60, scene)
        tcp, ap, sense = make(world)
        res = GraspExecutor(robot).execute(tcp, ap, sense)
        out.append((kind, res.label.value, res.ground_truth.truth.value))
        world.close()
    return out


@pytest.mark.parametrize("scene, kind, expected", [
    ("single:box_small", "good", ("successful", "held")),
    ("single:can@3", "good", ("successful", "held")),
    ("single:box_small", "too_deep", ("collision", "collision")),
    ("single:block", "too_high", ("unsuccessful", "missed")),
    ("single:heavy", "shallow", ("unstable", "slipped")),
])
def test_fixed_cases_agree(rx60, scene, kind, expected):
    from ega.execution import top_grasp

    world, robot = robot_world(rx60, load_scene(scene))
    obj = world.objects[0]
    g = top_grasp(obj, rx60.capabilities)
    tcp = g.tcp.copy()
    top = float(obj.bounds()[1, 2])
    if kind == "too_deep":
        tcp[2, 3] -= 0.03
    elif kind == "too_high":
        tcp[2, 3] = top + rx60.capabilities.grasp_depth + 0.02
    elif kind == "shallow":
        tcp[2, 3] = top + rx60.capabilities.grasp_depth - 0.002
    res = GraspExecutor(robot).execute(tcp, g.aperture)
    assert (res.label.value, res.ground_truth.truth.value) == expected, res.reason
    world.close()


def test_random_trials_small(rx60):
    rows = _run(rx60, 6, seed=11)
    assert sum((lab, truth) in AGREE for _, lab, truth in rows) >= 5, rows


@pytest.mark.slow
def test_random_trials_agree(rx60):
    rows = _run(rx60, 40, seed=3)
    agree = sum((lab, truth) in AGREE for _, lab, truth in rows)
    assert agree >= 0.9 * len(rows), [r for r in rows if (r[1], r[2]) not in AGREE]
