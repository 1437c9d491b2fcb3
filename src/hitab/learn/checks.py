"""Conformance checks every transition classifier must pass.

In the spirit of scikit-learn's ``parametrize_with_checks``: each check is a function taking an
*estimator factory* (a zero-argument callable returning a fresh, unfitted classifier) and raising
:class:`ClassifierCheckError` with a got/expected message when the classifier breaks the protocol of
:class:`~hitab.learn.base.TransitionClassifier`. Run them all with :func:`check_classifier`, or
parametrize tests over :data:`CLASSIFIER_CHECKS`::

    @pytest.mark.parametrize("check", CLASSIFIER_CHECKS, ids=lambda c: c.__name__)
    def test_my_classifier(check):
        check(lambda: MyClassifier(k=3))
"""

from __future__ import annotations

import inspect
import json
from collections.abc import Callable
from typing import NoReturn

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError, NotFittedError
from hitab.learn.base import TransitionClassifier
from hitab.model.features import Column, Domain

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

EstimatorFactory = Callable[[], TransitionClassifier]
"""A zero-argument callable returning a fresh, unfitted classifier."""


class ClassifierCheckError(Exception):
    """A classifier violates the transition-classifier protocol."""


def _fail(message: str) -> NoReturn:
    raise ClassifierCheckError(message)


def _name(clf: TransitionClassifier) -> str:
    return f"{type(clf).__name__}({clf.get_params()})"


MIXED_COLUMNS = [
    Column("distance", Domain.continuous(0.0, 10.0)),
    Column("angle", Domain.toroidal(360.0)),
    Column("zone", Domain.categorical(["n", "e", "s", "w"])),
    Column("visible", Domain.boolean()),
]
"""One column of each kind, used by the checks."""


def mixed_data(n: int, seed: int) -> tuple[FloatArray, IntArray]:
    """Examples over :data:`MIXED_COLUMNS` with labels 2, 5 and 7 (a learnable rule plus noise).

    Angles are whole degrees so that shifting them by a period is exact.

    Args:
        n: number of examples.
        seed: seed of the generator.

    Returns:
        X of shape (n, 4) and y of shape (n,).
    """
    rng = np.random.default_rng(seed)
    X = np.column_stack(
        [
            rng.uniform(0.0, 10.0, n),
            rng.integers(0, 360, n).astype(np.float64),
            rng.integers(0, 4, n).astype(np.float64),
            rng.integers(0, 2, n).astype(np.float64),
        ]
    )
    near_north = (X[:, 1] > 300) | (X[:, 1] < 60)
    y = np.where(X[:, 0] < 4.0, 2, np.where(near_north, 5, 7))
    flip = rng.random(n) < 0.15
    y = np.where(flip, rng.choice([2, 5, 7], n), y).astype(np.intp)
    return X, y


def separable_data() -> tuple[FloatArray, IntArray]:
    """Three tight, far-apart clusters of 8 unique points each, labels 0, 1 and 3.

    Returns:
        X of shape (24, 2) in the box [0, 1]^2 and y of shape (24,).
    """
    rng = np.random.default_rng(7)
    centres = np.array([[0.15, 0.15], [0.85, 0.2], [0.5, 0.85]])
    X = np.concatenate([c + rng.uniform(-0.04, 0.04, (8, 2)) for c in centres])
    y = np.repeat(np.array([0, 1, 3], dtype=np.intp), 8)
    return X, y


UNIT_COLUMNS = [Column("x", Domain.continuous(0.0, 1.0)), Column("y", Domain.continuous(0.0, 1.0))]
"""Columns of :func:`separable_data`."""


def _fitted(factory: EstimatorFactory, n: int = 40, seed: int = 0) -> TransitionClassifier:
    X, y = mixed_data(n, seed)
    return factory().fit(X, y, MIXED_COLUMNS)


