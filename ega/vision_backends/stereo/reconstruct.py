"""3D primitives by intersecting back-projected planes (Wolff 1989; Pugeault et al. 2008; notes §8).

Orientation: Θ ∝ π_L[:3] × π_R[:3], the line common to the planes through each camera centre and
its image line. Position: the left viewing ray meets the right primitive's plane, which is immune
to the aperture problem (a right primitive shifted along its own line gives the same plane).
Θ's sign is chosen so that it projects onto the left image along the left primitive's
d = (cos θ_L, sin θ_L); with that sign the primitive set's side s = normalize((C − X) × Θ)
projects onto n_left = (sin θ_L, −cos θ_L), so ``color_left`` of the 3D primitive is the 2D
``color_left`` (test: ``tests/stereo/test_colour_sides.py``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.stereo.extract import Primitives2D
from ega.vision_backends.stereo.idim import nearest_pixel
from ega.vision_backends.stereo.match import Matches
from ega.vision_backends.stereo.params import ReconParams

F64 = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Primitives3D:
    """M reconstructed primitives in the rectified left frame.

    Attributes:
        position: (M, 3) X [m].
        direction: (M, 3) unit Θ, projecting along the left primitive's d.
        phase: (M,) circular mean of the two 2D phases [rad].
        color_left, color_middle, color_right: (M, 3) RGB in [0, 1], averaged over both views.
        color_confidence: (M, 3) mean confidences of the three colours.
        position_cov: (M, 3, 3) first-order covariance of X [m²].
        direction_cov: (M, 3, 3) first-order covariance of Θ.
        confidence: (M,) S · √(conf_L · conf_R).
        source: (M, 2) indices of the left and right 2D primitives.
    """

    position: F64
    direction: F64
    phase: F64
    color_left: F64
    color_middle: F64
    color_right: F64
    color_confidence: F64
    position_cov: F64
    direction_cov: F64
    confidence: F64
    source: NDArray[np.int64]

    def __len__(self) -> int:
        return len(self.position)


def cross(a: F64, b: F64) -> F64:
    """Row-wise a × b of (N, 3) arrays: ``np.cross``'s arithmetic without its per-call set-up
    (which costs more than the products at these sizes)."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    return np.column_stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def back_planes(P: F64, uv: F64, theta: F64) -> F64:
    """(N, 4) planes Pᵀ l through the camera centre and the image lines (uv, θ)."""
    xh = np.column_stack([uv, np.ones(len(uv))])
    dh = np.column_stack([np.cos(theta), np.sin(theta), np.zeros(len(uv))])
    return cross(xh, dh) @ P


def intersect(P1: F64, P2: F64, uv_l: F64, th_l: F64, uv_r: F64, th_r: F64
              ) -> tuple[F64, F64, F64, F64]:
    """Plane-intersection reconstruction of N line elements.

    Returns X (N, 3) [m], unit Θ (N, 3) aligned with the left image direction, the sine of the
    angle between the two planes (N,), and the ray/plane denominator (N,) (0: degenerate).
    """
    pi_l, pi_r = back_planes(P1, uv_l, th_l), back_planes(P2, uv_r, th_r)
    n_l, n_r = pi_l[:, :3], pi_r[:, :3]
    t = cross(n_l, n_r)
    norm_t = np.linalg.norm(t, axis=1)
    sin_angle = norm_t / np.maximum(np.linalg.norm(n_l, axis=1) * np.linalg.norm(n_r, axis=1),
                                    1e-300)
    t = t / np.maximum(norm_t, 1e-300)[:, None]
    M_inv = np.linalg.inv(P1[:, :3])
    C = -M_inv @ P1[:, 3]
    rays = np.column_stack([uv_l, np.ones(len(uv_l))]) @ M_inv.T
    denom = np.einsum("ij,ij->i", n_r, rays)
    lam = -(n_r @ C + pi_r[:, 3]) / np.where(np.abs(denom) > 1e-300, denom, 1e-300)
    X = C + lam[:, None] * rays
    return X, align_with_image(P1, X, t, th_l), sin_angle, denom


