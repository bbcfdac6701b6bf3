"""CoACD against V-HACD on the concave test solids (a mug, a bowl): time, pieces, fidelity.

Fidelity is measured on points sampled uniformly in the mesh's bounding box (fixed seed):
``IoU`` = |inside mesh ∩ inside some piece| / |inside mesh ∪ inside some piece|, and
``vol`` = the union of the pieces' volume over the mesh volume (1.0 is exact; the hull of the
mug is 3.6×). ``cavity`` = the share of the cavity test points (inside the cup, below the rim)
that no piece covers: 1.0 means the cavity is empty in the physics.

    python benchmarks/bench_decompose.py [--points 200000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from ega.testing import solids


def inside_mesh(mesh: trimesh.Trimesh, pts: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Winding-number inside test (exact for a watertight mesh)."""
    tri = mesh.triangles
    w = np.zeros(len(pts))
    for s in range(0, len(pts), 4000):
        a, b, c = (tri[None, :, k] - pts[s:s + 4000, None] for k in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
        det = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        den = la * lb * lc + np.einsum("ijk,ijk->ij", a, b) * lc \
            + np.einsum("ijk,ijk->ij", b, c) * la + np.einsum("ijk,ijk->ij", c, a) * lb
        w[s:s + 4000] = np.arctan2(det, den).sum(axis=1) / (2 * np.pi)
    return np.abs(w) > 0.5


def inside_pieces(pieces: list[NDArray[np.float64]], pts: NDArray[np.float64]
                  ) -> NDArray[np.bool_]:
    """Inside the union of the convex hulls of ``pieces`` (vertex arrays)."""
    out = np.zeros(len(pts), bool)
    for v in pieces:
        try:
            eq = ConvexHull(v).equations
        except QhullError:  # a flat piece covers no volume
            continue
        out |= np.all(pts @ eq[:, :3].T + eq[:, 3] <= 1e-9, axis=1)
    return out


def run_coacd(mesh: trimesh.Trimesh, threshold: float, resolution: int, most: int = -1
              ) -> list[NDArray[np.float64]]:
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces), threshold=threshold,
                            resolution=resolution, preprocess_resolution=30,
                            mcts_iterations=60, mcts_nodes=10, seed=0,
                            max_convex_hull=most)
    return [np.asarray(v) for v, _ in parts]


def run_vhacd(mesh: trimesh.Trimesh, hulls: int, resolution: int) -> list[NDArray[np.float64]]:
    import vhacdx

    # faces as VTK poly data: (3, i, j, k) per triangle, flattened
    faces = np.column_stack([np.full(len(mesh.faces), 3), mesh.faces]).ravel().astype(np.uint32)
    parts = vhacdx.compute_vhacd(np.asarray(mesh.vertices, float), faces, maxConvexHulls=hulls,
                                 resolution=resolution, asyncACD=False)
    return [np.asarray(v) for v, _ in parts]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200_000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    shapes = {"mug": solids.mug(), "bowl": solids.bowl()}
    methods = {
        "coacd t=0.05 res=1000": lambda m: run_coacd(m, 0.05, 1000),
        "coacd t=0.05 res=2000": lambda m: run_coacd(m, 0.05, 2000),
        "coacd t=0.05 max16 r=1000": lambda m: run_coacd(m, 0.05, 1000, 16),
        "coacd t=0.1 res=1000": lambda m: run_coacd(m, 0.1, 1000),
        "vhacd 16 hulls res=1e5": lambda m: run_vhacd(m, 16, 100_000),
        "vhacd 16 hulls res=4e5": lambda m: run_vhacd(m, 16, 400_000),
        "vhacd 32 hulls res=4e5": lambda m: run_vhacd(m, 32, 400_000),
    }
    print(f"{'shape':<5} {'method':<25} {'time s':>7} {'pieces':>6} {'IoU':>6} {'vol':>6} "
          f"{'cavity':>6}")
    for name, whole in shapes.items():
        lo, hi = whole.bounds
        pts = rng.uniform(lo, hi, (args.points, 3))
        truth = inside_mesh(whole, pts)
        r = np.hypot(pts[:, 0], pts[:, 1])
        if name == "mug":
            cavity = (r < solids.MUG_RADIUS - solids.MUG_WALL - 0.002) & \
                (pts[:, 2] > solids.MUG_BOTTOM + 0.002) & (pts[:, 2] < solids.MUG_HEIGHT - 0.002)
        else:
            cavity = (r < 0.025) & (pts[:, 2] > 0.01) & (pts[:, 2] < solids.BOWL_RIM_HEIGHT - 0.005)
        hull = inside_pieces([whole.vertices], pts)
        rows = [("convex hull", 0.0, [whole.vertices], hull)]
        for label, fn in methods.items():
            parts = whole.split(only_watertight=False)
            t0 = time.perf_counter()
            pieces = [p for part in parts for p in fn(part)]
            dt = time.perf_counter() - t0
            rows.append((label, dt, pieces, inside_pieces(pieces, pts)))
        for label, dt, pieces, got in rows:
            iou = (truth & got).sum() / (truth | got).sum()
            print(f"{name:<5} {label:<25} {dt:7.2f} {len(pieces):6d} {iou:6.3f} "
                  f"{got.sum() / truth.sum():6.2f} {1 - got[cavity].mean():6.3f}")


if __name__ == "__main__":
    main()