def check_hyperparameters(factory: EstimatorFactory) -> None:
    """Keyword-only ``__init__`` hyperparameters, stored verbatim; ``get_params`` and ``clone``."""
    clf = factory()
    sig = inspect.signature(type(clf).__init__)
    for name, p in list(sig.parameters.items())[1:]:
        if p.kind is not inspect.Parameter.KEYWORD_ONLY:
            _fail(
                f"{type(clf).__name__}.__init__ parameter {name!r} is {p.kind.name}, expected "
                "KEYWORD_ONLY"
            )
        if p.default is inspect.Parameter.empty:
            _fail(f"{type(clf).__name__}.__init__ parameter {name!r} has no default")
    params = clf.get_params()
    if set(params) != set(list(sig.parameters)[1:]):
        _fail(f"get_params() has keys {sorted(params)}, expected {list(sig.parameters)[1:]}")
    for name in params:
        # Validation belongs in fit (scikit-learn's rule): __init__ must store any value as is.
        marker = object()
        try:
            probe = type(clf)(**{name: marker})
        except Exception as e:
            _fail(
                f"__init__({name}=<object>) raised {type(e).__name__}: {e}, expected it to "
                "store the value and leave validation to fit"
            )
        if getattr(probe, name, None) is not marker:
            _fail(
                f"attribute {name!r} is {getattr(probe, name, None)!r} after "
                f"__init__({name}=<object>), expected that very object"
            )
    try:
        json.dumps(params)
    except TypeError as e:
        _fail(f"get_params() of {_name(clf)} is not JSON-able: {e}")
    twin = clf.clone()
    if twin is clf or type(twin) is not type(clf) or twin.get_params() != params:
        _fail(f"clone() gave {twin!r} with {twin.get_params()}, expected a new {_name(clf)}")
    fitted = _fitted(factory)
    again = fitted.clone()
    if hasattr(again, "classes_"):
        _fail("clone() of a fitted classifier has classes_, expected an unfitted copy")
    if not isinstance(clf.kind, str) or not clf.kind:
        _fail(f"kind is {clf.kind!r}, expected a non-empty registry name")


def check_fit_returns_self(factory: EstimatorFactory) -> None:
    """``fit`` returns the classifier itself."""
    clf = factory()
    X, y = mixed_data(30, 1)
    out = clf.fit(X, y, MIXED_COLUMNS)
    if out is not clf:
        _fail(f"fit returned {out!r}, expected the classifier itself")


def check_classes_sorted(factory: EstimatorFactory) -> None:
    """``classes_`` is the sorted array of distinct training labels."""
    X, y = mixed_data(40, 2)
    order = np.argsort(-y, kind="stable")  # present labels in decreasing order
    clf = factory().fit(X[order], y[order], MIXED_COLUMNS)
    expected = np.unique(y)
    if not np.array_equal(clf.classes_, expected):
        _fail(f"classes_ is {clf.classes_}, expected {expected}")


def check_predict(factory: EstimatorFactory) -> None:
    """``predict`` returns integer labels of shape (n,) taken from ``classes_``."""
    clf = _fitted(factory)
    X, _ = mixed_data(25, 3)
    pred = clf.predict(X)
    if pred.shape != (25,):
        _fail(f"predict gave shape {pred.shape}, expected (25,)")
    if pred.dtype.kind not in "iu":
        _fail(f"predict gave dtype {pred.dtype}, expected integers")
    if not np.isin(pred, clf.classes_).all():
        _fail(f"predict gave labels {np.unique(pred)}, expected a subset of {clf.classes_}")


