"""The paper's evaluation protocol (§7): random train/test splits of the evaluated attempts;
the ``top`` test grasps the network scores highest against ``top`` random test grasps; success
ratio of each, repeated; mean ± sd. Unstable grasps are left out of training (not of testing).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.errors import EgaError
from ega.learning.features import FEATURE_NAMES
from ega.learning.rbf import RBFNetwork, RBFParams, train
from ega.outcome import PAPER_LABELS

EVALUATED = PAPER_LABELS
"""Labels of attempts that were carried out (``aborted`` ones were not, and are ignored)."""


@dataclass(frozen=True, eq=False)
class Dataset:
    """Evaluated attempts as arrays: features (N, 5), EGA type (N,), sensed label (N,)."""

    features: NDArray[np.float64]
    ega: NDArray[np.int64]
    label: NDArray[np.str_]

    @property
    def success(self) -> NDArray[np.float64]:
        """(N,) 1 for a successful grasp, else 0."""
        return (self.label == "successful").astype(float)

    def __len__(self) -> int:
        return len(self.label)

    @classmethod
    def from_attempts(cls, rows: list[dict[str, Any]]) -> Dataset:
        """From :meth:`ega.behaviour.memory.EpisodicMemory.attempts` rows."""
        rows = [r for r in rows if r["label"] in EVALUATED]
        F = np.array([[np.nan if r[f] is None else r[f] for f in FEATURE_NAMES] for r in rows],
                     dtype=float).reshape(-1, len(FEATURE_NAMES))
        return cls(F, np.array([r["ega"] for r in rows], dtype=np.int64),
                   np.array([r["label"] for r in rows], dtype=str))


class NotEnoughData(EgaError):
    """Too few evaluated attempts, or only one outcome, to learn from (exit status 2)."""


def check_learnable(data: Dataset, top: int, test_fraction: float) -> None:
    """Raise :class:`NotEnoughData` unless the protocol can run on ``data``."""
    trainable = data.label != "unstable"
    classes = set(data.success[trainable].tolist())
    if len(classes) < 2:
        only = "successful" if classes == {1.0} else "unsuccessful or collision"
        raise NotEnoughData(f"all {int(trainable.sum())} trainable attempts are {only}; "
                            "learning needs both successes and failures")
    test_size = int(round(test_fraction * len(data)))
    if test_size < top:
        need = int(np.ceil(top / test_fraction))
        raise NotEnoughData(f"{len(data)} evaluated attempts give a test set of {test_size}, "
                            f"fewer than --top {top}; need at least {need} attempts")


def evaluate(data: Dataset, repeats: int = 20, top: int = 10, test_fraction: float = 0.15,
             seed: int = 0, params: RBFParams | None = None) -> dict[str, Any]:
    """Run the protocol; returns sizes and the mean ± sd success ratios."""
    check_learnable(data, top, test_fraction)
    rng = np.random.default_rng(seed)
    n = len(data)
    test_size = int(round(test_fraction * n))
    learned, random_ = [], []
    for r in range(repeats):
        perm = rng.permutation(n)
        test, train_idx = perm[:test_size], perm[test_size:]
        train_idx = train_idx[data.label[train_idx] != "unstable"]
        y = data.success[train_idx]
        if len(set(y.tolist())) < 2:  # a split with one class: the network cannot rank
            continue
        net = train(data.features[train_idx], data.ega[train_idx], y, params, seed=seed + r)
        scores = net.predict(data.features[test], data.ega[test])
        best = test[np.argsort(-scores, kind="stable")[:top]]
        chosen = rng.choice(test, size=top, replace=False)
        learned.append(data.success[best].mean())
        random_.append(data.success[chosen].mean())
    if not learned:
        raise NotEnoughData("every random split left only one outcome in training")
    return {
        "attempts": n,
        "train_size": n - test_size,
        "test_size": test_size,
        "repeats": len(learned),
        "top": top,
        "random_success": {"mean": float(np.mean(random_)), "sd": float(np.std(random_))},
        "learned_success": {"mean": float(np.mean(learned)), "sd": float(np.std(learned))},
    }


def train_on_all(data: Dataset, seed: int = 0, params: RBFParams | None = None,
                 metadata: dict[str, Any] | None = None) -> RBFNetwork:
    """The model to keep: trained on every evaluated attempt except the unstable ones."""
    keep = data.label != "unstable"
    return train(data.features[keep], data.ega[keep], data.success[keep], params, seed,
                 metadata)
