"""``ega view SPEC_OR_FILE``: the scene, primitives, contours and hypotheses in meshcat."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import click

from ega.cli.base import DEFAULT_BACKEND, ctrl_c_interrupts
from ega.cli.scene_cmd import SPEC_HELP


def _is_primitives_file(spec: str) -> bool:
    return spec.endswith(".json") or (Path(spec).is_file() and not spec.endswith(".toml"))


@click.command()
@click.argument("spec", metavar="SPEC_OR_FILE")
@click.option("--embodiment", help="Draw this robot, realise and filter the grasps with it.")
@click.option("--backend", default=DEFAULT_BACKEND, show_default=True,
              help="Vision backend that perceives a simulated scene.")
@click.option("--html", "html_out", type=click.Path(dir_okay=False, path_type=Path),
              help="Write a self-contained HTML page here and exit (no server).")
@click.option("--seed", type=int, default=None, help="Override the scene's seed.")
@click.option("--max-hypotheses", type=click.IntRange(min=0), default=500, show_default=True,
              help="Draw (and filter) at most this many hypotheses, best first (0 = all).")
@click.option("--port", type=click.IntRange(1, 65535), default=None,
              help="Web port of the live viewer (default: the first free from 7000).")
def view(spec: str, embodiment: str | None, backend: str, html_out: Path | None,
         seed: int | None, max_hypotheses: int, port: int | None) -> None:
    """Show SPEC_OR_FILE in meshcat: a simulated scene (SPEC: %s) perceived with --backend,
    or a primitives file (ega.primitives/1 JSON: primitives, contours, hypotheses only).

    Without --html a viewer is served on 127.0.0.1 until Ctrl-C.
    """
    from ega.plugins.manager import get_plugin_manager
    from ega.viz import RunViewer

    manager = get_plugin_manager()
    hand = None if embodiment is None else manager.embodiments.get(embodiment).factory()
    viewer = RunViewer(hand, max_hypotheses=max_hypotheses or None)
    if _is_primitives_file(spec):
        summary = _show_file(viewer, spec, hand)
    else:
        summary = _show_scene(viewer, spec, hand, manager, backend, seed)
    click.echo(summary)
    if html_out is not None:
        t0 = time.perf_counter()
        viewer.save_html(html_out)
        size = html_out.stat().st_size / 1e6
        click.echo(f"wrote {html_out} ({size:.1f} MB in {1e3 * (time.perf_counter() - t0):.0f} ms)")
        return
    ctrl_c_interrupts()  # the viewer slept on through SIGINT in CI runs started in the background
    url = viewer.serve(web_port=port)
    if viewer.keep_open(f"meshcat viewer: {url}  (Ctrl-C to stop)", click.echo):
        click.echo("stopped")
        return
    click.echo("ega: error: the meshcat server stopped", err=True)
    raise SystemExit(1)


view.help = (view.help or "").replace("%s", SPEC_HELP)


def _ranked(grasps: Any, camera: Any, seed: int) -> Any:
    import numpy as np

    from ega.grasping.rankers import rank
    from ega.plugins.manager import make_ranker
    from ega.specs import RankingContext

    context = RankingContext(camera.position, camera.optical_axis,
                             rng=np.random.default_rng(seed))
    scores = np.asarray(make_ranker("verticality").score(grasps, context), dtype=float)
    return grasps.take(rank(scores))


def _params(hand: Any) -> Any:
    from ega.geometry.params import EgaParams

    if hand is None:
        return EgaParams()
    return EgaParams.for_hand(hand.capabilities)


def _show_file(viewer: Any, path: str, hand: Any) -> str:
    import numpy as np

    from ega.geometry.hypotheses import generate
    from ega.io.primitives_file import read_primitives
    from ega.viz import scene

    prims = read_primitives(path)
    grasps = generate(prims, ega_params=_params(hand)).oppositions
    if hand is not None:
        grasps = hand.realise(grasps)

    class _Camera:
        position = prims.camera_position
        optical_axis = None

    grasps = _ranked(grasps, _Camera, 0)
    viewer.primitives(prims)
    shown = viewer.hypotheses(grasps)
    pts = prims.position if len(prims) else np.zeros((1, 3))
    scene.default_view(viewer.recording, pts)
    return (f"{path}: {len(prims)} primitives, {prims.contour_count} contours, "
            f"{len(grasps)} hypotheses ({shown} drawn)")


def _show_scene(viewer: Any, spec: str, hand: Any, manager: Any, backend_name: str,
                seed: int | None) -> str:
    import numpy as np

    from ega.geometry.hypotheses import generate
    from ega.sim import build_world, load_scene
    from ega.specs import SeededBackend

    backend = manager.vision_backends.get(backend_name).factory()
    if seed is not None and isinstance(backend, SeededBackend):
        backend = backend.with_seed(seed)
    robot = None
    if hand is not None:
        from ega.execution.robot import robot_world

        world, robot = robot_world(hand, spec, seed=seed)
        scene_def = world.scene
    else:
        scene_def = load_scene(spec, seed=seed)
        world = build_world(scene_def)
    capture = world.capture()
    prims = backend.perceive(capture)
    grasps = generate(prims, ega_params=_params(hand)).oppositions
    filtered = None
    if hand is not None:
        grasps = hand.realise(grasps)
    grasps = _ranked(grasps, capture.calibration.left, seed or 0)
    total = len(grasps)
    if viewer.max_hypotheses is not None:  # only what is drawn is filtered (IK is slow)
        grasps = grasps.take(np.arange(min(total, viewer.max_hypotheses)))
    if hand is not None and robot is not None:
        from ega.behaviour.exploration import surfaces_of
        from ega.robot.filters import FilterParams, GraspFilter
        from ega.sim.embodiment import kinematics_at

        params = FilterParams(approach_distance=hand.capabilities.approach_distance)
        filtered = GraspFilter(kinematics_at(hand), hand.workspace, prims.position,
                               surfaces_of(world), params, reference=hand.home
                               ).run(grasps, np.arange(len(grasps)), robot.q)
    viewer.capture(world, prims, grasps, filtered)
    world.close()
    text = (f"scene {scene_def.name}: {len(world.objects)} objects, {len(prims)} primitives, "
            f"{prims.contour_count} contours, {total} hypotheses")
    if len(grasps) < total:
        text += f" (the best {len(grasps)} drawn{' and filtered' if filtered else ''})"
    if filtered is not None:
        counts = {k: v for k, v in filtered.counts.items() if k != "hypotheses" and v}
        text += " — " + ", ".join(f"{k} {v}" for k, v in counts.items())
    return text
