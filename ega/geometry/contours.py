"""Contour relations (DESIGN §5.1): associate facing primitives, aggregate, find similar pairs.

For every primitive a of contour A and every other contour B, the *associated* primitive of B is
the one closest to the line through X_a perpendicular to Θ_a, i.e. minimising |Θ_a·(X_b − X_a)|;
it is kept when that offset is within the tolerance of B (``association_offset_spacings`` of B's
median primitive spacing, or ``association_single_offset`` for a one-primitive contour).
Associations of A→B and B→A are pooled. A contour pair is *similar* (co-planar and co-colour)
when it has at least ``min_associations`` non-degenerate associations (or, for contours too
short to give that many, two per primitive of the shorter contour: both directions of each
facing pair) and at least ``contour_pass_fraction`` of them are co-planar and at least that
fraction co-colour.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ega.geometry.params import RelationParams
from ega.geometry.relations import coc, coplanar
from ega.primitives import PrimitiveSet

ROW_CHUNK = 1024
"""Rows of the dense member × member offset matrix handled at once (bounds memory)."""


@dataclass(frozen=True, eq=False)
class ContourRelations:
    """Relations of every contour pair that has at least one association.

    Attributes:
        pairs: (P, 2) contour indices, first < second.
        associations: (P,) non-degenerate associations pooled over both directions.
        cop_fraction: (P,) fraction of them that are co-planar.
        coc_fraction: (P,) fraction of them that are co-colour.
        similar: (P,) co-planar and co-colour contour pairs.
        contour_pairs: number of unordered contour pairs considered, C(C − 1)/2.
        facing: (M, 3) the co-planar and co-colour associations as (pair row, primitive of
            ``pairs[row, 0]``'s contour, of ``pairs[row, 1]``'s), each pair's in order along
            the stretch where its two contours face each other (:func:`facing_parents`).
    """

    pairs: NDArray[np.int64]
    associations: NDArray[np.int64]
    cop_fraction: NDArray[np.float64]
    coc_fraction: NDArray[np.float64]
    similar: NDArray[np.bool_]
    contour_pairs: int
    facing: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 3), np.int64))

    @property
    def similar_pairs(self) -> NDArray[np.int64]:
        """(S, 2) the similar contour pairs."""
        return self.pairs[self.similar]


def contour_spacing(prims: PrimitiveSet) -> NDArray[np.float64]:
    """(C,) median distance between consecutive primitives of each contour [m]; NaN if < 2."""
    out = np.full(prims.contour_count, np.nan)
    for k, c in enumerate(prims.contours):
        if len(c) > 1:
            out[k] = float(np.median(np.linalg.norm(np.diff(prims.position[c], axis=0), axis=1)))
    return out


def associate(
    prims: PrimitiveSet, params: RelationParams
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """All kept associations: (primitive a, primitive b, contour of a, contour of b)."""
    lengths = np.array([len(c) for c in prims.contours], dtype=np.int64)
    empty = np.zeros(0, dtype=np.int64)
    if prims.contour_count < 2 or lengths.sum() == 0:
        return empty, empty, empty, empty
    members = np.concatenate(prims.contours)
    label = np.repeat(np.arange(prims.contour_count), lengths)
    nonempty = lengths > 0
    starts = (np.cumsum(lengths) - lengths)[nonempty]
    seg_contour = np.arange(prims.contour_count)[nonempty]
    spacing = contour_spacing(prims)
    tol = np.where(np.isfinite(spacing), params.association_offset_spacings * spacing,
                   params.association_single_offset)
    X = prims.position[members]
    T = prims.direction[members]
    own = np.einsum("ij,ij->i", T, X)  # Θ_a · X_a
    seg_of_member = np.searchsorted(seg_contour, label)
    seg_len = lengths[nonempty]
    seg_tol = tol[seg_contour]
    out_a, out_b, out_ca, out_cb = [], [], [], []
    for lo in range(0, len(members), ROW_CHUNK):
        hi = min(lo + ROW_CHUNK, len(members))
        # (rows, M): |Θ_a·(X_b − X_a)|, to 1e-9 m so that a tie (a corner primitive as far from
        # two of B's) stays a tie after a rigid motion and the first of them wins
        offset = np.round(np.abs(T[lo:hi] @ X.T - own[lo:hi, None]), 9)
        best = np.minimum.reduceat(offset, starts, axis=1)  # (rows, segments)
        best[np.arange(hi - lo), seg_of_member[lo:hi]] = np.inf  # not with its own contour
        r, s = np.nonzero(best <= seg_tol[None, :])
        out_a.append(members[lo + r])
        out_b.append(members[_segment_argmin(offset, r, s, starts, seg_len)])
        out_ca.append(label[lo + r])
        out_cb.append(seg_contour[s])
    return (
        np.concatenate(out_a),
        np.concatenate(out_b),
        np.concatenate(out_ca),
        np.concatenate(out_cb),
    )


def _segment_argmin(offset: NDArray, rows: NDArray, segs: NDArray, starts: NDArray,
                    seg_len: NDArray, batch: int = 4096) -> NDArray[np.int64]:
    """Column of the first minimum of ``offset[row]`` within each segment ``seg`` (batched by
    segment length, so one long contour does not pad every other one)."""
    out = np.empty(len(rows), dtype=np.int64)
    order = np.argsort(seg_len[segs], kind="stable")
    for lo in range(0, len(order), batch):
        pick = order[lo:lo + batch]
        r, sg = rows[pick], segs[pick]
        n = seg_len[sg]
        width = np.arange(int(n.max()))
        cols = starts[sg][:, None] + np.minimum(width[None, :], n[:, None] - 1)
        vals = np.where(width[None, :] < n[:, None], offset[r[:, None], cols], np.inf)
        out[pick] = starts[sg] + np.argmin(vals, axis=1)
    return out


def contour_relations(prims: PrimitiveSet, params: RelationParams) -> ContourRelations:
    """Relations of all contour pairs (vectorised over associations)."""
    n_contours = prims.contour_count
    lengths = np.array([len(c) for c in prims.contours], dtype=np.int64)
    a, b, ca, cb = associate(prims, params)
    is_coplanar, ok = coplanar(prims, a, b, params.coplanarity_max_angle,
                               params.coplanarity_sigma_factor,
                               params.coplanarity_max_angle_uncertain)
    cocolour = ok & (coc(prims, a, b, params.colour_model) >= params.cocolour_min)
    key = np.minimum(ca, cb) * n_contours + np.maximum(ca, cb)
    size = max(n_contours * n_contours, 1)
    n_assoc = np.bincount(key, weights=ok, minlength=size)
    n_cop = np.bincount(key, weights=is_coplanar, minlength=size)
    n_coc = np.bincount(key, weights=cocolour, minlength=size)
    seen = np.unique(key)
    pairs = np.stack([seen // max(n_contours, 1), seen % max(n_contours, 1)], axis=1)
    assoc = n_assoc[seen]
    safe = np.maximum(assoc, 1)
    cop_fraction = n_cop[seen] / safe
    coc_fraction = n_coc[seen] / safe
    shorter = np.minimum(lengths[pairs[:, 0]], lengths[pairs[:, 1]])
    required = np.minimum(params.min_associations, 2 * shorter)
    similar = (
        (assoc >= np.maximum(required, 1))
        & (cop_fraction >= params.contour_pass_fraction)
        & (coc_fraction >= params.contour_pass_fraction)
    )
    passed = is_coplanar & cocolour
    return ContourRelations(
        pairs=pairs.astype(np.int64).reshape(-1, 2),
        associations=assoc.astype(np.int64),
        cop_fraction=cop_fraction,
        coc_fraction=coc_fraction,
        similar=similar,
        contour_pairs=n_contours * (n_contours - 1) // 2,
        facing=_facing_stretches(prims, a[passed], b[passed], ca[passed], cb[passed],
                                 np.searchsorted(seen, key[passed])),
    )


def _facing_stretches(prims: PrimitiveSet, a: NDArray, b: NDArray, ca: NDArray, cb: NDArray,
                      row: NDArray) -> NDArray[np.int64]:
    """(M, 3) rows (contour pair row, primitive of the lower contour, of the higher): the
    associations that passed, each pair's in order along the stretch where its contours face
    each other. A pair's stretch is read on the lower contour's side (its own associations,
    A → B) when it has any, else on the other's."""
    if not len(a):
        return np.zeros((0, 3), dtype=np.int64)
    where = np.zeros(len(prims) + 1, dtype=np.int64)
    for c in prims.contours:
        where[c] = np.arange(len(c))
    from_lower = ca < cb
    order = np.lexsort((where[a], ~from_lower, row))
    r, side = row[order], from_lower[order]
    # keep one side per pair: the first side in the order (the lower contour's when it has any)
    first_of_row = np.r_[True, r[1:] != r[:-1]]
    row_side = side[np.maximum.accumulate(np.where(first_of_row, np.arange(len(r)), 0))]
    keep = order[side == row_side]
    lower = np.where(from_lower[keep], a[keep], b[keep])
    higher = np.where(from_lower[keep], b[keep], a[keep])
    return np.stack([row[keep], lower, higher], axis=1).astype(np.int64)


