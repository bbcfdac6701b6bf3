"""Benchmark grasp execution and outcome sensing: confusion matrix of sensed labels vs truth.

Runs N attempts, each in a fresh world: a random library object (box, block, can, cup …) at a
random pose, grasped from a TCP computed from its known geometry — good, or deliberately bad
(shifted aside, too deep, too high, turned 90°, too narrow). Prints the confusion matrix of the
sensed label (rows) against the simulator's ground truth (columns), and the time per attempt
with its ratio to a close-only attempt (the hand closes once, no arm motion) in the same
process.

``--calibrate`` measures the F/T residual with collision detection off: free motions to random
TCP poses (tool only) and lifts/holds/carries of really held objects, and prints the maxima and
the thresholds that leave a 3× margin above them.

    python benchmarks/bench_grasps.py [--attempts 60] [--seed 0] [--embodiment rx60_parallel]
    python benchmarks/bench_grasps.py --calibrate [--attempts 40]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from collections import Counter

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from ega.execution import (  # noqa: E402
    DEFAULT_THRESHOLDS,
    CollisionThresholds,
    ExecutionConfig,
    GraspExecutor,
    Outcome,
    Truth,
    robot_world,
)
from ega.execution.known_grasps import rim_grasp, top_grasp  # noqa: E402
from ega.plugins.manager import get_plugin_manager  # noqa: E402
from ega.sim import Scene, load_scene  # noqa: E402

OBJECTS = ["box_small", "box_medium", "block", "block_long", "can", "cup", "cup_small",
           "box_large", "heavy"]
BAD = ["good", "good", "good", "shifted", "too_deep", "too_high", "turned", "narrow",
       "shallow"]


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def trial(emb, rng: np.random.Generator):
    """(scene, kind, make_grasp(world) -> (tcp, aperture, sense))."""
    name = OBJECTS[int(rng.integers(len(OBJECTS)))]
    scene = load_scene(f"single:{name}@{int(rng.integers(0, 40))}")
    kind = BAD[int(rng.integers(len(BAD)))]
    caps = emb.capabilities

    def make(world):
        obj = world.objects[0]
        hollow = "hollow" in obj.definition.tags and obj.pose()[2, 2] > 0.9
        if hollow and rng.random() < 0.5 and 2 in caps.ega_types:
            tcp = obj.pose().copy()
            tcp[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ _rot_z(rng.uniform(0, math.pi))
            tcp[2, 3] += obj.definition.size[2] - caps.grasp_depth
            g_tcp, ap, sense = tcp, 0.0, -1
        elif hollow or obj.definition.size[:2].min() >= caps.max_aperture:
            g = rim_grasp(obj, caps, angle=float(rng.uniform(-math.pi, math.pi)))
            g_tcp, ap, sense = g.tcp, g.aperture, 1
        else:
            g = top_grasp(obj, caps)
            g_tcp, ap, sense = g.tcp, g.aperture, 1
        tcp = g_tcp.copy()
        if kind == "shifted":
            d = rng.uniform(0.03, 0.05)
            a = rng.uniform(0, 2 * math.pi)
            tcp[:3, 3] += [d * math.cos(a), d * math.sin(a), 0.0]
        elif kind == "too_deep":
            tcp[2, 3] -= rng.uniform(0.02, 0.04)
        elif kind == "too_high":
            tcp[2, 3] += rng.uniform(0.03, 0.06)
        elif kind == "turned":
            tcp[:3, :3] = tcp[:3, :3] @ _rot_z(math.pi / 2)
        elif kind == "shallow":  # only 1–3 mm of the pads reach below the top
            top = float(obj.bounds()[1, 2])
            tcp[2, 3] = top + caps.grasp_depth - rng.uniform(0.001, 0.003)
        elif kind == "narrow" and sense == 1:
            ap = max(0.005, ap - 0.03)
        return tcp, ap, sense

    return scene, f"{name}/{kind}", make


def close_only(emb) -> float:
    """Wall time of the baseline: one world, the hand closes once [s]."""
    world, robot = robot_world(emb, Scene("empty"))
    ex = GraspExecutor(robot)
    hand = robot.interface.hand
    t0 = time.perf_counter()
    robot.command_hand(hand.close_ctrl)
    ex.runner.run(None, hand.close_time, hand_still=True)
    return time.perf_counter() - t0


def confusion(emb, attempts: int, seed: int, config: ExecutionConfig) -> None:
    rng = np.random.default_rng(seed)
    table: Counter = Counter()
    walls, sims, builds = [], [], []
    rows = []
    for _ in range(attempts):
        scene, kind, make = trial(emb, rng)
        t0 = time.perf_counter()
        world, robot = robot_world(emb, scene)
        builds.append(time.perf_counter() - t0)
        tcp, ap, sense = make(world)
        res = GraspExecutor(robot, config).execute(tcp, ap, sense)
        walls.append(res.wall_time)
        sims.append(res.sim_time)
        table[(res.label.value, res.ground_truth.truth.value)] += 1
        rows.append((kind, res))
        world.close()
    labels = [o.value for o in Outcome]
    truths = [t.value for t in Truth]
    print(f"confusion matrix ({attempts} attempts, seed {seed}): rows sensed, columns truth")
    print(f"{'':>14}" + "".join(f"{t:>12}" for t in truths))
    for lab in labels:
        print(f"{lab:>14}" + "".join(f"{table[(lab, t)]:>12}" for t in truths))
    agree = sum(table[(lab, t)] for lab, t in (("successful", "held"), ("unstable", "slipped"),
                                               ("unsuccessful", "missed"),
                                               ("collision", "collision")))
    print(f"agreement (successful=held, unstable=slipped, unsuccessful=missed, "
          f"collision=collision): {agree}/{attempts}")
    print("disagreements:")
    for kind, res in rows:
        pair = (res.label.value, res.ground_truth.truth.value)
        if pair not in (("successful", "held"), ("unstable", "slipped"),
                        ("unsuccessful", "missed"), ("collision", "collision")):
            print(f"  {kind:<22} sensed {pair[0]:<12} truth {pair[1]:<10} {res.reason}")
    drop = sum(1 for _, r in rows if r.ground_truth.in_drop_zone)
    held = sum(1 for _, r in rows if r.label is Outcome.SUCCESSFUL)
    print(f"successful attempts whose object landed in the drop zone: {drop}/{held}")
    base = statistics.median([close_only(emb) for _ in range(3)])
    w = statistics.median(walls)
    build = statistics.median(builds)
    print(f"time per attempt: median wall {w * 1e3:.0f} ms (world build {build * 1e3:.0f} ms "
          f"extra), simulated {statistics.median(sims):.1f} s, "
          f"{statistics.median(sims) / w:.0f}× real time")
    print(f"baseline close-only: {base * 1e3:.1f} ms; ratio attempt/close-only {w / base:.1f}")


def calibrate(emb, attempts: int, seed: int) -> None:
    off = CollisionThresholds(force=math.inf, torque=math.inf)
    config = ExecutionConfig(thresholds=off)
    rng = np.random.default_rng(seed)
    free: list[tuple[float, float]] = []
    aborted = touched = 0
    world, robot = robot_world(emb, Scene("empty"))
    ex = GraspExecutor(robot, config)
    for _ in range(attempts):
        tilt, azim, yaw = rng.uniform(0, math.radians(40)), rng.uniform(0, 2 * math.pi), \
            rng.uniform(-math.pi, math.pi)
        z = np.array([math.sin(tilt) * math.cos(azim), math.sin(tilt) * math.sin(azim),
                      -math.cos(tilt)])
        x = np.cross(z, [0.0, 0.0, 1.0]) if abs(z[2]) < 0.999 else np.array([1.0, 0, 0])
        x = _rot_z(0)[:, 0] if np.linalg.norm(x) < 1e-6 else x / np.linalg.norm(x)
        c, s = math.cos(yaw), math.sin(yaw)
        x = c * x + s * np.cross(z, x)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        T[:3, 3] = [rng.uniform(0.3, 0.6), rng.uniform(-0.25, 0.25), rng.uniform(0.08, 0.3)]
        res = ex.execute(T, float(rng.uniform(0.0, emb.capabilities.max_aperture)))
        aborted += res.label is Outcome.ABORTED
        gt = res.ground_truth
        if gt.self_contact or gt.surface_contact:  # it touched the arm or the floor: not free
            touched += 1
            continue
        for ph in ("to_approach", "approach"):
            if ph in res.ft_residual_max:
                free.append(res.ft_residual_max[ph])
    held: dict[str, list[tuple[float, float]]] = {"lift": [], "hold": [], "carry": []}
    n_held = 0
    for _ in range(attempts):
        scene, kind, make = trial(emb, rng)
        if not kind.endswith("/good"):
            continue
        w2, r2 = robot_world(emb, scene)
        tcp, ap, sense = make(w2)
        ex2 = GraspExecutor(r2, config)
        res = ex2.execute(tcp, ap, sense)
        if res.ground_truth.truth is Truth.HELD:
            n_held += 1
            payload = (ex2.monitor.payload_mass,)
            m_tool = r2.interface.tool_mass
            for ph in held:
                if ph in res.ft_residual_max:
                    f, t = res.ft_residual_max[ph]
                    s = (m_tool + payload[0]) / m_tool
                    held[ph].append((f / s, t / s))
        w2.close()
    F = np.array(free)
    print(f"free motions ({len(free)} phases of {attempts - aborted} executed attempts; "
          f"{touched} left out: the hand touched the arm or the floor): force max "
          f"{F[:, 0].max():.2f} N "
          f"(p95 {np.percentile(F[:, 0], 95):.2f}), torque max {F[:, 1].max():.3f} N·m "
          f"(p95 {np.percentile(F[:, 1], 95):.3f})")
    worst = [F[:, 0].max(), F[:, 1].max()]
    worst_held = [0.0, 0.0]
    for ph, vals in held.items():
        if vals:
            V = np.array(vals)
            print(f"{ph} with a held payload ({len(V)} of {n_held} held), divided by "
                  f"(m_tool + m_payload)/m_tool: force max {V[:, 0].max():.2f} N, torque max "
                  f"{V[:, 1].max():.3f} N·m")
            worst_held[0] = max(worst_held[0], V[:, 0].max())
            if ph == "carry":  # the only phase whose torque is checked with a payload
                worst_held[1] = max(worst_held[1], V[:, 1].max())
    print(f"suggested thresholds (3× the worst): force {3 * worst[0]:.1f} N, torque "
          f"{3 * worst[1]:.2f} N·m, payload force {3 * worst_held[0]:.1f} N, payload torque "
          f"{3 * worst_held[1]:.2f} N·m (now: {DEFAULT_THRESHOLDS})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--attempts", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--embodiment", default="rx60_parallel")
    ap.add_argument("--calibrate", action="store_true")
    args = ap.parse_args()
    emb = get_plugin_manager().embodiments.get(args.embodiment).factory()
    if args.calibrate:
        calibrate(emb, args.attempts, args.seed)
    else:
        confusion(emb, args.attempts, args.seed, ExecutionConfig())


if __name__ == "__main__":
    main()
