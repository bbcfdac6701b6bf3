"""``ega scene show|render``: the simulated world from the command line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from ega.cli.base import echo_json

SPEC_HELP = "a scene file (.toml) or a preset: default, single:<object>[@K], clutter:<N>, " \
    "complex-1..5, pile[:K], packed[:K]"


@click.group()
def scene() -> None:
    """Inspect and render simulated scenes."""


def _world(spec: str, seed: int | None):
    from ega.sim import build_world, load_scene

    return build_world(load_scene(spec, seed=seed))


def _object_rows(world: Any) -> list[dict[str, Any]]:
    from ega.sim.objects import matrix_to_quat

    rows = []
    for i, o in enumerate(world.objects):
        T = o.pose()
        rows.append({"index": i, "name": o.name, "body_id": o.body_id, "geom_ids": o.geom_ids,
                     "entry": world.scene.placements[i].entry, "mass": o.mass,
                     "color": list(o.color), "position": T[:3, 3].round(6).tolist(),
                     "quat_wxyz": [round(q, 6) for q in matrix_to_quat(T[:3, :3])],
                     "T_world_object": T.round(6).tolist(),
                     "bounds": o.bounds().round(6).tolist()})
    return rows


def _report(world: Any) -> dict[str, Any]:
    r = world.settle_report
    return {"ok": r.ok, "at_rest": r.at_rest, "sim_time": r.sim_time, "steps": r.steps,
            "wall_time": round(r.wall_time, 4), "lowest_z": r.lowest_z,
            "max_penetration": r.max_penetration, "warnings": r.warnings}


@scene.command()
@click.argument("spec")
@click.option("--seed", type=int, default=None, help="Override the scene's seed.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def show(spec: str, seed: int | None, as_json: bool) -> None:
    """Build and settle SPEC; list its objects, settled poses and bounding boxes [m]."""
    world = _world(spec, seed)
    rows, report = _object_rows(world), _report(world)
    if as_json:
        echo_json({"format": "ega.scene/1", "scene": world.scene.name, "seed": world.scene.seed,
                   "surface_height": world.scene.surface_height, "settle": report,
                   "objects": rows})
        return
    click.echo(f"scene {world.scene.name} (seed {world.scene.seed}): {len(rows)} objects, "
               f"settled in {report['sim_time']:.2f} s sim, ok={report['ok']}")
    for r in rows:
        p = ", ".join(f"{v:+.3f}" for v in r["position"])
        lo, hi = r["bounds"]
        ext = "x".join(f"{1000 * (b - a):.0f}" for a, b in zip(lo, hi, strict=True))
        click.echo(f"{r['index']:>3} {r['name']:<12} at ({p}) m  box {ext} mm  {r['entry']}")


@scene.command()
@click.argument("spec")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Directory for the images, depth, segmentation, stereo.yml, poses.json.")
@click.option("--seed", type=int, default=None, help="Override the scene's seed.")
def render(spec: str, out_dir: Path, seed: int | None) -> None:
    """Render SPEC's stereo pair with ground truth into --out."""
    import cv2
    import numpy as np

    from ega.calibration.files import write_stereo_calibration

    world = _world(spec, seed)
    img = world.render_stereo()
    out_dir.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out_dir / "left.png"), img.left[:, :, ::-1])
    cv2.imwrite(str(out_dir / "right.png"), img.right[:, :, ::-1])
    np.save(out_dir / "depth.npy", img.depth)
    depth_mm = np.clip(np.round(img.depth * 1000.0), 0, 65535).astype(np.uint16)
    cv2.imwrite(str(out_dir / "depth_mm.png"), depth_mm)
    np.save(out_dir / "segmentation.npy", img.segmentation)
    write_stereo_calibration(out_dir / "stereo.yml", world.rig.calibration, world_frame=True,
                             rectification=True)
    poses = {"format": "ega.poses/1", "scene": world.scene.name, "seed": world.scene.seed,
             "frame": "world (z up, metres)", "settle": _report(world),
             "surface_geom_ids": world.surface_geom_ids, "objects": _object_rows(world)}
    (out_dir / "poses.json").write_text(json.dumps(poses, indent=1) + "\n", encoding="utf-8")
    world.close()
    click.echo(f"wrote {out_dir}/: left.png right.png depth.npy depth_mm.png segmentation.npy "
               "stereo.yml poses.json")