def align_with_image(P: F64, X: F64, t: F64, theta: F64) -> F64:
    """Directions t (N, 3) at X (N, 3), each flipped so that its image under P (3, 4) points
    along d = (cos θ, sin θ)."""
    a = np.column_stack([X, np.ones(len(X))]) @ P.T
    b = t @ P[:, :3].T
    img_dir = b[:, :2] * a[:, 2:3] - a[:, :2] * b[:, 2:3]
    d = np.column_stack([np.cos(theta), np.sin(theta)])
    flip = np.einsum("ij,ij->i", img_dir, d) < 0
    out = t.copy()
    out[flip] *= -1.0
    return out


def refine_directions(P1: F64, X: F64, t: F64, uv_l: F64, th_l: F64,
                      contours: list[NDArray[np.int64]], window: int) -> F64:
    """Θ from the 3D contour instead of the plane intersection (notes §8, refinement by
    grouping): the principal axis of the positions of each primitive's ±``window`` contour
    neighbours, projected into its left back-projected plane (which keeps the accurate image
    direction and takes only the depth slope from the neighbours). Primitives outside
    contours, or with fewer than 3 points in their window, keep their Θ."""
    out = t.copy()
    if window <= 0:
        return out
    normals = back_planes(P1, uv_l, th_l)[:, :3]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    usable = [c for c in contours if len(c) >= 3]  # disjoint, as link_contours makes them
    if usable:
        # every window as its start in the concatenated contours and its length
        lengths = np.array([len(c) for c in usable])
        offsets = np.repeat(np.cumsum(lengths) - lengths, lengths)
        k = np.arange(lengths.sum()) - offsets  # position within its contour
        end = np.repeat(lengths, lengths)
        start = offsets + np.maximum(0, k - window)
        size = offsets + np.minimum(end, k + window + 1) - start
        members = np.concatenate(usable)
        for m in np.unique(size):  # one batch of SVDs per window length
            sel = np.flatnonzero(size == m)
            pts = X[members[start[sel, None] + np.arange(m)]]
            pts = pts - pts.mean(axis=1, keepdims=True)
            axis = np.linalg.svd(pts, full_matrices=False)[2][:, 0]
            i = members[sel]
            axis = axis - (axis * normals[i]).sum(axis=1, keepdims=True) * normals[i]
            norm = np.linalg.norm(axis, axis=1)
            ok = norm > 1e-9
            out[i[ok]] = axis[ok] / norm[ok, None]
    return align_with_image(P1, X, out, th_l)


def _covariances(P1: F64, P2: F64, pl: Primitives2D, pr: Primitives2D, il: NDArray,
                 ir: NDArray, params: ReconParams) -> tuple[F64, F64]:
    """First-order Σ_X, Σ_Θ from σ⊥ across each 2D edge and σ_θ, by central differences."""
    uv_l, th_l, uv_r, th_r = pl.uv[il], pl.theta[il], pr.uv[ir], pr.theta[ir]
    n_l, n_r = pl.left_normal[il], pr.left_normal[ir]
    h_x, h_t = 0.05, 1e-3
    cov_x = np.zeros((len(il), 3, 3))
    cov_t = np.zeros((len(il), 3, 3))
    perturbations = (
        (lambda e: (uv_l + e * n_l, th_l, uv_r, th_r), h_x, params.sigma_perpendicular),
        (lambda e: (uv_l, th_l + e, uv_r, th_r), h_t, params.sigma_theta),
        (lambda e: (uv_l, th_l, uv_r + e * n_r, th_r), h_x, params.sigma_perpendicular),
        (lambda e: (uv_l, th_l, uv_r, th_r + e), h_t, params.sigma_theta),
    )
    n = len(il)
    batch = [args(sign * h) for args, h, _ in perturbations for sign in (1.0, -1.0)]
    if n != 1:  # the eight reconstructions in one call
        xs, ts, _, _ = intersect(P1, P2, *(np.concatenate(a) for a in zip(*batch, strict=True)))
    else:  # one by one: numpy multiplies a single row apart, rounded differently
        xs, ts = (np.concatenate(a) for a in zip(*(intersect(P1, P2, *b)[:2] for b in batch),
                                                 strict=True))
    xs, ts = xs.reshape(len(perturbations), 2, n, 3), ts.reshape(len(perturbations), 2, n, 3)
    for (_, h, sigma), (xp, xm), (tp, tm) in zip(perturbations, xs, ts, strict=True):
        jx = (xp - xm) / (2.0 * h) * sigma
        jt = (tp - tm) / (2.0 * h) * sigma
        cov_x += jx[:, :, None] * jx[:, None, :]
        cov_t += jt[:, :, None] * jt[:, None, :]
    return cov_x, cov_t


