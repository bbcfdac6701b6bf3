"""Edges at a depth jump, matched on their near side only (a one-sided window).

At an occluding edge the two views see different background beside it: the edge matcher
compares phase and colour of both sides, and SGBM's square windows straddle the jump, so
neither is reliable there: on the rendered piles most left primitives at a jump were not
matched at all, and the edge matches there lay a median 8–14 mm behind the near surface. The
near side — the side with the larger dense disparity — is the same surface in both views. A
patch of samples on the near side, from half a pixel off the edge (the first pixel that is
all near side) inwards, in all three colour channels, is compared with the right image
shifted by each disparity of the dense window around the primitive (zero-mean normalised
cross-correlation, ZNCC, every ``near_side_step`` px, a parabola through the peak); the best
shift is kept when its ZNCC reaches ``near_side_min_score``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.stereo.idim import sample
from ega.vision_backends.stereo.params import ReconParams

F64 = NDArray[np.float64]


def near_side_normals(uv: F64, theta: F64, disparity: NDArray, offset: float) -> F64:
    """(N, 2) unit image normals of the primitives (uv, θ) pointing to their near side: the
    side where ``disparity`` (H, W) [px, NaN = none], ``offset`` px off the edge, is larger."""
    n = np.column_stack([np.sin(theta), -np.cos(theta)])
    filled = np.where(np.isfinite(disparity), disparity, -1.0).astype(np.float32, copy=False)
    plus = sample(filled, uv[:, 0] + offset * n[:, 0], uv[:, 1] + offset * n[:, 1])
    minus = sample(filled, uv[:, 0] - offset * n[:, 0], uv[:, 1] - offset * n[:, 1])
    return np.where((plus >= minus)[:, None], n, -n)


def near_side_disparity(left: NDArray[np.uint8], right: NDArray[np.uint8], uv: F64,
                        theta: F64, disparity: NDArray, low: F64, high: F64,
                        params: ReconParams | None = None) -> tuple[F64, F64, F64]:
    """Disparity [px] of each left primitive (uv (N, 2), θ (N,)) from a window on its near
    side, searched over [low − tolerance, high + tolerance] (N,) [px] in the rectified pair
    ``left``, ``right`` (RGB uint8); ``disparity`` (H, W) the dense match at full scale that
    tells the near side. Returns (disparity, ZNCC score, near-side normal (N, 2)); disparity
    NaN where the range is empty or the patch has no contrast."""
    p = params or ReconParams()
    n = len(uv)
    nf = near_side_normals(uv, theta, disparity, p.near_side_offset)
    if n == 0:
        return np.zeros(0), np.zeros(0), nf
    t = np.column_stack([np.cos(theta), np.sin(theta)])
    along = np.arange(-p.near_side_length, p.near_side_length + 1, dtype=np.float64)
    into = 0.5 + np.arange(p.near_side_depth, dtype=np.float64)  # the near side's pixels only
    pts = (uv[:, None, None, :] + along[None, :, None, None] * t[:, None, None, :]
           + into[None, None, :, None] * nf[:, None, None, :]).reshape(n, -1, 2)
    s = pts.shape[1]
    lf, rf = (np.ascontiguousarray(img[..., :3], dtype=np.float32) for img in (left, right))
    a = sample(lf, pts[..., 0], pts[..., 1]).reshape(n, 3 * s).astype(np.float64)
    a -= a.mean(axis=1, keepdims=True)
    a_norm = np.linalg.norm(a, axis=1)
    start = low - p.near_side_tolerance
    span = high - low + 2 * p.near_side_tolerance
    ok = np.isfinite(span) & (span >= 0) & (a_norm > 1e-6)
    steps = np.floor(np.where(ok, span, 0.0) / p.near_side_step).astype(np.int64) + 1
    steps = np.where(ok, steps, 0)
    out, score = np.full(n, np.nan), np.full(n, -1.0)
    j_max = int(steps.max()) if n else 0
    if j_max == 0:
        return out, score, nf
    shifts = np.where(ok, start, 0.0)[:, None] + p.near_side_step * np.arange(j_max)[None, :]
    rows = np.flatnonzero(ok)
    rows = rows[np.argsort(steps[rows], kind="stable")]  # similar search lengths together
    zncc = np.full((n, j_max), -np.inf)
    for k0 in range(0, len(rows), 64):  # bounded memory: 64 primitives × their shifts at once
        k = rows[k0:k0 + 64]
        j_k = int(steps[k].max())
        q_u = pts[k, None, :, 0] - shifts[k, :j_k, None]
        q_v = np.broadcast_to(pts[k, None, :, 1], q_u.shape)
        b = sample(rf, q_u, q_v).reshape(len(k), j_k, 3 * s).astype(np.float64)
        b -= b.mean(axis=2, keepdims=True)
        num = np.einsum("kjs,ks->kj", b, a[k])
        den = np.linalg.norm(b, axis=2) * a_norm[k, None]
        z = num / np.maximum(den, 1e-9)
        z[np.arange(j_k)[None, :] >= steps[k, None]] = -np.inf
        zncc[k, :j_k] = z
    best = np.argmax(zncc, axis=1)
    peak = zncc[np.arange(n), best]
    left_z = zncc[np.arange(n), np.maximum(best - 1, 0)]
    right_z = zncc[np.arange(n), np.minimum(best + 1, j_max - 1)]
    inner = (best > 0) & (best < steps - 1)
    curv = left_z - 2 * peak + right_z
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.where(inner & (curv < 0), 0.5 * (left_z - right_z) / np.where(
            curv < 0, curv, -1.0), 0.0)
    found = ok & np.isfinite(peak)
    out[found] = (shifts[np.arange(n), best] + p.near_side_step * np.clip(delta, -0.5, 0.5))[found]
    score[found] = peak[found]
    return out, score, nf
