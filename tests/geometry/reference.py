"""A plain-loop reference of the contour relations: slow, obvious, used to check the vectorised
implementation and as the benchmark's baseline."""

from __future__ import annotations

import numpy as np

from ega.geometry.contours import contour_spacing
from ega.geometry.params import RelationParams
from ega.primitives import PrimitiveSet


def reference_similar_pairs(prims: PrimitiveSet, params: RelationParams) -> set[tuple[int, int]]:
    """The similar contour pairs, computed one association at a time."""
    spacing = contour_spacing(prims)
    tol = [params.association_offset_spacings * s if np.isfinite(s)
           else params.association_single_offset for s in spacing]
    side = prims.side_normals()
    counts: dict[tuple[int, int], list[int]] = {}
    for A, ca in enumerate(prims.contours):
        for B, cb in enumerate(prims.contours):
            if A == B or len(cb) == 0:
                continue
            for a in ca:
                offsets = [abs(prims.direction[a] @ (prims.position[b] - prims.position[a]))
                           for b in cb]
                k = int(np.argmin(offsets))
                if offsets[k] > tol[B]:
                    continue
                b = int(cb[k])
                v = prims.position[b] - prims.position[a]
                ni = np.cross(prims.direction[a], v)
                nj = np.cross(prims.direction[b], v)
                if np.linalg.norm(ni) <= 1e-9 or np.linalg.norm(nj) <= 1e-9:
                    continue
                cop = (ni / np.linalg.norm(ni)) @ (nj / np.linalg.norm(nj))
                ca_col = prims.color_left[a] if side[a] @ v > 0 else prims.color_right[a]
                cb_col = prims.color_left[b] if side[b] @ -v > 0 else prims.color_right[b]
                coc = 1 - np.linalg.norm(ca_col - cb_col) / np.sqrt(3)
                key = (min(A, B), max(A, B))
                n = counts.setdefault(key, [0, 0, 0])
                n[0] += 1
                n[1] += abs(cop) >= params.cop_min
                n[2] += coc >= params.cocolour_min
    return {
        key for key, (n, n_cop, n_coc) in counts.items()
        if n >= params.min_associations and n_cop / n >= params.contour_pass_fraction
        and n_coc / n >= params.contour_pass_fraction
    }
