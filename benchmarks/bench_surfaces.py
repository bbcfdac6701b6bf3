"""What each source contributes to the planning world: the stereo backend's occupancy against the
occupancy of the exact rendered depth (the oracle's), voxel by voxel.

For each scene, both backends see the same capture; the oracle's map (its rendered depth, the
band behind it, the edges) is the reference. Printed per source of the stereo map:

- **recall**: the share of the reference's seen object-surface voxels that the stereo map marks
  not free within one voxel (26-neighbourhood), credited to the first source, in the order
  dense depth → edges → inferred faces → the hidden band behind the depth;
- **spurious**: the share of each source's voxels farther than one voxel from every occupied
  voxel of the reference (a wrong depth, a face across a gap).

The time of each part is printed, with the ratio of the face inference to the map it adds to.

    python benchmarks/bench_surfaces.py [--scenes pile:3000,packed:3000,...] [--embodiment E]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from scipy.ndimage import binary_dilation  # noqa: E402

from ega.behaviour.exploration import surfaces_of  # noqa: E402
from ega.geometry.contours import contour_relations  # noqa: E402
from ega.geometry.faces import face_points  # noqa: E402
from ega.geometry.params import RelationParams  # noqa: E402
from ega.plugins.manager import get_plugin_manager  # noqa: E402
from ega.robot.filters import in_box  # noqa: E402
from ega.robot.occupancy import (  # noqa: E402
    EDGE,
    FACE,
    HIDDEN,
    OCCUPIED,
    SURFACE,
    OccupancyParams,
    Support,
    build_occupancy,
    region_of,
)

SOURCES = (("depth", SURFACE), ("edges", EDGE), ("faces", FACE), ("hidden", HIDDEN))


def seed_of(scene: str) -> int:
    tail = scene.rpartition(":")[2]
    return int(tail) if tail.isdigit() else 0


def maps(emb, scene: str) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """(reference states, stereo states, seconds per part) for one scene."""
    from ega.execution import robot_world

    manager = get_plugin_manager()
    oracle = manager.vision_backends.get("oracle").factory()
    stereo = manager.vision_backends.get("stereo").factory()
    world, _ = robot_world(emb, scene, seed=seed_of(scene))
    capture = world.capture()
    region = region_of(np.asarray(emb.workspace, float), OccupancyParams())
    supports = [Support(tuple(np.subtract(s.centre, np.divide(s.size, 2))),
                        tuple(np.add(s.centre, np.divide(s.size, 2)))) for s in surfaces_of(world)]
    seconds: dict[str, float] = {}

    def grid(prims, faces=None):
        edges = prims.position[in_box(prims.position, region)]
        return build_occupancy(prims.surface, region, edges, supports, OccupancyParams(),
                               faces=faces)

    truth = grid(oracle.perceive(capture))
    t = time.perf_counter()
    prims = stereo.perceive(capture)
    seconds["stereo perception"] = time.perf_counter() - t
    t = time.perf_counter()
    relations = contour_relations(prims, RelationParams())
    faces = face_points(prims, relations)
    faces = faces[in_box(faces, region)]
    seconds["faces"] = time.perf_counter() - t
    t = time.perf_counter()
    seen = grid(prims, faces)
    seconds["map"] = time.perf_counter() - t
    world.close()
    return truth.state, seen.state, seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default=",".join(
        [f"pile:{3000 + k}" for k in range(4)] + [f"packed:{3000 + k}" for k in range(4)]))
    ap.add_argument("--embodiment", default="rx60_parallel")
    args = ap.parse_args()
    emb = get_plugin_manager().embodiments.get(args.embodiment).factory()
    cube = np.ones((3, 3, 3), bool)
    found = {name: 0 for name, _ in SOURCES}
    spurious = {name: [0, 0] for name, _ in SOURCES}
    reference = 0
    times: dict[str, list[float]] = {}
    for scene in args.scenes.split(","):
        truth, seen, seconds = maps(emb, scene)
        for k, v in seconds.items():
            times.setdefault(k, []).append(v)
        target = truth == SURFACE
        near_truth = binary_dilation(np.isin(truth, OCCUPIED), cube)
        covered = np.zeros_like(target)
        for name, state in SOURCES:
            mine = seen == state
            reach = binary_dilation(mine, cube)
            found[name] += int((target & reach & ~covered).sum())
            covered |= reach
            spurious[name][0] += int((mine & ~near_truth).sum())
            spurious[name][1] += int(mine.sum())
        reference += int(target.sum())
        print(f"{scene}: {int(target.sum())} reference surface voxels, "
              f"{100 * (target & covered).sum() / max(1, target.sum()):.0f} % covered",
              flush=True)
    print(f"\nrecall of the reference's {reference} seen object-surface voxels "
          f"({len(args.scenes.split(','))} scenes), by the first source that covers each:")
    total = 0
    for name, _ in SOURCES:
        total += found[name]
        bad, n = spurious[name]
        print(f"  {name:<7} +{100 * found[name] / max(1, reference):5.1f} %  (cumulative "
              f"{100 * total / max(1, reference):5.1f} %);  its voxels: {n:>6}, spurious "
              f"{100 * bad / max(1, n):4.1f} %")
    med = {k: float(np.median(v)) for k, v in times.items()}
    print("median seconds: " + ", ".join(f"{k} {v:.3f}" for k, v in med.items())
          + f"; faces / map = {med['faces'] / max(med['map'], 1e-9):.2f}")


if __name__ == "__main__":
    main()
