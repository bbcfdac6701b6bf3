"""Convex decomposition of concave mesh parts for the physics (CoACD), cached on disk.

MuJoCo collides a mesh geom as its convex hull, so a mug made of one mesh has no cavity. Each
concave part is split into convex pieces with CoACD (chosen over V-HACD: closer to the
solid at the same time, see docs/scenes.md). A part that is already convex (watertight, with
at least :data:`CONVEX_RATIO` of its hull's volume) stays its hull.

Results are cached in the user cache (:func:`ega.sim.cache.cache_dir`) keyed by the mesh
file's content hash, the parameters and the CoACD version; a file lock keeps two processes
from writing one entry.
"""

from __future__ import annotations

import hashlib
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.sim.cache import cache_dir

CONVEX_RATIO = 0.98
"""A watertight part whose volume is at least this share of its hull's is convex [-]."""
PIPELINE = "1"
"""Bumped when what is cached changes (part order, repair, piece filtering)."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DecomposeParams:
    """CoACD parameters of one object.

    Attributes:
        threshold: concavity allowed in a piece, relative to the part's size [-] (0.01–1;
            smaller: more pieces, closer to the mesh).
        max_pieces: most convex pieces per part (CoACD merges beyond it).
        resolution: surface samples CoACD measures concavity with (100–20000).
    """

    threshold: float = 0.05
    max_pieces: int = 16
    resolution: int = 1000

    def key(self) -> str:
        """The parameters as a cache-key string."""
        return f"t={self.threshold:.6g},n={self.max_pieces},r={self.resolution}"


DEFAULT_PARAMS = DecomposeParams()


@dataclass(frozen=True)
class Decomposition:
    """Convex pieces of each part (vertex arrays, the input's units), how long it took [s]
    (0 for a cache hit) and whether it came from the cache (None: every part was convex, so
    nothing was decomposed or cached)."""

    pieces: list[list[FloatArray]]
    seconds: float
    cached: bool | None


def file_hash(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _entry(content_hash: str, params: DecomposeParams) -> Path:
    import coacd

    version = getattr(coacd, "__version__", "") or _dist_version("coacd")
    key = hashlib.sha256(f"{content_hash}|coacd {version}|{params.key()}|{PIPELINE}"
                         .encode()).hexdigest()
    return cache_dir() / "decompose" / f"{key[:32]}.npz"


def _dist_version(name: str) -> str:
    from importlib.metadata import version

    return version(name)


def decompose_parts(parts: Sequence[tuple[FloatArray, NDArray[np.int32]]],
                    params: DecomposeParams, content_hash: str) -> Decomposition:
    """Convex pieces of every part (vertices, faces), from the cache when there.

    ``content_hash`` identifies the file the parts came from (:func:`file_hash`).
    """
    from filelock import FileLock

    hulls = [_convex_hull(v, f) for v, f in parts]
    if all(h is not None for h in hulls):  # nothing to decompose: no cache entry either
        return Decomposition([[h] for h in hulls if h is not None], 0.0, None)
    path = _entry(content_hash, params)
    path.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(str(path) + ".lock", timeout=600):
        if path.is_file():
            try:
                return Decomposition(_load(path, len(parts)), 0.0, True)
            except (OSError, ValueError, KeyError):  # damaged entry: compute it again
                pass
        t0 = time.perf_counter()
        pieces = [convex_pieces(v, f, params) for v, f in parts]
        seconds = time.perf_counter() - t0
        tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
        arrays: dict[str, Any] = {f"p{i}_{j}": p for i, ps in enumerate(pieces)
                                  for j, p in enumerate(ps)}
        np.savez(tmp, parts=np.array([len(ps) for ps in pieces]), **arrays)
        os.replace(tmp, path)
    return Decomposition(pieces, seconds, False)


def _load(path: Path, n_parts: int) -> list[list[FloatArray]]:
    with np.load(path) as z:
        counts = z["parts"]
        if len(counts) != n_parts:
            raise ValueError("part count differs")
        return [[np.asarray(z[f"p{i}_{j}"], float) for j in range(int(c))]
                for i, c in enumerate(counts)]


def convex_pieces(vertices: FloatArray, faces: NDArray[np.int32], params: DecomposeParams
                  ) -> list[FloatArray]:
    """Vertex arrays of the convex pieces of one part [input units]; flat pieces dropped."""
    import trimesh

    convex = _convex_hull(vertices, faces)
    if convex is not None:
        return [convex]
    hull = trimesh.Trimesh(vertices, faces, process=False).convex_hull
    import coacd

    coacd.set_log_level("error")
    out = coacd.run_coacd(coacd.Mesh(np.asarray(vertices, float), np.asarray(faces, np.int32)),
                          threshold=params.threshold, max_convex_hull=params.max_pieces,
                          resolution=params.resolution, preprocess_resolution=30,
                          mcts_iterations=60, mcts_nodes=10, seed=0)
    pieces = []
    for v, f in out:
        try:
            vol = trimesh.Trimesh(v, f).convex_hull.volume
        except Exception:  # noqa: BLE001 - qhull fails on flat pieces
            continue
        if len(v) >= 4 and vol > 1e-6 * hull.volume:
            pieces.append(np.asarray(v, float))
    return pieces or [np.asarray(hull.vertices, float)]


def _convex_hull(vertices: FloatArray, faces: NDArray[np.int32]) -> FloatArray | None:
    """The hull's vertices if the part is convex (see :data:`CONVEX_RATIO`), else None."""
    import trimesh

    part = trimesh.Trimesh(vertices, faces, process=False)
    try:
        hull = part.convex_hull
    except Exception:  # noqa: BLE001 - qhull fails on flat parts
        return None
    if part.is_watertight and abs(part.volume) >= CONVEX_RATIO * hull.volume:
        return np.asarray(hull.vertices, float)
    return None
