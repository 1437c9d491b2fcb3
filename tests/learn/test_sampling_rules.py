"""Each classifier's sampling rule (``sampling``: drawn from ``predict_proba`` or its majority
class), its default, its storage, and what each classifier does outside its training range."""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np
import pytest

from hitab.errors import HitabError
from hitab.learn import C45, KNN, SVM, TransitionClassifier
from hitab.learn.fitting import check_spec
from hitab.model.automaton import ClassifierSpec
from hitab.model.features import Column, Domain

COLUMNS = [Column("x", Domain.continuous(0.0, 10.0))]
CLASSES: dict[str, type[TransitionClassifier]] = {"c45": C45, "knn": KNN, "svm": SVM}


def test_defaults_follow_the_dissertation() -> None:
    """C4.5 samples its leaves (line 942); K-NN takes the plurality of its neighbours (line
    205); the SVM its voted class (no probabilities in the text)."""
    assert C45().sampling == "proportional"
    assert KNN().sampling == "majority"
    assert SVM().sampling == "majority"


@pytest.mark.parametrize("kind", sorted(CLASSES))
@pytest.mark.parametrize("sampling", ["majority", "proportional"])
def test_sampling_is_a_hyperparameter_stored_verbatim(kind: str, sampling: str) -> None:
    clf = CLASSES[kind](sampling=sampling)  # type: ignore[call-arg]
    assert clf.get_params()["sampling"] == sampling
    X, y = np.array([[1.0], [2.0], [8.0], [9.0]]), np.array([0, 0, 1, 1])
    clf.fit(X, y, COLUMNS)
    d = json.loads(json.dumps(clf.to_dict()))
    assert d["params"]["sampling"] == sampling
    back = TransitionClassifier.from_dict(d)
    assert back.sampling == sampling
    assert back.ignores_u is (sampling == "majority" or kind == "c45")  # c45: pure leaves
    assert back.clone().sampling == sampling


@pytest.mark.parametrize("kind", sorted(CLASSES))
def test_an_unknown_sampling_is_a_clear_error(kind: str) -> None:
    message = r"unknown sampling 'vote', expected one of: proportional, majority"
    with pytest.raises(HitabError, match=message):
        CLASSES[kind](sampling="vote").fit(np.zeros((2, 1)), np.array([0, 1]), COLUMNS)  # type: ignore[call-arg]
    with pytest.raises(HitabError, match=message):
        check_spec(ClassifierSpec(kind, {"sampling": "vote"}))
    good = CLASSES[kind]().fit(np.array([[0.0], [1.0]]), np.array([0, 1]), COLUMNS)
    d = good.to_dict()
    d["params"]["sampling"] = "vote"
    with pytest.raises(HitabError, match=message):
        TransitionClassifier.from_dict(d)


def _mixed(kind: str, sampling: str) -> tuple[TransitionClassifier, np.ndarray]:
    """A classifier that gives the query rows 2:1 odds between classes 4 and 6 (and, for the
    SVM, a three-way 2:1:0 vote), and the query rows."""
    if kind == "c45":  # one leaf: the same row with three labels
        X, y = np.full((3, 1), 5.0), np.array([4, 4, 6])
        return C45(sampling=sampling).fit(X, y, COLUMNS), np.full((4000, 1), 5.0)
    if kind == "knn":  # the three nearest: two of class 4, one of 6
        X, y = np.array([[4.9], [5.0], [5.1], [9.0]]), np.array([4, 6, 4, 6])
        return KNN(k=3, sampling=sampling).fit(X, y, COLUMNS), np.full((4000, 1), 5.02)
    X = np.array([[0.0], [0.5], [5.0], [5.5], [9.5], [10.0]])
    y = np.array([4, 4, 6, 6, 7, 7])
    clf = SVM(sampling=sampling, kernel="linear", C=100.0).fit(X, y, COLUMNS)
    return clf, np.full((4000, 1), 2.5)


