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

from ega.geometry.relations import coc, coplanar
from ega.params import RelationParams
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
        facing: (P, 2) the facing primitive pair (one of ``pairs[:, 0]``'s contour, one of
            ``pairs[:, 1]``'s) in the middle of the stretch where the two contours face each
            other: the middle one, along its contour, of the co-planar and co-colour
            associations (−1 where there is none). See :func:`facing_parents`.
    """

    pairs: NDArray[np.int64]
    associations: NDArray[np.int64]
    cop_fraction: NDArray[np.float64]
    coc_fraction: NDArray[np.float64]
    similar: NDArray[np.bool_]
    contour_pairs: int
    facing: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 2), np.int64))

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
    cocolour = ok & (coc(prims, a, b) >= params.cocolour_min)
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
        facing=_middle_associations(prims, a[passed], b[passed], ca[passed], cb[passed],
                                    np.searchsorted(seen, key[passed]), len(seen)),
    )


def _middle_associations(prims: PrimitiveSet, a: NDArray, b: NDArray, ca: NDArray,
                         cb: NDArray, row: NDArray, n_rows: int) -> NDArray[np.int64]:
    """(n_rows, 2) per contour pair (``row`` of each association), the association in the
    middle of the pair's facing stretch, as (primitive of the lower contour, of the higher).

    Associations are taken from the lower contour's side when it has any (A → B), else from
    the other; "middle" is the median position of their own primitive along its contour."""
    out = np.full((n_rows, 2), -1, dtype=np.int64)
    if not len(a):
        return out
    where = np.zeros(len(prims) + 1, dtype=np.int64)
    for c in prims.contours:
        where[c] = np.arange(len(c))
    from_lower = ca < cb
    # per row: prefer the lower contour's own associations (from_lower), median along it
    order = np.lexsort((where[a], ~from_lower, row))
    r = row[order]
    first = np.flatnonzero(np.r_[True, r[1:] != r[:-1]])
    side = from_lower[order]
    count = np.array([np.sum(side[s:e] == side[s]) for s, e in
                      zip(first, np.r_[first[1:], len(r)], strict=True)])
    pick = order[first + count // 2]
    lower = np.where(from_lower[pick], a[pick], b[pick])
    higher = np.where(from_lower[pick], b[pick], a[pick])
    out[row[pick], 0], out[row[pick], 1] = lower, higher
    return out


def parent_primitives(prims: PrimitiveSet) -> NDArray[np.int64]:
    """(C,) the middle primitive of each contour (index ``len // 2``), −1 for empty contours."""
    return np.array([c[len(c) // 2] if len(c) else -1 for c in prims.contours], dtype=np.int64)
