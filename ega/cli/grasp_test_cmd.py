"""``ega grasp-test``: one grasp of a known object, computed from its geometry (smoke test)."""

from __future__ import annotations

import click

from ega.cli.base import echo_json

ALIASES = {"box": "box_small", "cup": "cup", "can": "can"}


@click.command("grasp-test")
@click.option("--embodiment", required=True, help="A registered embodiment (ega embodiments).")
@click.option("--object", "object_name", default="box", show_default=True,
              help="A library object (ega objects); 'box' = box_small.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Pose variation: 0 = workspace centre, yaw 0; others shift it by up to "
                   "4 cm and turn it.")
@click.option("--json", "as_json", is_flag=True, help="Print the attempt as JSON.")
@click.option("--strict", is_flag=True,
              help="Exit with status 1 unless the grasp is sensed successful and really held.")
def grasp_test(embodiment: str, object_name: str, seed: int, as_json: bool,
               strict: bool) -> None:
    """Place one object in front of the robot, grasp it from its known geometry, print the
    sensed outcome, the simulator's ground truth and the time of each phase."""
    import math

    import numpy as np

    from ega.errors import EgaError
    from ega.execution import GraspExecutor, Outcome, Truth, robot_world
    from ega.execution.known_grasps import (
        grasp_turns,
        reachable,
        rim_grasp,
        top_grasp,
        workspace_scene,
    )
    from ega.plugins.manager import get_plugin_manager
    from ega.sim import library
    from ega.sim.embodiment import require_simulated

    emb = require_simulated(get_plugin_manager().embodiments.get(embodiment).factory())
    obj = library.get(ALIASES.get(object_name, object_name))
    lo, hi = np.asarray(emb.workspace, float)
    c = 0.5 * (lo + hi)
    yaw = 0.0
    if seed:
        rng = np.random.default_rng(seed)
        c[:2] += rng.uniform(-0.04, 0.04, 2)
        yaw = float(rng.uniform(-math.pi, math.pi))
    scene = workspace_scene(emb.workspace, ((obj, c[0], c[1], yaw),),
                            f"grasp-test:{obj.name}@{seed}", seed)
    world, robot = robot_world(emb, scene)
    try:
        placed, surface = world.objects[0], world.scene.surface_height
        caps = emb.capabilities
        try:
            grasp, kind = top_grasp(placed, caps, surface), "top-down encompass (EGA 1)"
            tcp = reachable(emb, grasp.tcp, grasp_turns(placed))
        except EgaError:
            if "hollow" not in obj.tags or 3 not in caps.ega_types:
                raise
            grasp, kind = rim_grasp(placed, caps, surface_height=surface), "rim pinch (EGA 3)"
            tcp = reachable(emb, grasp.tcp)
        res = GraspExecutor(robot).execute(tcp, grasp.aperture)
    finally:
        world.close()
    ok = res.label is Outcome.SUCCESSFUL and res.ground_truth.truth is Truth.HELD
    if as_json:
        echo_json({"format": "ega.grasp-test/1", "embodiment": emb.name, "object": obj.name,
                   "seed": seed, "grasp": {"kind": kind, "tcp": tcp.tolist(),
                                           "aperture": grasp.aperture},
                   "attempt": res.to_dict()})
    else:
        gt = res.ground_truth
        p = tcp[:3, 3]
        click.echo(f"{emb.name}: {obj.name} at ({c[0]:.3f}, {c[1]:.3f}) m, yaw "
                   f"{math.degrees(yaw):.0f}°; {kind}, TCP ({p[0]:.3f}, {p[1]:.3f}, "
                   f"{p[2]:.3f}) m, aperture {grasp.aperture * 1e3:.0f} mm")
        click.echo(f"sensed:       {res.label.value} — {res.reason}")
        click.echo(f"ground truth: {gt.truth.value}; lifted {gt.lifted_object or '-'} "
                   f"(rise {gt.lift_height * 1e3:.0f} mm), in drop zone: "
                   f"{'yes' if gt.in_drop_zone else 'no'}, moved: "
                   f"{', '.join(gt.moved_objects) or '-'}")
        click.echo("apertures:    " + "  ".join(f"{k} {v * 1e3:.1f} mm"
                                                for k, v in res.apertures.items()))
        click.echo("F/T residual: " + "  ".join(f"{k} {f:.1f} N/{t:.2f} N·m"
                                                for k, (f, t) in res.ft_residual_max.items()))
        click.echo("phases [s]:   " + "  ".join(f"{k} {v:.2f}" for k, v in res.timings.items())
                   + f"  (simulated {res.sim_time:.1f} s in {res.wall_time:.2f} s wall)")
    if strict and not ok:
        raise SystemExit(1)