def check_predict_proba(factory: EstimatorFactory) -> None:
    """``predict_proba`` has shape (n, n_classes), entries in [0, 1], rows summing to 1, and
    ``predict`` gives a class of the largest probability."""
    clf = _fitted(factory)
    X, _ = mixed_data(25, 4)
    proba = clf.predict_proba(X)
    expected = (25, clf.classes_.size)
    if proba.shape != expected:
        _fail(f"predict_proba gave shape {proba.shape}, expected {expected}")
    if proba.dtype != np.float64:
        _fail(f"predict_proba gave dtype {proba.dtype}, expected float64")
    if proba.min() < 0.0 or proba.max() > 1.0:
        _fail(f"predict_proba gave values in [{proba.min()}, {proba.max()}], expected [0, 1]")
    sums = proba.sum(axis=1)
    if not np.allclose(sums, 1.0, rtol=0.0, atol=1e-12):
        _fail(f"predict_proba rows sum to {sums[np.argmax(np.abs(sums - 1))]}, expected 1")
    pred = clf.predict(X)
    # A class of the largest probability (which one on a tie is the classifier's rule).
    column = np.searchsorted(clf.classes_, pred)
    inside = (column < clf.classes_.size) & (
        clf.classes_[np.minimum(column, clf.classes_.size - 1)] == pred
    )
    top = proba.max(axis=1)
    rows = np.arange(proba.shape[0])
    if not inside.all() or not np.array_equal(proba[rows, column], top):
        best = clf.classes_[np.argmax(proba, axis=1)]
        _fail(f"predict gave {pred}, expected a class of the largest probability, e.g. {best}")


def check_batch_consistency(factory: EstimatorFactory) -> None:
    """Single rows give exactly the same ``predict_proba`` as the same rows inside a batch."""
    clf = _fitted(factory)
    X, _ = mixed_data(30, 5)
    batch = clf.predict_proba(X)
    for i in range(X.shape[0]):
        one = clf.predict_proba(X[i : i + 1])
        if not np.array_equal(one[0], batch[i]):
            _fail(f"row {i}: alone gave {one[0]}, expected {batch[i]} as in the batch")


def check_choose(factory: EstimatorFactory) -> None:
    """``choose`` is deterministic in the uniforms and follows its sampling rule: cumulative
    ``predict_proba``, or ``predict`` under ``sampling="majority"``."""
    clf = _fitted(factory)
    X, _ = mixed_data(30, 6)
    u: FloatArray = np.asarray(np.random.default_rng(0).random(X.shape[0]), dtype=np.float64)
    u[:3] = [0.0, 0.5, 1.0 - 1e-12]
    first = clf.choose(X, u)
    if not np.array_equal(first, clf.choose(X, u)):
        _fail("choose gave different classes for the same uniforms, expected determinism")
    cum = np.cumsum(clf.predict_proba(X), axis=1)
    majority = clf.predict(X) if clf.sampling == "majority" else None
    for i in range(X.shape[0]):
        above = np.flatnonzero(cum[i] > u[i])
        expected = clf.classes_[above[0] if above.size else cum.shape[1] - 1]
        if majority is not None:
            expected = majority[i]
        if first[i] != expected:
            _fail(f"row {i}: choose with u={u[i]} gave {first[i]}, expected {expected}")
        one = clf.choose(X[i : i + 1], u[i : i + 1])
        if one[0] != first[i]:
            _fail(f"row {i}: choose alone gave {one[0]}, expected {first[i]} as in the batch")


def check_ignores_u(factory: EstimatorFactory) -> None:
    """A classifier claiming ``ignores_u`` picks the same classes whatever the uniforms.

    The vectorised runtime relies on the claim to skip a node whose inputs repeat; a classifier
    with one sure class per training example (a single class, or separable data fitted exactly)
    is tried as well as a noisy one.
    """
    X, _ = mixed_data(30, 6)
    for clf in (_fitted(factory), _fitted_single_class(factory)):
        if not isinstance(clf.ignores_u, bool):
            _fail(f"ignores_u is {clf.ignores_u!r}, expected a bool")
        if not clf.ignores_u:
            continue
        rng = np.random.default_rng(1)
        first = clf.choose(X, np.zeros(X.shape[0]))
        for _ in range(5):
            u = np.asarray(rng.random(X.shape[0]), dtype=np.float64)
            if not np.array_equal(clf.choose(X, u), first):
                _fail("ignores_u is True but choose changed with the uniforms")


def _fitted_single_class(factory: EstimatorFactory) -> TransitionClassifier:
    X, _ = mixed_data(20, 3)
    return factory().fit(X, np.full(X.shape[0], 2), MIXED_COLUMNS)


