"""``ega perceive``: 3D edge primitives of a scene, written as an ``ega.primitives/1`` file.

The input is a simulated scene (``--scene``, :func:`_capture`) or a real image pair with its
OpenCV stereo calibration (``--left/--right/--calib``, :func:`_image_capture`; the backend then
defaults to ``stereo``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import click

from ega.cli.base import DEFAULT_BACKEND
from ega.specs import ConfigurableBackend, DebugViewsBackend, SeededBackend

if TYPE_CHECKING:
    from ega.specs import VisionBackend


def _options(values: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for item in values:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise click.BadParameter(f"expected KEY=VALUE, got {item!r}", param_hint="--option")
        out[key.strip()] = value.strip()
    return out


def _capture(scene: str | None, seed: int, timer: Any) -> tuple[Any, str]:
    """The capture to perceive and a one-line description of where it came from."""
    if scene is None:
        raise click.UsageError("give the input: --scene SPEC (a simulated scene: a TOML file or "
                               "a preset such as default, single:box_large, clutter:10)")
    from ega.sim import build_world, load_scene

    with timer.stage("scene"):
        world = build_world(load_scene(scene, seed=seed))
    with timer.stage("capture"):
        capture = world.capture()
    return capture, f"scene {scene!r} (seed {seed}): {len(world.objects)} objects"


def _image_backend(scene: str | None, images: tuple[str | None, ...], name: str) -> str:
    """Check the real-image options."""
    if scene is not None:
        raise click.UsageError("give either --scene or --left/--right/--calib, not both")
    missing = [opt for opt, v in zip(("--left", "--right", "--calib"), images, strict=True)
               if v is None]
    if missing:
        raise click.UsageError(f"real images need --left, --right and --calib; missing "
                               f"{', '.join(missing)}")
    return name


def _image_capture(left: str | None, right: str | None, calib: str | None,
                   timer: Any) -> tuple[Any, str]:
    """The capture of a real image pair and where it came from."""
    from ega.io.images import read_stereo_capture

    assert left is not None and right is not None and calib is not None
    with timer.stage("read images"):
        capture = read_stereo_capture(left, right, calib)
    cam = capture.calibration.left
    return capture, (f"images {left} + {right} ({cam.width}x{cam.height}), calibration {calib} "
                     f"(baseline {capture.calibration.baseline:.4f} m)")


def _backend(name: str, options: dict[str, str], seed: int) -> VisionBackend:
    from ega.plugins.manager import get_plugin_manager

    backend = get_plugin_manager().vision_backends.get(name).factory()
    if options:
        if not isinstance(backend, ConfigurableBackend):
            raise click.BadParameter(f"backend {name!r} takes no options", param_hint="--option")
        backend = backend.with_options(options)
    if isinstance(backend, SeededBackend) and "noise.seed" not in options:
        backend = backend.with_seed(seed)
    return backend


def _run_backend(backend: VisionBackend, capture: Any, debug: bool
                 ) -> tuple[Any, Any, dict | None]:
    """Primitives, the backend's stage timer and, with ``debug``, the debug images: the
    backend's own (:class:`~ega.specs.DebugViewsBackend`) when it has them, else the
    primitives and contours drawn from their ``pixel`` (None when there are no pixels to
    draw)."""
    from ega.timing import StageTimer

    inner = StageTimer()
    if debug and isinstance(backend, DebugViewsBackend):
        prims, views = backend.perceive_debug(capture, timer=inner)
        return prims, inner, views
    prims = backend.perceive(capture, timer=inner)
    if not debug:
        return prims, inner, None
    import numpy as np

    assert prims.pixel is not None  # PrimitiveSet.__post_init__ fills it
    if len(prims) and not np.isfinite(prims.pixel).any():
        return prims, inner, None
    from ega.viz.images import primitive_views

    with inner.stage("debug"):
        views = primitive_views(prims, capture)
    return prims, inner, views


@click.command()
@click.option("--scene", help="Simulated scene: a TOML file or a preset (default, "
              "single:<object>, clutter:<n>, ...).")
@click.option("--left", "left_image", type=click.Path(dir_okay=False),
              help="Real left image (with --right and --calib; backend stereo).")
@click.option("--right", "right_image", type=click.Path(dir_okay=False),
              help="Real right image, the same size as --left.")
@click.option("--calib", type=click.Path(),
              help="Stereo calibration: stereo.yml (from `ega calibrate`), "
                   "intrinsics.yml with extrinsics.yml beside it (OpenCV's stereo_calib), "
                   "or a Middlebury calib.txt.")
@click.option("--backend", "backend_name", default=DEFAULT_BACKEND, show_default=True,
              help="Vision backend (see `ega backends`; the oracle needs a simulated scene).")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Primitives file to write (ega.primitives/1 JSON).")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of the scene and of the backend's noise.")
@click.option("-o", "--option", "options", multiple=True, metavar="KEY=VALUE",
              help="Backend parameter, repeatable (oracle: spacing=0.004, noise=on, "
                   "noise.depth_sigma=0.003, color_source=model; see docs/oracle.md).")
@click.option("--debug-dir", metavar="DIR",
              help="Write debug images here: primitives.png, contours.png (and matches.png "
                   "for stereo); see docs/stereo.md.")
@click.option("--truth-disparity", "truth_path", type=click.Path(dir_okay=False),
              help="True disparity of the left image (.pfm, .png, .npy; a rectified pair): "
                   "report the primitives' share within 1 px and median error, beside "
                   "OpenCV's SGBM at Canny edges (docs/stereo.md).")
@click.option("--truth-scale", type=click.FloatRange(min=0.0, min_open=True), default=1.0,
              show_default=True,
              help="PNG truth: stored value per pixel of disparity (KITTI 256; Middlebury "
                   "2001-2006: their scale factor).")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"primitives": N, "contours": M, "seconds": {stage: s}} on stdout '
                   "instead of the text report.")
def perceive(scene: str | None, left_image: str | None, right_image: str | None,
             calib: str | None, backend_name: str, out: str, seed: int,
             options: tuple[str, ...], debug_dir: str | None = None,
             truth_path: str | None = None, truth_scale: float = 1.0,
             as_json: bool = False) -> None:
    """Perceive a scene with a vision backend and write its 3D primitives to --out."""
    from ega.cli.base import warn_broken_plugins
    from ega.io.primitives_file import write_primitives
    from ega.timing import StageTimer

    timer = StageTimer()
    images = (left_image, right_image, calib)
    if any(x is not None for x in images):
        backend_name = _image_backend(scene, images, backend_name)
    backend = _backend(backend_name, _options(options), seed)
    warn_broken_plugins()
    if any(x is not None for x in images):
        capture, source = _image_capture(left_image, right_image, calib, timer)
    else:
        capture, source = _capture(scene, seed, timer)
    truth = None
    if truth_path is not None:  # before the perception: a bad file fails fast
        from ega.calibration.disparity import read_disparity

        truth = read_disparity(truth_path, truth_scale)
    if debug_dir is not None:  # before the perception: a bad directory fails fast
        from ega.viz.images import prepare_directory

        prepare_directory(debug_dir)
    with timer.stage("perceive"):
        prims, inner, views = _run_backend(backend, capture, debug_dir is not None)
    with timer.stage("write"):
        write_primitives(out, prims)
        written: list[Any] = []
        if debug_dir is not None and views is not None:
            from ega.viz.images import write_views

            written = write_views(debug_dir, views)
    truth_report = None if truth is None else _truth_report(prims, capture, truth, truth_path)
    if debug_dir is not None and views is None:
        click.echo(f"ega: warning: backend {backend_name} gives no pixel positions; no debug "
                   "images", err=True)
    if as_json:
        from ega.cli.base import echo_json

        stages = inner.seconds if inner is not None and inner.seconds else \
            {"perceive": timer.seconds["perceive"]}
        echo_json({"primitives": len(prims), "contours": prims.contour_count,
                   "seconds": {k: float(v) for k, v in stages.items()},
                   "command_seconds": {k: float(v) for k, v in timer.seconds.items()},
                   "debug_images": [str(p) for p in written],
                   **({} if truth_report is None else {"truth": truth_report[0]})})
        return
    click.echo(source)
    click.echo(f"backend {backend_name}: {len(prims)} primitives in {prims.contour_count} "
               f"contours -> {out}")
    stages = ", ".join(f"{k} {v:.3f}" for k, v in timer.seconds.items())
    click.echo(f"time [s]: {stages}; total {timer.total:.3f}")
    if inner is not None and inner.seconds:
        click.echo("  perceive [s]: " + ", ".join(f"{k} {v:.3f}" for k, v in inner.seconds.items()))
    if written:
        click.echo(f"debug images: {', '.join(str(p) for p in written)}")
    if truth_report is not None:
        for line in truth_report[1]:
            click.echo(line)


def _truth_report(prims: Any, capture: Any, truth: Any, path: str | None
                  ) -> tuple[dict[str, Any], list[str]]:
    """The primitives and OpenCV's SGBM (at Canny edges) against the true disparity: the
    ``--json`` entry and the report lines."""
    import dataclasses

    import numpy as np

    from ega.calibration.disparity import (
        canny_pixels,
        errors_at,
        primitive_disparity_errors,
        sgbm_reference,
    )
    from ega.errors import InputError

    if capture.calibration.left.distortion.any() or capture.calibration.right.distortion.any():
        raise InputError(str(path), "truth disparity", "expected a rectified pair (no "
                         "distortion in the calibration)")
    ours = primitive_disparity_errors(prims, capture.calibration, truth)
    pixels = canny_pixels(capture.left)
    reference = sgbm_reference(capture.left, capture.right, float(np.nanmax(truth)))
    u, v = pixels[:, 0].astype(int), pixels[:, 1].astype(int)
    theirs = errors_at(pixels, reference[v, u], truth)
    lines = [ours.line("primitives vs truth"),
             theirs.line("OpenCV SGBM at Canny edges")]
    return {"primitives": dataclasses.asdict(ours), "sgbm_canny": dataclasses.asdict(theirs)}, \
        lines

