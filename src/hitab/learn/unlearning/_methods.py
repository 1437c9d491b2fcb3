"""Metric (Algorithm 2) and non-metric (Algorithm 3) unlearning."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.unlearning._gather import Gatherer, empty
from hitab.learn.unlearning._loop import (
    ClassifierFactory,
    Pool,
    Rule,
    UnlearningOutcome,
    check_refit,
    run,
)
from hitab.learn.unlearning._similarity import SIMILARITIES, unit_scale
from hitab.model.features import Column

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

GAMMA = 0.5
"""Default similarity threshold for a lone candidate (metric unlearning)."""
BETA = 0.5
"""Default similarity threshold for a lone candidate in the second hypersphere (metric)."""
ALPHA = 0.9
"""Default score reduction of a lone candidate (non-metric unlearning)."""

_ZERO_RADIUS = 1e-9
"""Radii at most this large (in unit-scaled space) count as zero."""


def _check_unit(name: str, value: float, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise HitabError(f"{name} must be a number in [{low}, {high}], got {value!r}")
    v = float(value)
    if not low <= v <= high:
        raise HitabError(f"{name} must be in [{low}, {high}], got {v}")
    return v


def metric_decision(
    M: FloatArray,
    e: FloatArray,
    *,
    gamma: float = GAMMA,
    beta: float = BETA,
    similarity: str = "cosine",
) -> tuple[Rule, int | None]:
    """The deletion test of Algorithm 2 for one corrective example (lines 5-17).

    Args:
        M: array of shape (n_candidates, d), the candidates scaled to [0, 1] (:func:`unit_scale`).
        e: array of shape (d,), the corrective example, scaled the same way.
        gamma: similarity threshold for a lone candidate.
        beta: similarity threshold for a lone candidate left in the second hypersphere.
        similarity: ``"cosine"`` or ``"pearson"``.

    Returns:
        The rule that decided and the row of ``M`` to delete (``m*``), or ``None`` to keep all.
    """
    if similarity not in SIMILARITIES:
        raise HitabError(
            f"unknown similarity {similarity!r}, expected one of: {', '.join(SIMILARITIES)}"
        )
    M = np.asarray(M, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    if M.ndim != 2 or M.shape[0] == 0 or e.shape != (M.shape[1],):
        raise HitabError(
            f"M must have shape (n >= 1, d) and e shape (d,), got {M.shape} and {e.shape}"
        )
    sim = SIMILARITIES[similarity]
    s = sim(M, e)
    star = int(np.argmax(s))
    c = M.mean(axis=0)
    r = float(np.sqrt(((M - c) ** 2).sum(axis=1)).max())
    if r <= _ZERO_RADIUS:
        return (Rule.LONE_SIMILAR, star) if s[star] > gamma else (Rule.LONE_DISSIMILAR, None)
    if not float(np.sqrt(((e - c) ** 2).sum())) < r:
        return Rule.OUTSIDE_GROUP, None
    rest = np.delete(M, star, axis=0)
    c2 = rest.mean(axis=0)
    r2 = float(np.sqrt(((rest - c2) ** 2).sum(axis=1)).max())
    if r2 <= _ZERO_RADIUS:
        if float(sim(rest[:1], e)[0]) < beta:
            return Rule.SECOND_LONE_DISSIMILAR, star
        return Rule.SECOND_LONE_SIMILAR, None
    if float(np.sqrt(((e - c2) ** 2).sum())) > r2:
        return Rule.OUTSIDE_SECOND, star
    return Rule.INSIDE_SECOND, None


def metric_unlearn(
    factory: ClassifierFactory,
    X: FloatArray,
    y: Sequence[int] | IntArray,
    columns: Sequence[Column],
    E_X: FloatArray,
    E_y: Sequence[int] | IntArray,
    *,
    gamma: float = GAMMA,
    beta: float = BETA,
    similarity: str = "cosine",
    classifier: TransitionClassifier | None = None,
    gather: Gatherer | None = None,
    preview: bool = False,
    refit: str = "each",
) -> UnlearningOutcome:
    """Metric unlearning (Algorithm 2) of ``G = (X, y)`` with the corrective examples ``E``.

    Args:
        factory: returns a fresh, unfitted classifier of the kind ``C`` is.
        X: array of shape (n_g, n_features), the examples ``G`` the classifier is learned from.
        y: array of shape (n_g,), their labels.
        columns: the domain of each feature (for scaling and for the classifier).
        E_X: array of shape (n_e, n_features), the corrective examples, processed in order.
        E_y: array of shape (n_e,), their (correct) labels.
        gamma: similarity above which a lone candidate is deleted, in [-1, 1].
        beta: similarity below which ``m*`` is deleted when one other candidate remains, in
            [-1, 1].
        similarity: ``"cosine"`` (default) or ``"pearson"``.
        classifier: ``C``, already fitted on ``(X, y, columns)`` (the caller vouches for it);
            default: fitted here with ``factory``.
        gather: candidate-gathering function; default :func:`gather_for` of the classifier
            with the default ``mu`` and ``tau``.
        preview: compute what would be removed but do not fit the final classifier.
        refit: ``"each"`` (rebuild after every corrective example) or ``"on-removal"`` (only
            after one that deleted examples); see the module docstring.

    Returns:
        The kept and removed examples, the final training set and (unless ``preview``) the
        classifier refit on it.
    """
    gamma = _check_unit("gamma", gamma, -1.0, 1.0)
    beta = _check_unit("beta", beta, -1.0, 1.0)
    if similarity not in SIMILARITIES:
        raise HitabError(
            f"unknown similarity {similarity!r}, expected one of: {', '.join(SIMILARITIES)}"
        )
    check_refit(refit)
    pool = Pool(factory, X, y, columns, E_X, E_y)
    scaled = unit_scale(pool.X, pool.columns)

    def decide(e: int, cand: IntArray) -> tuple[Rule, IntArray]:
        rule, star = metric_decision(
            scaled[cand], scaled[e], gamma=gamma, beta=beta, similarity=similarity
        )
        gone = empty() if star is None else cand[star : star + 1]
        return rule, gone

    steps = run(pool, classifier, gather, decide, refit)
    return pool.outcome(steps, preview, None)


def nonmetric_unlearn(
    factory: ClassifierFactory,
    X: FloatArray,
    y: Sequence[int] | IntArray,
    columns: Sequence[Column],
    E_X: FloatArray,
    E_y: Sequence[int] | IntArray,
    *,
    alpha: float = ALPHA,
    scores: Sequence[float] | FloatArray | None = None,
    classifier: TransitionClassifier | None = None,
    gather: Gatherer | None = None,
    preview: bool = False,
    refit: str = "each",
) -> UnlearningOutcome:
    """Non-metric unlearning (Algorithm 3) of ``G = (X, y)`` with the corrective examples ``E``.

    Args:
        factory: returns a fresh, unfitted classifier of the kind ``C`` is.
        X: array of shape (n_g, n_features), the examples ``G``.
        y: array of shape (n_g,), their labels.
        columns: the domain of each feature.
        E_X: array of shape (n_e, n_features), the corrective examples, processed in order.
        E_y: array of shape (n_e,), their labels.
        alpha: score reduction when there is a single candidate, in (0, 1]; ``|M|`` candidates
            each lose ``alpha / |M|``.
        scores: array of shape (n_g,), starting scores of ``G`` (default all 1.0); corrective
            examples start at 1.0.
        classifier: ``C``, already fitted on ``(X, y, columns)``; default: fitted here.
        gather: candidate-gathering function; default :func:`gather_for` of the classifier.
        preview: compute what would be removed but do not fit the final classifier.
        refit: ``"each"`` or ``"on-removal"``, as for :func:`metric_unlearn`.

    Returns:
        As :func:`metric_unlearn`, plus the final scores.
    """
    alpha = _check_unit("alpha", alpha, 0.0, 1.0)
    if alpha == 0.0:
        raise HitabError("alpha must be in (0, 1], got 0.0")
    check_refit(refit)
    pool = Pool(factory, X, y, columns, E_X, E_y)
    score = np.ones(pool.X.shape[0])
    if scores is not None:
        start = np.asarray(scores, dtype=np.float64)
        if start.shape != (pool.n_g,) or not np.all(np.isfinite(start)):
            raise HitabError(f"scores must be finite with shape ({pool.n_g},), got {start.shape}")
        score[: pool.n_g] = start

    def decide(e: int, cand: IntArray) -> tuple[Rule, IntArray]:
        score[cand] -= alpha / cand.size
        return Rule.PUNISHED, cand[score[cand] < 0.0]

    steps = run(pool, classifier, gather, decide, refit)
    return pool.outcome(steps, preview, score)
