"""The uncertainty-aware co-planarity rule (notes §10.1): β < max(β_max, min(k·σ_β, β_cap)),
used only when the primitives carry ``direction_sigma``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ega.geometry.contours import contour_relations
from ega.geometry.params import RelationParams
from ega.geometry.relations import cop, coplanar, coplanarity_angle, coplanarity_sigma
from ega.primitives import PrimitiveSet

CAMERA = np.array([0.0, 0.0, 1.0])


def pair(beta_deg: float, alpha_deg: float = 90.0, sigma_deg: float | None = None,
         position_sigma: float | None = None, d: float = 0.05) -> PrimitiveSet:
    """Π_0 at the origin along x·cos α + y·sin α (V along x); Π_1 at (d, 0, 0), its direction
    in the xy plane at α, tilted out of it by β (z)."""
    a, b = math.radians(alpha_deg), math.radians(beta_deg)
    t0 = [math.cos(a), math.sin(a), 0.0]
    t1 = [math.cos(a) * math.cos(b), math.sin(a) * math.cos(b), math.sin(b)]
    n = 2
    return PrimitiveSet.from_arrays(
        [[0, 0, 0], [d, 0, 0]], [t0, t1], [[0], [1]], CAMERA,
        direction_sigma=None if sigma_deg is None else np.full(n, math.radians(sigma_deg)),
        position_sigma=None if position_sigma is None else np.full(n, position_sigma))


FIRST, SECOND = np.array([0]), np.array([1])
P = RelationParams()


def test_angle_of_the_synthetic_pair_is_its_tilt() -> None:
    value, ok = cop(pair(15.0), FIRST, SECOND)
    assert ok[0] and coplanarity_angle(value)[0] == pytest.approx(math.radians(15.0))


def test_without_sigmas_the_rule_is_the_plain_threshold() -> None:
    prims = pair(15.0)
    assert coplanarity_sigma(prims, FIRST, SECOND) is None
    yes, ok = coplanar(prims, FIRST, SECOND, P.coplanarity_max_angle, P.coplanarity_sigma_factor,
                       P.coplanarity_max_angle_uncertain)
    assert ok[0] and not yes[0]
    yes, _ = coplanar(pair(8.0), FIRST, SECOND, P.coplanarity_max_angle, P.coplanarity_sigma_factor,
                      P.coplanarity_max_angle_uncertain)
    assert yes[0]


def test_sigma_of_perpendicular_edges_is_the_root_sum_of_squares() -> None:
    # α = 90°: each tilt ε of Θ_k out of its plane tilts n_k by ε
    sigma = coplanarity_sigma(pair(0.0, sigma_deg=3.0), FIRST, SECOND)
    assert sigma[0] == pytest.approx(math.radians(3.0) * math.sqrt(2.0))


def test_sigma_grows_as_one_over_sin_alpha() -> None:
    s90 = coplanarity_sigma(pair(0.0, 90.0, sigma_deg=2.0), FIRST, SECOND)[0]
    s30 = coplanarity_sigma(pair(0.0, 30.0, sigma_deg=2.0), FIRST, SECOND)[0]
    assert s30 == pytest.approx(2.0 * s90)  # 1 / sin 30° = 2


def test_sigma_matches_a_finite_difference_of_beta() -> None:
    # tilting Θ_1 by ε out of the plane changes β by ε / sin α (α = 40°)
    eps = math.radians(0.5)
    b0 = coplanarity_angle(cop(pair(0.0, 40.0), FIRST, SECOND)[0])[0]
    prims = pair(0.0, 40.0)
    t = prims.direction.copy()
    t[1] = t[1] + eps * np.array([0.0, 0.0, 1.0])
    tilted = PrimitiveSet.from_arrays(prims.position, t, [[0], [1]], CAMERA)
    b1 = coplanarity_angle(cop(tilted, FIRST, SECOND)[0])[0]
    assert (b1 - b0) == pytest.approx(eps / math.sin(math.radians(40.0)), rel=0.02)


def test_position_sigma_does_not_matter_for_parallel_edges() -> None:
    with_pos = coplanarity_sigma(pair(0.0, 60.0, sigma_deg=2.0, position_sigma=0.01), FIRST, SECOND)
    without = coplanarity_sigma(pair(0.0, 60.0, sigma_deg=2.0), FIRST, SECOND)
    assert with_pos[0] == pytest.approx(without[0])


def test_position_sigma_matters_for_non_parallel_edges() -> None:
    prims = PrimitiveSet.from_arrays(
        [[0, 0, 0], [0.05, 0, 0]], [[0, 1, 0], [1, 1, 0]], [[0], [1]], CAMERA,
        direction_sigma=np.zeros(2), position_sigma=np.full(2, 0.002))
    # cot 90° = 0, cot 45° = 1: σ_β = √2 · 2 mm · 1 / 5 cm
    assert coplanarity_sigma(prims, FIRST, SECOND)[0] == pytest.approx(math.sqrt(2) * 0.002 / 0.05)


@pytest.mark.parametrize(("beta", "sigma", "expected"), [
    (15.0, 1.0, False),   # 2σ_β = 2.8° < β_max: the plain threshold
    (15.0, 6.0, True),    # 2σ_β = 17° > β = 15°
    (30.0, 20.0, False),  # 2σ_β = 57°, capped at 25° < 30°
    (8.0, 0.0, True),     # below β_max whatever σ
])
def test_uncertainty_aware_rule(beta: float, sigma: float, expected: bool) -> None:
    yes, ok = coplanar(pair(beta, sigma_deg=sigma), FIRST, SECOND, P.coplanarity_max_angle,
                       P.coplanarity_sigma_factor, P.coplanarity_max_angle_uncertain)
    assert ok[0] and bool(yes[0]) is expected


def two_parallel_contours(beta_deg: float, sigma_deg: float | None) -> PrimitiveSet:
    """Two 5-primitive edges along y, 4 cm apart in x; the second tilted by β about x."""
    b = math.radians(beta_deg)
    ys = np.linspace(-0.02, 0.02, 5)
    pos = [[0.0, y, 0.0] for y in ys] + [[0.04, y * math.cos(b), y * math.sin(b)] for y in ys]
    d = [[0, 1, 0]] * 5 + [[0, math.cos(b), math.sin(b)]] * 5
    return PrimitiveSet.from_arrays(
        pos, d, [list(range(5)), list(range(5, 10))], CAMERA,
        direction_sigma=None if sigma_deg is None else np.full(10, math.radians(sigma_deg)))


def test_contour_relations_use_the_rule_only_with_sigmas() -> None:
    plain = contour_relations(two_parallel_contours(14.0, None), P)
    aware = contour_relations(two_parallel_contours(14.0, 6.0), P)
    sure = contour_relations(two_parallel_contours(14.0, 0.5), P)
    assert plain.associations[0] >= 3
    assert not plain.similar[0] and aware.similar[0] and not sure.similar[0]


def test_transform_keeps_the_sigmas() -> None:
    prims = pair(0.0, sigma_deg=2.0, position_sigma=0.003)
    T = np.eye(4)
    T[:3, 3] = (0.1, 0.2, 0.3)
    moved = prims.transformed(T)
    np.testing.assert_array_equal(moved.direction_sigma, prims.direction_sigma)
    np.testing.assert_array_equal(moved.position_sigma, prims.position_sigma)


def test_bad_sigmas_are_rejected() -> None:
    with pytest.raises(ValueError, match="direction_sigma"):
        PrimitiveSet.from_arrays([[0, 0, 0]], [[1, 0, 0]], [[0]], CAMERA,
                                 direction_sigma=[-1.0])