def check_sample_seeded(factory: EstimatorFactory) -> None:
    """``sample`` is reproducible under a seed and returns labels from ``classes_``."""
    clf = _fitted(factory)
    X, _ = mixed_data(50, 7)
    a = clf.sample(X, np.random.default_rng(42))
    b = clf.sample(X, np.random.default_rng(42))
    if not np.array_equal(a, b):
        _fail(f"sample with seed 42 gave {a} then {b}, expected identical draws")
    if a.shape != (50,) or not np.isin(a, clf.classes_).all():
        _fail(f"sample gave {a} (shape {a.shape}), expected 50 labels from {clf.classes_}")


def check_mixed_columns(factory: EstimatorFactory) -> None:
    """Fits continuous, toroidal, categorical and boolean columns; reads angles modulo period."""
    clf = _fitted(factory, n=60, seed=8)
    X, _ = mixed_data(20, 9)
    shifted = X.copy()
    shifted[:, 1] += 360.0 * np.array([1, -1, 2, -2] * 5)
    if not np.array_equal(clf.predict_proba(X), clf.predict_proba(shifted)):
        _fail("angles shifted by whole periods gave different predict_proba, expected the same")


def check_single_class(factory: EstimatorFactory) -> None:
    """A training set with one label gives that label, with probability 1, everywhere."""
    X, _ = mixed_data(12, 10)
    y = np.full(12, 4, dtype=np.intp)
    clf = factory().fit(X, y, MIXED_COLUMNS)
    if not np.array_equal(clf.classes_, [4]):
        _fail(f"classes_ is {clf.classes_}, expected [4]")
    Xt, _ = mixed_data(9, 11)
    proba = clf.predict_proba(Xt)
    if proba.shape != (9, 1) or not np.all(proba == 1.0):
        _fail(f"predict_proba gave {proba.tolist()}, expected ones of shape (9, 1)")
    if not np.all(clf.predict(Xt) == 4):
        _fail(f"predict gave {clf.predict(Xt)}, expected all 4")


def check_separable(factory: EstimatorFactory) -> None:
    """Training accuracy is 1 on well-separated clusters of unique points."""
    X, y = separable_data()
    clf = factory().fit(X, y, UNIT_COLUMNS)
    pred = clf.predict(X)
    accuracy = float(np.mean(pred == y))
    if accuracy != 1.0:
        _fail(f"training accuracy on separable clusters is {accuracy:.3f}, expected 1.0")


def check_json_round_trip(factory: EstimatorFactory) -> None:
    """``to_dict`` -> JSON -> ``from_dict`` gives identical ``predict_proba`` and rendering."""
    clf = _fitted(factory)
    X, _ = mixed_data(40, 12)
    text = json.dumps(clf.to_dict())
    back = TransitionClassifier.from_dict(json.loads(text))
    if type(back) is not type(clf) or back.get_params() != clf.get_params():
        _fail(f"from_dict gave {_name(back)}, expected {_name(clf)}")
    if not np.array_equal(back.classes_, clf.classes_):
        _fail(f"round trip classes_ is {back.classes_}, expected {clf.classes_}")
    if not np.array_equal(back.predict_proba(X), clf.predict_proba(X)):
        _fail("round trip changed predict_proba, expected identical probabilities")
    if back.render() != clf.render():
        _fail(f"round trip renders {back.render()!r}, expected {clf.render()!r}")
    unfitted = TransitionClassifier.from_dict(json.loads(json.dumps(factory().to_dict())))
    if hasattr(unfitted, "classes_") or unfitted.get_params() != factory().get_params():
        _fail("round trip of an unfitted classifier gave a fitted one or other parameters")


def check_render(factory: EstimatorFactory) -> None:
    """``render`` returns a non-empty string that names the classes."""
    clf = _fitted(factory)
    names = [f"state{i}" for i in range(8)]
    text = clf.render(names)
    if not isinstance(text, str) or not text.strip():
        _fail(f"render gave {text!r}, expected a non-empty string")
    if not any(names[int(c)] in text for c in clf.classes_):
        _fail(f"render gave {text!r}, expected it to mention a class name such as 'state2'")
    plain = clf.render()
    if not isinstance(plain, str) or not plain.strip():
        _fail(f"render() without names gave {plain!r}, expected a non-empty string")


