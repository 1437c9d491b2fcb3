"""SVM: the numpy decision function matches SVC, the encoding, JSON round trip, one class."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from sklearn.svm import SVC

from hitab.errors import HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.svm import SVM, encode
from hitab.model.features import Column, Domain

COLUMNS = [
    Column("d", Domain.continuous(0, 10)),
    Column("angle", Domain.toroidal(360.0)),
    Column("zone", Domain.categorical(["n", "e", "s"])),
    Column("seen", Domain.boolean()),
]


def _data(n: int, n_classes: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = np.column_stack(
        [
            rng.uniform(0, 10, n),
            rng.uniform(0, 360, n),
            rng.integers(0, 3, n),
            rng.integers(0, 2, n),
        ]
    )
    score = X[:, 0] / 10 + np.cos(np.radians(X[:, 1])) + 0.3 * X[:, 3] + rng.normal(0, 0.3, n)
    y = np.digitize(score, np.quantile(score, np.linspace(0, 1, n_classes + 1)[1:-1]))
    # Labels that are not 0..k-1 and whose first appearance is not in sorted order.
    labels = np.array([7, 2, 9, 4])[:n_classes]
    return X, labels[y]


def test_encoding() -> None:
    X = np.array([[5.0, 90.0, 2.0, 1.0], [0.0, 0.0, 0.0, 0.0]])
    E = encode(X, COLUMNS)
    assert E.shape == (2, 1 + 2 + 3 + 1)
    assert E[0].tolist() == pytest.approx([0.5, 0.0, 0.5, 0.0, 0.0, 1.0, 1.0])
    assert E[1].tolist() == pytest.approx([0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0])
    # Opposite angles are 1 apart, like the ends of a continuous range.
    opposite = encode(np.array([[0.0, 10.0, 0.0, 0.0], [0.0, 190.0, 0.0, 0.0]]), COLUMNS)
    assert np.linalg.norm(opposite[0] - opposite[1]) == pytest.approx(1.0)


@pytest.mark.parametrize("n_classes", [2, 3, 4])
@pytest.mark.parametrize(
    ("kernel", "gamma", "C"),
    [
        ("rbf", "scale", 1.0),
        ("rbf", 0.5, 10.0),
        ("linear", "scale", 1.0),
        ("poly", "auto", 2.0),
        ("sigmoid", 0.3, 1.0),
    ],
)
def test_numpy_decision_matches_svc(
    n_classes: int, kernel: str, gamma: str | float, C: float
) -> None:
    X, y = _data(60, n_classes, seed=n_classes)
    clf = SVM(C=C, kernel=kernel, gamma=gamma).fit(X, y, COLUMNS)
    E = encode(X, COLUMNS)
    ref = SVC(C=C, kernel=kernel, gamma=clf.gamma_, decision_function_shape="ovo").fit(E, y)
    rng = np.random.default_rng(99)
    Q = np.concatenate([X, _data(200, n_classes, seed=50)[0], rng.uniform(-5, 400, (50, 4))])
    Q[:, 2] = np.clip(np.round(Q[:, 2]), 0, 2)
    Q[:, 3] = np.round(np.clip(Q[:, 3], 0, 1))
    Eq = encode(np.column_stack([Q[:, 0], np.mod(Q[:, 1], 360), Q[:, 2], Q[:, 3]]), COLUMNS)
    assert np.array_equal(clf.predict(Q), ref.predict(Eq))
    dec = clf.decision_margin(Q)
    expected = ref.decision_function(Eq).reshape(len(Q), -1)
    if n_classes == 2:
        expected = -expected  # sklearn's binary sign points at classes_[1]; ours at pairs_[0][0]
    assert np.allclose(dec, expected, rtol=1e-9, atol=1e-9)
    # Support vectors are training examples, listed by class as SVC does.
    assert np.array_equal(np.sort(clf.support_indices_), np.sort(ref.support_))
    assert np.array_equal(encode(X[clf.support_indices_], COLUMNS), clf.support_vectors_)


def test_gamma_scale_is_svcs() -> None:
    X, y = _data(40, 3, seed=1)
    clf = SVM().fit(X, y, COLUMNS)
    E = encode(X, COLUMNS)
    assert clf.gamma_ == pytest.approx(1.0 / (E.shape[1] * E.var()))
    assert SVM(gamma="auto").fit(X, y, COLUMNS).gamma_ == pytest.approx(1.0 / E.shape[1])


def test_json_round_trip_predicts_identically() -> None:
    X, y = _data(50, 3, seed=2)
    clf = SVM(C=3.0).fit(X, y, COLUMNS)
    back = TransitionClassifier.from_dict(json.loads(json.dumps(clf.to_dict())))
    assert isinstance(back, SVM)
    Q = _data(100, 3, seed=3)[0]
    assert np.array_equal(back.decision_margin(Q), clf.decision_margin(Q))
    assert np.array_equal(back.predict_proba(Q), clf.predict_proba(Q))
    assert np.array_equal(back.support_indices_, clf.support_indices_)


def test_vote_shares_and_the_voted_class() -> None:
    """``predict_proba`` is each class's share of the one-vs-one votes; by default ``choose``
    (and ``sample``) take the voted class, ``predict``."""
    X, y = _data(40, 3, seed=4)
    clf = SVM().fit(X, y, COLUMNS)
    Q = _data(30, 3, seed=5)[0]
    proba = clf.predict_proba(Q)
    n_pairs = clf.pairs_.shape[0]
    np.testing.assert_array_equal(proba * n_pairs, np.round(proba * n_pairs))
    assert set(np.unique(proba)) - {0.0, 1.0}  # split votes happen on these points
    assert np.array_equal(clf.sample(Q, np.random.default_rng(0)), clf.predict(Q))


def test_single_class() -> None:
    X, _ = _data(10, 2, seed=6)
    clf = SVM().fit(X, np.full(10, 3), COLUMNS)
    Q = _data(5, 2, seed=7)[0]
    assert clf.predict(Q).tolist() == [3] * 5
    assert clf.predict_proba(Q).tolist() == [[1.0]] * 5
    assert clf.decision_margin(Q).shape == (5, 0)
    assert clf.support_indices_.size == 0
    assert clf.responsible_examples(Q[0]).tolist() == list(range(10))
    assert clf.render(["a", "b", "c", "Idle"]).startswith("always -> Idle")
    back = TransitionClassifier.from_dict(json.loads(json.dumps(clf.to_dict())))
    assert back.predict(Q).tolist() == [3] * 5


def test_margin_and_responsible_examples() -> None:
    X, y = _data(60, 2, seed=8)
    clf = SVM().fit(X, y, COLUMNS)
    dec = clf.decision_margin(X)[:, 0]
    # Free support vectors lie on the margin |f| = 1; every other training point outside it
    # (up to solver tolerance) unless it is a bounded support vector.
    sv = np.zeros(60, dtype=bool)
    sv[clf.support_indices_] = True
    assert np.all(np.abs(dec[~sv]) >= 1 - 1e-2)
    first_class = clf.classes_[clf.pairs_[0][0]]
    assert np.array_equal(dec > 0, clf.predict(X) == first_class)
    winner = int(clf.predict(X[:1])[0])
    resp = clf.responsible_examples(X[0])
    assert np.all(y[resp] == winner)
    assert set(resp) <= set(clf.support_indices_)


def test_bad_hyperparameters() -> None:
    X, y = _data(10, 2, seed=9)
    for bad in ({"C": 0.0}, {"kernel": "cubic"}, {"gamma": "big"}, {"gamma": -1.0}):
        with pytest.raises(HitabError):
            SVM(**bad).fit(X, y, COLUMNS)
    assert math.isfinite(SVM(gamma=2).fit(X, y, COLUMNS).gamma_)