def reconstruct(P1: F64, P2: F64, pl: Primitives2D, pr: Primitives2D, matches: Matches,
                z_range: tuple[float, float], params: ReconParams | None = None) -> Primitives3D:
    """3D primitives of the accepted matches (rectified left frame), dropping degenerate ones:
    planes closer than ``min_plane_angle``, depth outside ``z_range`` [m]."""
    p = params or ReconParams()
    il, ir = matches.left, matches.right
    X, t, sin_angle, denom = intersect(P1, P2, pl.uv[il], pl.theta[il], pr.uv[ir], pr.theta[ir])
    ok = ((sin_angle >= np.sin(p.min_plane_angle)) & (np.abs(denom) > 1e-12)
          & (X[:, 2] >= z_range[0]) & (X[:, 2] <= z_range[1]) & np.all(np.isfinite(X), axis=1))
    il, ir, X, t = il[ok], ir[ok], X[ok], t[ok]
    cov_x, cov_t = _covariances(P1, P2, pl, pr, il, ir, p)
    phase = np.angle(np.exp(1j * pl.phase[il]) + np.exp(1j * pr.phase[ir]))
    conf = matches.similarity[ok] * np.sqrt(pl.confidence[il] * pr.confidence[ir])
    return Primitives3D(
        position=X, direction=t, phase=phase,
        color_left=0.5 * (pl.color_left[il] + pr.color_left[ir]),
        color_middle=0.5 * (pl.color_middle[il] + pr.color_middle[ir]),
        color_right=0.5 * (pl.color_right[il] + pr.color_right[ir]),
        color_confidence=0.5 * (pl.color_confidence[il] + pr.color_confidence[ir]),
        position_cov=cov_x, direction_cov=cov_t, confidence=conf,
        source=np.column_stack([il, ir]).astype(np.int64),
    )


def concatenate(parts: list[Primitives3D]) -> Primitives3D:
    """One :class:`Primitives3D` of several, in order."""
    names = [f.name for f in dataclasses.fields(Primitives3D)]
    return Primitives3D(**{n: np.concatenate([getattr(p, n) for p in parts]) for n in names})


def subset(rec: Primitives3D, keep: NDArray[np.bool_]) -> Primitives3D:
    """The primitives of ``rec`` where ``keep`` (M,) is true, in order."""
    names = [f.name for f in dataclasses.fields(Primitives3D)]
    return Primitives3D(**{n: getattr(rec, n)[keep] for n in names})


def dense_is_unambiguous(pl: Primitives2D, left: NDArray[np.int64], disparity: NDArray,
                         spread: NDArray, params: ReconParams | None = None
                         ) -> NDArray[np.bool_]:
    """(N,) for left primitives ``left``: the dense disparity at the primitive is measured and
    its neighbourhood spans at most ``params.dense_spread`` [px] (not across a depth jump)."""
    p = params or ReconParams()
    u, v = nearest_pixel(pl.uv[left], disparity.shape)
    d = disparity[v, u]
    return np.isfinite(d) & (d > 0) & (spread[v, u] <= p.dense_spread)


def yield_to_dense(rec: Primitives3D, pl: Primitives2D, disparity: NDArray, spread: NDArray,
                   params: ReconParams | None = None) -> NDArray[np.bool_]:
    """(M,) the edge matches of ``rec`` whose tangent lies closer than
    ``params.dense_below_angle`` to the rows, where the dense depth is unambiguous: their
    disparity is uncertain by σ⊥ / sin α (5.8× the edge's σ⊥ at 10°), the dense match's is
    not."""
    p = params or ReconParams()
    left = rec.source[:, 0]
    near_rows = np.abs(np.sin(pl.theta[left])) < np.sin(p.dense_below_angle)
    return near_rows & (rec.source[:, 1] >= 0) & dense_is_unambiguous(pl, left, disparity,
                                                                       spread, p)