def facing_parents(relations: ContourRelations, prims: PrimitiveSet, per_pair: int = 1,
                   min_spacing: float = 0.0) -> tuple[NDArray[np.int64], NDArray[np.int64],
                                                       NDArray[np.int64]]:
    """Parent pairs of the similar contour pairs: (K,) pair rows, (K,) parents on the lower
    contour, (K,) on the higher.

    Each pair gives the facing association in the middle of its stretch and, with
    ``per_pair`` > 1, more at the quantiles (k + ½)/``per_pair`` of the stretch, each at least
    ``min_spacing`` [m] from the ones already taken (so a short stretch gives one)."""
    f = relations.facing
    f = f[relations.similar[f[:, 0]]] if len(f) else f
    rows: list[int] = []
    lo: list[int] = []
    hi: list[int] = []
    starts = np.flatnonzero(np.r_[True, f[1:, 0] != f[:-1, 0]]) if len(f) else np.zeros(0, int)
    for s, e in zip(starts, np.r_[starts[1:], len(f)][:len(starts)], strict=True):
        n = e - s
        picks = [s + n // 2] + [s + min(n - 1, int((k + 0.5) * n / per_pair))
                                for k in range(per_pair) if per_pair > 1]
        taken: list[int] = []
        for p in picks:
            x = prims.position[f[p, 1]]
            if all(np.linalg.norm(x - prims.position[f[t, 1]]) >= max(min_spacing, 1e-9)
                   for t in taken):
                taken.append(p)
        rows += [int(f[t, 0]) for t in taken]
        lo += [int(f[t, 1]) for t in taken]
        hi += [int(f[t, 2]) for t in taken]
    as_int = lambda v: np.asarray(v, dtype=np.int64)  # noqa: E731
    return as_int(rows), as_int(lo), as_int(hi)


def parent_primitives(prims: PrimitiveSet) -> NDArray[np.int64]:
    """(C,) the middle primitive of each contour (index ``len // 2``), −1 for empty contours."""
    return np.array([c[len(c) // 2] if len(c) else -1 for c in prims.contours], dtype=np.int64)
