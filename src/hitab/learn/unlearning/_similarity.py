"""Algorithm 2's space: feature vectors scaled to [0, 1], and the similarities measured there."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.model.features import Column, encode

FloatArray = NDArray[np.float64]


def unit_scale(X: FloatArray, columns: Sequence[Column]) -> FloatArray:
    """Scale feature vectors to [0, 1] by their column domains (Algorithm 2, lines 2 and 4).

    This is :func:`hitab.model.features.encode` with each toroidal circle inside the unit square.

    Args:
        X: array of shape (n, n_features), toroidal columns in any range.
        columns: the domain of each column.

    Returns:
        array of shape (n, n_scaled): one column per continuous or boolean feature, two per
        toroidal feature, one per value of each categorical feature.
    """
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != len(columns):
        raise HitabError(f"X must have shape (n, {len(columns)}), got {X.shape}")
    return encode(X, columns, circle_centre=0.5)


def cosine_similarity(A: FloatArray, b: FloatArray) -> FloatArray:
    """Cosine similarity of each row of ``A`` with ``b``.

    Args:
        A: array of shape (n, d).
        b: array of shape (d,).

    Returns:
        array of shape (n,) in [-1, 1]; a zero vector is 1-similar to a zero vector, 0 otherwise.
    """
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    na = np.sqrt(np.einsum("ij,ij->i", A, A))
    nb = float(np.sqrt(b @ b))
    dots = A @ b
    zero_a = na == 0.0
    if nb == 0.0:
        return np.where(zero_a, 1.0, 0.0)
    sim = dots / np.where(zero_a, 1.0, na * nb)
    out: FloatArray = np.clip(np.where(zero_a, 0.0, sim), -1.0, 1.0)
    return out


def pearson_similarity(A: FloatArray, b: FloatArray) -> FloatArray:
    """Pearson correlation of each row of ``A`` with ``b`` (cosine after centring each vector).

    Args:
        A: array of shape (n, d).
        b: array of shape (d,).

    Returns:
        array of shape (n,) in [-1, 1]; constant vectors follow :func:`cosine_similarity`'s
        convention for zero vectors.
    """
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return cosine_similarity(A - A.mean(axis=1, keepdims=True), b - b.mean())


SIMILARITIES: dict[str, Callable[[FloatArray, FloatArray], FloatArray]] = {
    "cosine": cosine_similarity,
    "pearson": pearson_similarity,
}
"""``similarity`` option of :func:`metric_unlearn` -> implementation."""