def from_dense(P1: F64, pl: Primitives2D, left: NDArray[np.int64], disparity: NDArray,
               spread: NDArray, focal: float, baseline: float, z_range: tuple[float, float],
               params: ReconParams | None = None) -> Primitives3D:
    """3D primitives of left primitives ``left`` whose depth comes from a dense match:
    ``disparity`` (H, W) [px, full scale, NaN = none] and ``spread`` (H, W) the range of the
    dense disparities around each pixel [px]. Kept where the disparity at the primitive is
    measured and its neighbourhood spans at most ``params.dense_spread`` (no depth jump);
    see :func:`at_disparities`."""
    p = params or ReconParams()
    u, v = nearest_pixel(pl.uv[left], disparity.shape)
    d = disparity[v, u]
    ok = dense_is_unambiguous(pl, left, disparity, spread, p)
    return at_disparities(P1, pl, left[ok], d[ok], disparity, np.zeros((int(ok.sum()), 2)),
                          focal, baseline, z_range, p)


def at_disparities(P1: F64, pl: Primitives2D, left: NDArray[np.int64], d: F64,
                   disparity: NDArray, offset: F64, focal: float, baseline: float,
                   z_range: tuple[float, float], params: ReconParams | None = None
                   ) -> Primitives3D:
    """3D primitives of left primitives ``left`` at disparities ``d`` (N,) [px], kept inside
    ``z_range``: X = z K⁻¹ (u, v, 1) with z = f·B / d; Θ from the dense ``disparity`` (H, W)
    ±``dense_step`` px along the 2D tangent, sampled ``offset`` (N, 2) [px] off the edge (its
    own depth where those are missing or across a jump), aligned with the left image
    direction. Σ_X from σ_d = ``dense_sigma`` along the ray and σ⊥ across it; σ_Θ =
    ``dense_direction_sigma``; confidence half the 2D one. ``source[:, 1]`` is −1 (no right
    primitive)."""
    p = params or ReconParams()
    z = focal * baseline / np.where(d > 0, d, np.nan)
    keep = np.isfinite(z) & (z >= z_range[0]) & (z <= z_range[1])
    left, d, z, offset = left[keep], d[keep], z[keep], offset[keep]
    uv = pl.uv[left]
    K_inv = np.linalg.inv(P1[:, :3])
    rays = np.column_stack([uv, np.ones(len(uv))]) @ K_inv.T  # z = 1 on each ray
    X = rays * z[:, None]
    theta = pl.theta[left]
    tangent = np.column_stack([np.cos(theta), np.sin(theta)])
    ends = []
    for sign in (-1.0, 1.0):
        q = uv + sign * p.dense_step * tangent
        probe = q + offset
        qu, qv = nearest_pixel(probe, disparity.shape)
        dq = disparity[qv, qu]
        zq = np.where(np.isfinite(dq) & (np.abs(dq - d) <= p.dense_spread), focal * baseline
                      / np.where(dq > 0, dq, 1.0), z)  # a jump or a hole: the same depth
        ends.append((np.column_stack([q, np.ones(len(q))]) @ K_inv.T) * zq[:, None])
    t = ends[1] - ends[0]
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    t = align_with_image(P1, X, t, theta)
    r_hat = rays / np.linalg.norm(rays, axis=1, keepdims=True)
    sigma_z = z * z / (focal * baseline) * p.dense_sigma
    sigma_lat = z / focal * p.sigma_perpendicular
    eye = np.eye(3)[None]
    along = r_hat[:, :, None] * r_hat[:, None, :]
    cov_x = (sigma_z / np.maximum(r_hat[:, 2], 1e-6))[:, None, None] ** 2 * along + \
        (sigma_lat ** 2)[:, None, None] * (eye - along)
    cov_t = p.dense_direction_sigma ** 2 * (eye - t[:, :, None] * t[:, None, :])
    n = len(left)
    return Primitives3D(
        position=X, direction=t, phase=pl.phase[left].copy(),
        color_left=pl.color_left[left], color_middle=pl.color_middle[left],
        color_right=pl.color_right[left], color_confidence=pl.color_confidence[left],
        position_cov=cov_x, direction_cov=cov_t, confidence=0.5 * pl.confidence[left],
        source=np.column_stack([left, np.full(n, -1)]).astype(np.int64))