@pytest.mark.parametrize("kind", sorted(CLASSES))
def test_majority_ignores_the_uniforms_and_proportional_follows_the_odds(kind: str) -> None:
    rng = np.random.default_rng(0)
    u = rng.random(4000)
    major, Q = _mixed(kind, "majority")
    sampled, _ = _mixed(kind, "proportional")
    proba = major.predict_proba(Q[:1])[0]
    np.testing.assert_array_equal(proba, sampled.predict_proba(Q[:1])[0])
    assert sorted(np.round(proba, 6).tolist())[-2:] == [round(1 / 3, 6), round(2 / 3, 6)]
    winner = int(major.predict(Q[:1])[0])
    assert major.choose(Q, u).tolist() == [winner] * 4000
    assert major.ignores_u
    assert not sampled.ignores_u
    drawn = sampled.choose(Q, u)
    share = float(np.mean(drawn == winner))
    assert abs(share - 2 / 3) < 0.03, share  # about 2 in 3, the rest the other class
    cum = np.cumsum(proba)
    expected = sampled.classes_[np.minimum(np.searchsorted(cum, u, side="right"), cum.size - 1)]
    np.testing.assert_array_equal(drawn, expected)


FAR = [-1e6, -1e3, 1e3, 1e6]


def _fit_line(make: Callable[[], TransitionClassifier]) -> TransitionClassifier:
    """Three classes along x in [0, 10]: 0 below 3, 1 in between, 2 above 7."""
    X = np.linspace(0.0, 10.0, 31)[:, None]
    y = np.where(X[:, 0] < 3, 0, np.where(X[:, 0] > 7, 2, 1))
    return make().fit(X, y, COLUMNS)


def test_c45_outside_its_range_takes_its_outermost_leaves() -> None:
    """A threshold splits at a midpoint, so every value below the lowest threshold falls in
    the lowest leaf and every value above the highest in the highest: the classes at the ends
    of the training range, however far out."""
    clf = _fit_line(C45)
    assert clf.predict(np.array([[v] for v in FAR])).tolist() == [0, 0, 2, 2]


def test_knn_outside_its_range_takes_the_nearest_end() -> None:
    """Distances are not clipped, so far out the nearest examples are those at the near end of
    the training range (for 3-NN: the three most extreme)."""
    for k in (1, 3):
        clf = _fit_line(lambda k=k: KNN(k=k))
        assert clf.predict(np.array([[v] for v in FAR])).tolist() == [0, 0, 2, 2]


def test_an_rbf_svm_far_outside_its_range_falls_back_to_its_intercept_class() -> None:
    """Far from every support vector the RBF kernel values vanish, the decision values are the
    intercepts alone, and the SVM predicts one fixed class on both sides: its intercept class,
    not the class at the near end of the training range (which C4.5 and K-NN give)."""
    clf = _fit_line(SVM)
    assert isinstance(clf, SVM)
    fallback = clf.intercept_class()
    assert fallback == 1  # the middle class: not the class of either end
    got = clf.predict(np.array([[v] for v in [*FAR, -15.0, 25.0]]))  # 1.5 ranges out too
    assert got.tolist() == [fallback] * 6
    np.testing.assert_array_equal(clf.decision_margin(np.array([[1e6]]))[0], clf.pair_intercept_)
    assert clf.predict(np.array([[1.0], [5.0], [9.0]])).tolist() == [0, 1, 2]  # inside: fine


@pytest.mark.parametrize(
    ("kernel", "far"), [("linear", [0, 0, 2, 2]), ("poly", [0, 0, 2, 2]), ("sigmoid", [0, 0, 0, 0])]
)
def test_other_svm_kernels_extrapolate_or_saturate(kernel: str, far: list[int]) -> None:
    """Linear and polynomial machines extrapolate their decision functions: far out, the class
    of the near end. The sigmoid kernel saturates: here one class on both sides."""
    clf = _fit_line(lambda: SVM(kernel=kernel))
    assert clf.predict(np.array([[v] for v in FAR])).tolist() == far
