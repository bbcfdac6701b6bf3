"""A radial-basis-function network in numpy/scipy: Gaussian units with centres from k-means,
widths from the centres' spacing, output weights by ridge-regularised least squares.

Inputs are the features F1–F5 (standardised with the training statistics) and the EGA type as
a one-hot code; the output estimates the probability that a grasp is *successful*.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.errors import InputError
from ega.learning.features import FEATURE_NAMES

MODEL_FORMAT = "ega.rbf/1"
EGA_TYPES = (1, 2, 3, 4)


@dataclass(frozen=True)
class RBFParams:
    """Training settings."""

    units: int = 20
    """Number of Gaussian units (at most a third of the training set is used)."""
    width_scale: float = 1.0
    """Each unit's width is this times the distance to its nearest other centre."""
    ridge: float = 1e-2
    """Ridge regularisation of the output weights."""
    kmeans_iterations: int = 30
    """k-means iterations for the centres."""


def encode(features: ArrayLike, ega: ArrayLike) -> NDArray[np.float64]:
    """(N, 5 + 4) raw inputs: F1–F5 (NaN → 0) and the one-hot EGA type."""
    F = np.nan_to_num(np.asarray(features, float).reshape(-1, len(FEATURE_NAMES)))
    e = np.asarray(ega, int).reshape(-1)
    onehot = (e[:, None] == np.array(EGA_TYPES)[None, :]).astype(float)
    return np.hstack([F, onehot])


@dataclass(frozen=True, eq=False)
class RBFNetwork:
    """A trained network (plain arrays; see :func:`train`)."""

    mean: NDArray[np.float64]
    scale: NDArray[np.float64]
    centres: NDArray[np.float64]
    widths: NDArray[np.float64]
    weights: NDArray[np.float64]
    metadata: dict[str, Any] = field(default_factory=dict)

    def activations(self, X: NDArray) -> NDArray[np.float64]:
        """(N, K) Gaussian unit activations of raw inputs ``X`` (from :func:`encode`)."""
        Z = (X - self.mean) / self.scale
        d2 = ((Z[:, None, :] - self.centres[None, :, :]) ** 2).sum(-1)
        return np.exp(-d2 / (2.0 * self.widths[None, :] ** 2))

    def predict(self, features: ArrayLike, ega: ArrayLike) -> NDArray[np.float64]:
        """(N,) estimated success probability in [0, 1]."""
        X = encode(features, ega)
        Phi = self.activations(X)
        return np.clip(np.column_stack([Phi, np.ones(len(X))]) @ self.weights, 0.0, 1.0)

    def novelty(self, features: ArrayLike, ega: ArrayLike) -> NDArray[np.float64]:
        """(N,) 1 − the strongest unit activation: 0 near the training data, → 1 far from it."""
        Phi = self.activations(encode(features, ega))
        return 1.0 - (Phi.max(axis=1) if Phi.shape[1] else np.zeros(len(Phi)))

    def save(self, path: str | Path) -> None:
        """Write the model and its metadata to one ``.npz`` file."""
        meta = {**self.metadata, "format": MODEL_FORMAT, "features": list(FEATURE_NAMES),
                "ega_types": list(EGA_TYPES)}
        np.savez(path, mean=self.mean, scale=self.scale, centres=self.centres,
                 widths=self.widths, weights=self.weights, metadata=np.array(repr(meta)))

    @classmethod
    def load(cls, path: str | Path) -> RBFNetwork:
        """Read a model written by :meth:`save`; a wrong file is a one-line InputError."""
        import ast

        source = str(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in ("mean", "scale", "centres", "widths", "weights")}
                meta = ast.literal_eval(str(data["metadata"]))
        except FileNotFoundError:
            raise InputError(source, "file", "does not exist") from None
        except (KeyError, ValueError, SyntaxError, OSError) as exc:
            raise InputError(source, "file", f"is not an {MODEL_FORMAT} model ({exc})") from None
        if meta.get("format") != MODEL_FORMAT:
            raise InputError(source, "format", f"expected {MODEL_FORMAT!r}, "
                                               f"found {meta.get('format')!r}")
        if tuple(meta.get("features", ())) != FEATURE_NAMES:
            raise InputError(source, "features", f"expected {list(FEATURE_NAMES)}")
        return cls(**arrays, metadata=meta)


def train(features: ArrayLike, ega: ArrayLike, success: ArrayLike,
          params: RBFParams | None = None, seed: int = 0,
          metadata: dict[str, Any] | None = None) -> RBFNetwork:
    """Fit a network to (features, EGA type) → success ∈ {0, 1}."""
    from scipy.cluster.vq import kmeans2

    params = params or RBFParams()
    X = encode(features, ega)
    y = np.asarray(success, float).reshape(-1)
    if len(X) != len(y) or len(X) < 2:
        raise ValueError(f"need at least 2 labelled grasps with features, got {len(X)}")
    mean = X.mean(axis=0)
    scale = X.std(axis=0)
    scale[scale < 1e-9] = 1.0
    Z = (X - mean) / scale
    k = int(max(1, min(params.units, len(Z) // 3)))
    rng = np.random.default_rng(seed)
    centres, _ = kmeans2(Z, Z[rng.choice(len(Z), k, replace=False)], iter=params.kmeans_iterations,
                         minit="matrix", seed=rng)
    centres = np.unique(centres, axis=0)
    if len(centres) > 1:
        d = np.sqrt(((centres[:, None, :] - centres[None, :, :]) ** 2).sum(-1))
        np.fill_diagonal(d, np.inf)
        widths = params.width_scale * d.min(axis=1)
    else:
        widths = np.array([max(float(np.sqrt((Z ** 2).sum(-1)).mean()), 1.0)])
    widths = np.maximum(widths, 1e-3)
    net = RBFNetwork(mean, scale, centres, widths, np.zeros(len(centres) + 1))
    Phi = np.column_stack([net.activations(X), np.ones(len(X))])
    A = Phi.T @ Phi + params.ridge * np.eye(Phi.shape[1])
    weights = np.linalg.solve(A, Phi.T @ y)
    meta = {"training_size": int(len(X)), "positives": int(y.sum()), "units": int(len(centres)),
            "params": params.__dict__, **(metadata or {})}
    return RBFNetwork(mean, scale, centres, widths, weights, meta)