def check_responsible_examples(factory: EstimatorFactory) -> None:
    """``responsible_examples`` returns unique, valid, non-empty training indices."""
    n = 40
    clf = _fitted(factory, n=n)
    X, _ = mixed_data(15, 13)
    for i in range(X.shape[0]):
        idx = np.asarray(clf.responsible_examples(X[i]))
        if idx.ndim != 1 or idx.dtype.kind not in "iu":
            _fail(f"responsible_examples gave {idx!r}, expected a 1-D integer array")
        if idx.size == 0:
            _fail(f"row {i}: responsible_examples is empty, expected at least one example")
        if idx.min() < 0 or idx.max() >= n:
            _fail(f"row {i}: responsible_examples gave {idx}, expected indices in [0, {n})")
        if np.unique(idx).size != idx.size:
            _fail(f"row {i}: responsible_examples gave duplicates {idx}, expected unique indices")


def check_not_fitted(factory: EstimatorFactory) -> None:
    """Using an unfitted classifier raises :class:`~hitab.errors.NotFittedError`."""
    clf = factory()
    X, _ = mixed_data(3, 14)
    calls: list[tuple[str, Callable[[], object]]] = [
        ("predict", lambda: clf.predict(X)),
        ("predict_proba", lambda: clf.predict_proba(X)),
        ("choose", lambda: clf.choose(X, np.zeros(3))),
        ("sample", lambda: clf.sample(X, np.random.default_rng(0))),
        ("responsible_examples", lambda: clf.responsible_examples(X[0])),
        ("render", lambda: clf.render()),
    ]
    for what, call in calls:
        try:
            call()
        except NotFittedError:
            continue
        except Exception as e:
            _fail(f"unfitted {what} raised {type(e).__name__}: {e}, expected NotFittedError")
        _fail(f"unfitted {what} returned normally, expected NotFittedError")


def check_wrong_n_features(factory: EstimatorFactory) -> None:
    """Inputs with the wrong number of features raise :class:`~hitab.errors.HitabError`."""
    clf = _fitted(factory)
    X, _ = mixed_data(5, 15)
    wide = np.column_stack([X, X[:, :1]])
    calls: list[tuple[str, Callable[[], object]]] = [
        ("predict_proba", lambda: clf.predict_proba(wide)),
        ("predict", lambda: clf.predict(X[:, :3])),
        ("responsible_examples", lambda: clf.responsible_examples(wide[0])),
    ]
    for what, call in calls:
        try:
            call()
        except HitabError:
            continue
        except Exception as e:
            _fail(f"{what} with wrong width raised {type(e).__name__}: {e}, expected HitabError")
        _fail(f"{what} with the wrong number of features returned normally, expected HitabError")


CLASSIFIER_CHECKS: list[Callable[[EstimatorFactory], None]] = [
    check_hyperparameters,
    check_fit_returns_self,
    check_classes_sorted,
    check_predict,
    check_predict_proba,
    check_batch_consistency,
    check_choose,
    check_ignores_u,
    check_sample_seeded,
    check_mixed_columns,
    check_single_class,
    check_separable,
    check_json_round_trip,
    check_render,
    check_responsible_examples,
    check_not_fitted,
    check_wrong_n_features,
]
"""Every conformance check, in the order :func:`check_classifier` runs them."""


def check_classifier(estimator_factory: EstimatorFactory) -> None:
    """Run every check in :data:`CLASSIFIER_CHECKS` against a classifier.

    Args:
        estimator_factory: zero-argument callable returning a fresh, unfitted classifier; a
            classifier class with default hyperparameters works too.

    Raises:
        ClassifierCheckError: the first violated check, named in the message.
    """
    for check in CLASSIFIER_CHECKS:
        try:
            check(estimator_factory)
        except ClassifierCheckError as e:
            raise ClassifierCheckError(f"{check.__name__}: {e}") from None
