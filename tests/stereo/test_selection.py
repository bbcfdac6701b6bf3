"""The vectorised selections of the edge pipeline agree with their plain definitions."""

from __future__ import annotations

import numpy as np
import pytest

from ega.vision_backends.stereo.extract import winner_take_all
from ega.vision_backends.stereo.idim import order_statistics, percentile


def greedy(uv: np.ndarray, score: np.ndarray, radius: float) -> list[int]:
    """One point at a time, best score first (stable), none within ``radius`` of an earlier."""
    accepted: list[int] = []
    for k in np.argsort(-score, kind="stable"):
        if all(((uv[k] - uv[a]) ** 2).sum() >= radius * radius for a in accepted):
            accepted.append(int(k))
    return accepted


@pytest.mark.parametrize("radius", [0.0, 1.0, 1.5, 2.5, 4.0, 6.1])
def test_winner_take_all_is_the_greedy_pass(radius: float) -> None:
    rng = np.random.default_rng(int(10 * radius))
    for trial in range(10):
        h, w = (int(x) for x in rng.integers(5, 24, 2))
        n = int(rng.integers(0, h * w))
        flat = rng.choice(h * w, n, replace=False)
        uv = np.column_stack([flat % w, flat // w]).astype(np.int64)
        # ties too: the stable order decides
        score = rng.random(n) if trial % 2 else rng.integers(0, 4, n).astype(float)
        assert winner_take_all(uv, score, radius, (h, w)).tolist() == greedy(uv, score, radius)


def test_winner_take_all_needs_distinct_pixels() -> None:
    with pytest.raises(ValueError, match="distinct"):
        winner_take_all(np.array([[3, 3], [3, 3]]), np.array([1.0, 2.0]), 2.0, (10, 10))


def test_order_statistics_and_percentile_are_exact() -> None:
    rng = np.random.default_rng(3)
    for n in (1, 2, 17, 1000, 40001):
        for x in (rng.random(n).astype(np.float32), np.zeros(n, np.float32),
                  rng.integers(0, 3, n).astype(np.float32)):
            ks = sorted({0, n // 2, int(0.95 * (n - 1)), n - 1})
            assert order_statistics(x, ks) == [float(v) for v in np.sort(x)[ks]]
            assert percentile(x, 95.0) == pytest.approx(float(np.percentile(x, 95.0)),
                                                        rel=1e-6)
