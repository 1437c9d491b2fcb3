"""Unlearning (chapter 5): every branch of Algorithms 2-6 on small hand-built cases."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.errors import HitabError
from hitab.learn import C45, KNN, SVM
from hitab.learn.base import TransitionClassifier
from hitab.learn.unlearning import (
    Rule,
    cosine_similarity,
    gather_for,
    gather_knn,
    gather_svm,
    gather_tree,
    metric_decision,
    metric_unlearn,
    nonmetric_unlearn,
    pearson_similarity,
    unit_scale,
)
from hitab.model.features import Column, Domain

X2 = [Column("a", Domain.continuous(0, 1)), Column("b", Domain.continuous(0, 1))]
X1 = [Column("x", Domain.continuous(0, 1))]


def arr(*rows: tuple[float, ...]) -> np.ndarray:
    return np.array(rows, dtype=np.float64)


# --- scaling and similarity -------------------------------------------------------------------


def test_unit_scale_by_domain() -> None:
    cols = [
        Column("d", Domain.continuous(0, 10)),
        Column("angle", Domain.toroidal(360)),
        Column("zone", Domain.categorical(["a", "b", "c"])),
        Column("on", Domain.boolean()),
    ]
    S = unit_scale(arr((5.0, 0.0, 2.0, 1.0), (20.0, 180.0, 0.0, 0.0)), cols)
    assert S.shape == (2, 1 + 2 + 3 + 1)
    assert S[0].tolist() == pytest.approx([0.5, 1.0, 0.5, 0, 0, 1, 1])
    # Continuous values are not clipped; opposite angles are 1 apart.
    assert S[1].tolist() == pytest.approx([2.0, 0.0, 0.5, 1, 0, 0, 0])
    assert np.linalg.norm(S[0, 1:3] - S[1, 1:3]) == pytest.approx(1.0)
    with pytest.raises(HitabError, match="shape"):
        unit_scale(arr((1.0, 2.0)), cols)


def test_cosine_and_pearson_similarity() -> None:
    A = arr((1.0, 0.0), (0.0, 1.0), (2.0, 2.0), (0.0, 0.0))
    b = np.array([1.0, 1.0])
    assert cosine_similarity(A, b).tolist() == pytest.approx(
        [1 / np.sqrt(2), 1 / np.sqrt(2), 1.0, 0.0]
    )
    assert cosine_similarity(arr((0.0, 0.0)), np.zeros(2)).tolist() == [1.0]
    rng = np.random.default_rng(0)
    A = rng.random((5, 4))
    b = rng.random(4)
    want = [np.corrcoef(a, b)[0, 1] for a in A]
    assert pearson_similarity(A, b).tolist() == pytest.approx(want)
    # Pearson is invariant to translation, cosine is not.
    assert pearson_similarity(A + 3.0, b).tolist() == pytest.approx(want)
    assert not np.allclose(cosine_similarity(A + 3.0, b), cosine_similarity(A, b))


# --- Algorithm 2's decision, branch by branch --------------------------------------------------


def test_lone_candidate_deleted_when_similar() -> None:
    rule, star = metric_decision(arr((1.0, 0.0)), np.array([1.0, 0.1]))
    assert (rule, star) == (Rule.LONE_SIMILAR, 0)


def test_lone_candidate_kept_when_not_similar() -> None:
    rule, star = metric_decision(arr((1.0, 0.0)), np.array([0.0, 1.0]))
    assert (rule, star) == (Rule.LONE_DISSIMILAR, None)
    # gamma sets the bar: cos = 0.8 passes 0.5 but not 0.9.
    M, e = arr((1.0, 0.0)), np.array([0.8, 0.6])
    assert metric_decision(M, e)[0] is Rule.LONE_SIMILAR
    assert metric_decision(M, e, gamma=0.9)[0] is Rule.LONE_DISSIMILAR


def test_identical_candidates_count_as_zero_radius() -> None:
    # Three copies of one point: zero radius; only m* (the first) is deleted.
    M = arr((0.1, 0.3), (0.1, 0.3), (0.1, 0.3))
    assert metric_decision(M, np.array([0.1, 0.35])) == (Rule.LONE_SIMILAR, 0)


def test_corrective_example_outside_the_hypersphere_keeps_the_group() -> None:
    M = arr((0.2, 0.2), (0.4, 0.2))
    assert metric_decision(M, np.array([0.9, 0.9])) == (Rule.OUTSIDE_GROUP, None)
    # On the sphere itself is not inside it (DISTANCE(e', c) < r is strict).
    assert metric_decision(M, np.array([0.5, 0.2]))[0] is Rule.OUTSIDE_GROUP


def test_second_sphere_with_one_dissimilar_candidate_deletes_m_star() -> None:
    M = arr((1.0, 0.0), (0.0, 1.0))
    e = np.array([0.9, 0.3])  # inside H; m* = (1, 0); cos(e, (0, 1)) = 0.32 < beta
    assert metric_decision(M, e) == (Rule.SECOND_LONE_DISSIMILAR, 0)


def test_second_sphere_with_one_similar_candidate_keeps() -> None:
    M = arr((1.0, 0.0), (0.0, 1.0))
    e = np.array([0.6, 0.5])  # inside H; cos(e, (0, 1)) = 0.64 >= beta
    assert metric_decision(M, e) == (Rule.SECOND_LONE_SIMILAR, None)
    assert metric_decision(M, e, beta=0.7) == (Rule.SECOND_LONE_DISSIMILAR, 0)


def test_outside_the_second_sphere_deletes_m_star() -> None:
    # m* = (0.9, 0.1) stands apart from the pair it shares H with; e lies near m*.
    M = arr((0.1, 0.9), (0.9, 0.1), (0.2, 0.8))
    assert metric_decision(M, np.array([0.8, 0.2])) == (Rule.OUTSIDE_SECOND, 1)


def test_inside_the_second_sphere_keeps() -> None:
    M = arr((0.6, 0.55), (0.2, 0.9), (0.9, 0.2))
    assert metric_decision(M, np.array([0.55, 0.5])) == (Rule.INSIDE_SECOND, None)


def test_pearson_similarity_option() -> None:
    # Cosine calls these similar; Pearson (after centring) calls them opposite.
    M, e = arr((0.9, 0.8, 0.7)), np.array([0.7, 0.8, 0.9])
    assert metric_decision(M, e)[0] is Rule.LONE_SIMILAR
    assert metric_decision(M, e, similarity="pearson")[0] is Rule.LONE_DISSIMILAR
    with pytest.raises(HitabError, match="unknown similarity"):
        metric_decision(M, e, similarity="jaccard")


# --- Algorithm 4: K-NN gathering ---------------------------------------------------------------


def test_knn_gathers_the_wrong_class_neighbour() -> None:
    X = arr((0.0,), (0.1,), (0.5,), (0.9,), (1.0,))
    y = np.array([0, 0, 1, 0, 0])
    clf = KNN(k=1).fit(X, y, X1)
    # 0.52 is nearest the lone class-1 example: misclassified, and the example is a candidate.
    assert gather_knn(clf, np.array([0.52]), 0, X, y).tolist() == [2]
    # Correctly classified: nothing.
    assert gather_knn(clf, np.array([0.05]), 0, X, y).tolist() == []
    # With mu = 0 nothing is ever a candidate (d itself has d's class).
    assert gather_knn(clf, np.array([0.52]), 0, X, y, mu=0).tolist() == []


def test_knn_border_example_kept_by_the_mu_test() -> None:
    # A class-1 cluster at 0.6..0.7 and class 0 below; 0.55 (class 0) has neighbours
    # 0.6, 0.65 (class 1) and 0.45 (class 0): 3-NN says 1.
    X = arr((0.3,), (0.4,), (0.45,), (0.6,), (0.65,), (0.7,))
    y = np.array([0, 0, 0, 1, 1, 1])
    clf = KNN(k=3).fit(X, y, X1)
    assert clf.predict(arr((0.55,))).tolist() == [1]
    # Each of 0.6 and 0.65 has two class-1 examples among its 3 nearest others: with itself,
    # 3 of its 4 = K + 1 have its class, more than mu = 2: border examples, kept.
    assert gather_knn(clf, np.array([0.55]), 0, X, y).tolist() == []
    # mu = 3 no longer protects them.
    assert gather_knn(clf, np.array([0.55]), 0, X, y, mu=3).tolist() == [3, 4]


def test_knn_isolated_example_is_not_a_border_example() -> None:
    # 0.5 (class 1) sits among class-0 examples: 1 of its K + 1 = 4 has its class.
    X = arr((0.3,), (0.4,), (0.45,), (0.5,), (0.55,), (0.6,))
    y = np.array([0, 0, 0, 1, 1, 0])
    clf = KNN(k=3).fit(X, y, X1)
    assert clf.predict(arr((0.52,))).tolist() == [1]
    # 0.5's nearest others: 0.45 (0), 0.55 (1), 0.4 (0) -> 2 of 4 have class 1 <= mu: candidate.
    # 0.55's: 0.5 (1), 0.6 (0), 0.45 (0) -> 2 of 4: candidate.
    assert gather_knn(clf, np.array([0.52]), 0, X, y).tolist() == [3, 4]


def test_one_nn_border_test_with_mu_one() -> None:
    X = arr((0.0,), (0.5,), (0.56,), (1.0,))
    y = np.array([0, 1, 1, 0])
    clf = KNN(k=1).fit(X, y, X1)
    # With mu = 1, 0.5 is kept: its nearest other (0.56) shares its class.
    assert gather_knn(clf, np.array([0.45]), 0, X, y, mu=1).tolist() == []
    # With the default mu = 2, K = 1 can never keep an example.
    assert gather_knn(clf, np.array([0.45]), 0, X, y).tolist() == [1]


# --- Algorithm 5: decision-tree gathering ------------------------------------------------------


def _tree_data() -> tuple[np.ndarray, np.ndarray]:
    # a < 0.5: class 0 unless b > 0.5 (class 1); a >= 0.5: class 2.
    X = arr(
        (0.1, 0.1), (0.2, 0.2), (0.3, 0.1),
        (0.1, 0.9), (0.2, 0.8), (0.3, 0.7),
        (0.8, 0.5), (0.9, 0.4), (0.7, 0.6), (0.9, 0.9),
    )  # fmt: skip
    y = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2, 2])
    return X, y


def test_tree_gathers_wrong_class_examples_under_the_leafs_parent() -> None:
    X, y = _tree_data()
    clf = C45().fit(X, y, X2)
    x = np.array([0.2, 0.75])  # lands in the class-1 leaf
    leaf = int(clf.leaf_index(x[None, :])[0])
    parent = clf.parent_of(leaf)
    assert parent > 0  # the leaf's parent is the inner node splitting on b
    under = clf.subtree_examples(parent)
    assert sorted(under.tolist()) == [0, 1, 2, 3, 4, 5]
    # Misclassified as 1 (true class 0): the class-1 examples under the parent.
    assert gather_tree(clf, x, 0, X, y).tolist() == [3, 4, 5]
    assert gather_tree(clf, x, 1, X, y).tolist() == []


def test_tree_with_a_root_leaf_uses_the_root() -> None:
    X = arr((0.1, 0.1), (0.2, 0.2), (0.3, 0.3))
    y = np.array([1, 1, 1])
    clf = C45().fit(X, y, X2)
    assert clf.tree_.n_nodes == 1
    assert gather_tree(clf, np.array([0.5, 0.5]), 0, X, y).tolist() == [0, 1, 2]


def test_pruned_tree_leaf_keeps_the_pruned_examples() -> None:
    X, y = _tree_data()
    y = y.copy()
    y[4] = 0  # noise that PEP may prune away
    pruned = C45(pruning="pep").fit(X, y, X2)
    x = np.array([0.2, 0.75])
    got = gather_tree(pruned, x, 2, X, y)
    predicted = int(pruned.predict(x[None, :])[0])
    leaf = int(pruned.leaf_index(x[None, :])[0])
    top = leaf if leaf == 0 else pruned.parent_of(leaf)
    want = [i for i in pruned.subtree_examples(top).tolist() if y[i] == predicted]
    assert got.tolist() == want


# --- Algorithm 6: SVM gathering ----------------------------------------------------------------


def test_svm_gathers_wrong_class_examples_within_the_widened_margin() -> None:
    X = arr((0.0,), (0.1,), (0.2,), (0.35,), (0.65,), (0.8,), (0.9,), (1.0,))
    y = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    clf = SVM(kernel="linear", C=10.0).fit(X, y, X1)
    x = np.array([0.6])  # class 1 by the SVM; say its true class is 0
    assert clf.predict(x[None, :]).tolist() == [1]
    f = clf.decision_margin(X)[:, 0]
    for tau in (1.0, 2.0, 4.0):
        want = [i for i in range(8) if y[i] == 1 and abs(f[i]) <= tau + 1e-12]
        assert gather_svm(clf, x, 0, X, y, tau=tau).tolist() == want
    narrow = gather_svm(clf, x, 0, X, y, tau=1.0)
    wide = gather_svm(clf, x, 0, X, y, tau=4.0)
    assert 4 in narrow.tolist()
    assert set(narrow.tolist()) < set(wide.tolist())
    assert gather_svm(clf, x, 1, X, y).tolist() == []
    with pytest.raises(HitabError, match="tau"):
        gather_svm(clf, x, 0, X, y, tau=0.0)


def test_svm_uses_the_machine_between_predicted_and_true_class() -> None:
    # Three classes along a line; x lies on class 1's side of the 1/2 border, its class is 2.
    X = arr((0.0,), (0.1,), (0.4,), (0.5,), (0.8,), (0.9,))
    y = np.array([0, 0, 1, 1, 2, 2])
    clf = SVM(kernel="linear", C=10.0).fit(X, y, X1)
    x = np.array([0.62])
    assert clf.predict(x[None, :]).tolist() == [1]
    pair = next(p for p, (i, j) in enumerate(clf.pairs_.tolist()) if {i, j} == {1, 2})
    f = clf.decision_margin(X)[:, pair]
    want = [i for i in range(6) if y[i] == 1 and abs(f[i]) <= 2.0]
    assert gather_svm(clf, x, 2, X, y).tolist() == want


def test_svm_falls_back_to_every_machine_that_voted_for_the_prediction() -> None:
    X = arr((0.0,), (0.1,), (0.4,), (0.5,), (0.8,), (0.9,))
    y = np.array([0, 0, 1, 1, 2, 2])
    clf = SVM(kernel="linear", C=10.0).fit(X, y, X1)
    x = np.array([0.45])
    assert clf.predict(x[None, :]).tolist() == [1]
    f_x = clf.decision_margin(x[None, :])[0]
    f = clf.decision_margin(X)
    voted = [
        p
        for p, (i, j) in enumerate(clf.pairs_.tolist())
        if (i == 1 and f_x[p] > 0) or (j == 1 and f_x[p] <= 0)
    ]
    assert len(voted) == 2  # 1 beats 0 and 2 at x
    want = [i for i in range(6) if y[i] == 1 and any(abs(f[i, p]) <= 2.0 for p in voted)]
    # Label 7 is unknown to the classifier: no (predicted, true) machine exists.
    assert gather_svm(clf, x, 7, X, y).tolist() == want
    assert want == [2, 3]


def test_svm_single_class_returns_every_example() -> None:
    X = arr((0.1,), (0.2,))
    y = np.array([1, 1])
    clf = SVM().fit(X, y, X1)
    assert gather_svm(clf, np.array([0.5]), 0, X, y).tolist() == [0, 1]


def test_gather_for_dispatches_on_type() -> None:
    X, y = _tree_data()
    x = np.array([0.2, 0.75])
    for clf, direct in (
        (KNN(k=1).fit(X, y, X2), lambda c: gather_knn(c, x, 0, X, y, mu=1)),
        (C45().fit(X, y, X2), lambda c: gather_tree(c, x, 0, X, y)),
        (SVM().fit(X, y, X2), lambda c: gather_svm(c, x, 0, X, y, tau=3.0)),
    ):
        fn = gather_for(clf, mu=1, tau=3.0)
        assert fn(clf, x, 0, X, y).tolist() == direct(clf).tolist()
    knn = KNN(k=1).fit(X, y, X2)
    assert gather_for(knn, mu=1)(knn, x, 0, X, y).tolist() == []  # a border example for mu = 1
    assert gather_for(knn)(knn, x, 0, X, y).tolist() == [4]
    tree = C45().fit(X, y, X2)
    assert gather_for(tree)(tree, x, 0, X, y).tolist() == [3, 4, 5]

    class Other(KNN):
        pass

    assert gather_for(Other(k=1)) is not None  # subclasses use their base's algorithm

    with pytest.raises(HitabError, match="no candidate-gathering algorithm for object"):
        gather_for(object())  # type: ignore[arg-type]


# --- the unlearning loops ----------------------------------------------------------------------


def test_metric_unlearning_deletes_a_similar_lone_candidate() -> None:
    X = arr((0.1, 0.1), (0.15, 0.2), (0.8, 0.85), (0.9, 0.8), (0.5, 0.52))
    y = np.array([0, 0, 1, 1, 1])  # (0.5, 0.52) is an error: it should be class 0
    E_X, E_y = arr((0.48, 0.5)), np.array([0])
    out = metric_unlearn(lambda: KNN(k=1), X, y, X2, E_X, E_y)
    assert out.removed.tolist() == [4]
    assert out.kept.tolist() == [0, 1, 2, 3]
    assert out.added.tolist() == [0]
    assert [s.rule for s in out.steps] == [Rule.LONE_SIMILAR]
    assert out.steps[0].candidates.tolist() == [4]
    assert out.classifier is not None
    assert out.classifier.predict(arr((0.5, 0.52))).tolist() == [0]
    assert out.X.tolist() == [*X[:4].tolist(), [0.48, 0.5]]
    assert out.y.tolist() == [0, 0, 1, 1, 0]


def test_metric_unlearning_keeps_a_dissimilar_lone_candidate() -> None:
    X = arr((0.0, 0.3), (1.0, 1.0))
    y = np.array([1, 0])
    E_X, E_y = arr((0.3, 0.0)), np.array([0])  # nearest is (0, 0.3): cos = 0
    out = metric_unlearn(lambda: KNN(k=1), X, y, X2, E_X, E_y)
    assert out.removed.tolist() == []
    assert [s.rule for s in out.steps] == [Rule.LONE_DISSIMILAR]
    assert out.X.shape == (3, 2)


def test_metric_unlearning_with_a_tree_keeps_a_group() -> None:
    X = arr((0.1,), (0.2,), (0.3,), (0.6,), (0.65,), (0.7,))
    y = np.array([0, 0, 0, 1, 1, 1])
    out = metric_unlearn(C45, X, y, X1, arr((0.95,)), np.array([0]))
    assert [s.rule for s in out.steps] == [Rule.OUTSIDE_GROUP]
    assert out.steps[0].candidates.tolist() == [3, 4, 5]
    assert out.removed.tolist() == []


def test_correct_and_candidate_free_steps() -> None:
    X = arr((0.3,), (0.4,), (0.45,), (0.6,), (0.65,), (0.7,))
    y = np.array([0, 0, 0, 1, 1, 1])
    E_X, E_y = arr((0.35,), (0.55,)), np.array([0, 0])
    out = metric_unlearn(lambda: KNN(k=3), X, y, X1, E_X, E_y)
    assert [s.rule for s in out.steps] == [Rule.CORRECT, Rule.NO_CANDIDATES]
    assert out.steps[1].predicted == 1


def test_nonmetric_removes_only_once_the_score_is_below_zero() -> None:
    # The error example 0.5 (class 1) misclassifies both corrective examples; with refits in
    # between, 0.55 still has it as nearest neighbour (0.05 away, 0.45 is 0.1 away).
    X = arr((0.0,), (0.1,), (0.5,), (1.0,))
    y = np.array([0, 0, 1, 0])
    E_X, E_y = arr((0.45,), (0.55,)), np.array([0, 0])
    out = nonmetric_unlearn(lambda: KNN(k=1), X, y, X1, E_X, E_y)
    assert [s.rule for s in out.steps] == [Rule.PUNISHED, Rule.PUNISHED]
    assert out.steps[0].removed.tolist() == []  # score 1 - 0.9 = 0.1: still kept
    assert out.steps[1].removed.tolist() == [2]  # 0.1 - 0.9 < 0: removed
    assert out.removed.tolist() == [2]
    assert out.scores is not None
    assert out.scores.tolist() == pytest.approx([1.0, 1.0, 1.0, 1.0, 1.0])
    # One strike is not enough.
    once = nonmetric_unlearn(lambda: KNN(k=1), X, y, X1, E_X[:1], E_y[:1])
    assert once.removed.tolist() == []
    assert once.scores is not None
    assert once.scores[2] == pytest.approx(0.1)
    # A score exactly 0 is not below zero: alpha = 0.5 needs three strikes.
    half = nonmetric_unlearn(lambda: KNN(k=1), X, y, X1, E_X, E_y, alpha=0.5)
    assert half.removed.tolist() == []
    # Carried-over scores count.
    low = nonmetric_unlearn(
        lambda: KNN(k=1), X, y, X1, E_X[:1], E_y[:1], scores=[1.0, 1.0, 0.5, 1.0]
    )
    assert low.removed.tolist() == [2]


def test_nonmetric_shares_the_penalty_among_candidates() -> None:
    X = arr((0.0,), (0.1,), (0.48,), (0.52,), (0.56,), (1.0,))
    y = np.array([0, 0, 1, 1, 1, 0])
    E_X, E_y = arr((0.5,)), np.array([0])
    out = nonmetric_unlearn(lambda: KNN(k=3), X, y, X1, E_X, E_y, gather=_all_neighbours)
    assert out.steps[0].candidates.tolist() == [2, 3, 4]
    assert out.scores is not None
    assert out.scores[2:5].tolist() == pytest.approx([0.7, 0.7, 0.7])


def _all_neighbours(
    clf: TransitionClassifier, x: np.ndarray, label: int, X: np.ndarray, y: np.ndarray
) -> np.ndarray:
    """A gatherer without K-NN's border test: every wrong-class neighbour."""
    assert isinstance(clf, KNN)
    nn = clf.kneighbors(x[None, :])[0]
    pred = int(clf.predict(x[None, :])[0])
    return np.sort(nn[y[nn] == pred]) if pred != label else np.zeros(0, dtype=np.intp)


def test_a_corrective_example_can_be_unlearned_later_in_the_batch() -> None:
    X = arr((0.0,), (1.0,))
    y = np.array([0, 1])
    E_X, E_y = arr((0.5,), (0.51,)), np.array([0, 1])
    out = metric_unlearn(lambda: KNN(k=1), X, y, X1, E_X, E_y)
    # 0.5 is as far from 0.0 as from 1.0; the tie goes to the lower index, class 0: correct.
    assert out.steps[0].rule is Rule.CORRECT
    assert out.steps[1].rule is Rule.LONE_SIMILAR
    assert out.steps[1].removed.tolist() == [2]  # pool index of E[0]
    assert out.removed.tolist() == []
    assert out.removed_corrective.tolist() == [0]
    assert out.added.tolist() == [1]


def test_preview_reports_without_fitting() -> None:
    X = arr((0.1, 0.1), (0.15, 0.2), (0.8, 0.85), (0.9, 0.8), (0.5, 0.52))
    y = np.array([0, 0, 1, 1, 1])
    E_X, E_y = arr((0.48, 0.5)), np.array([0])
    full = metric_unlearn(lambda: KNN(k=1), X, y, X2, E_X, E_y)
    peek = metric_unlearn(lambda: KNN(k=1), X, y, X2, E_X, E_y, preview=True)
    assert peek.classifier is None
    assert peek.removed.tolist() == full.removed.tolist()
    assert peek.X.tolist() == full.X.tolist()
    assert peek.n_fits == full.n_fits - 1
    # Nothing passed in was changed.
    assert X.shape == (5, 2)
    assert y.tolist() == [0, 0, 1, 1, 1]


def test_refit_schedules() -> None:
    X = arr((0.0,), (0.1,), (0.5,), (1.0,))
    y = np.array([0, 0, 1, 0])
    E_X, E_y = arr((0.05,), (0.9,), (0.95,)), np.array([0, 0, 0])  # all correct
    each = nonmetric_unlearn(lambda: KNN(k=1), X, y, X1, E_X, E_y)
    lazy = nonmetric_unlearn(lambda: KNN(k=1), X, y, X1, E_X, E_y, refit="on-removal")
    assert each.n_fits == 1 + 2 + 1  # C, a rebuild after each of the first two, the final one
    assert lazy.n_fits == 1 + 1
    assert each.X.tolist() == lazy.X.tolist()
    # A given classifier is used as C.
    clf = KNN(k=1).fit(X, y, X1)
    given = nonmetric_unlearn(
        lambda: KNN(k=1), X, y, X1, E_X, E_y, classifier=clf, refit="on-removal"
    )
    assert given.n_fits == 1
    with pytest.raises(HitabError, match="unknown refit"):
        nonmetric_unlearn(lambda: KNN(k=1), X, y, X1, E_X, E_y, refit="never")


def test_empty_g_learns_from_the_corrective_examples() -> None:
    E_X, E_y = arr((0.2,), (0.25,)), np.array([0, 0])
    for refit in ("each", "on-removal"):
        out = metric_unlearn(
            lambda: KNN(k=1), np.zeros((0, 1)), np.zeros(0, dtype=int), X1, E_X, E_y, refit=refit
        )
        assert out.steps[0].rule is Rule.EMPTY
        assert out.steps[1].rule is Rule.CORRECT
        assert out.classifier is not None
        assert out.X.tolist() == [[0.2], [0.25]]


def test_parameter_and_shape_errors() -> None:
    X, y = arr((0.0,), (1.0,)), np.array([0, 1])
    E_X, E_y = arr((0.4,)), np.array([1])
    f = lambda: KNN(k=1)  # noqa: E731
    with pytest.raises(HitabError, match="gamma"):
        metric_unlearn(f, X, y, X1, E_X, E_y, gamma=2.0)
    with pytest.raises(HitabError, match="beta"):
        metric_unlearn(f, X, y, X1, E_X, E_y, beta="high")  # type: ignore[arg-type]
    with pytest.raises(HitabError, match="alpha"):
        nonmetric_unlearn(f, X, y, X1, E_X, E_y, alpha=0.0)
    with pytest.raises(HitabError, match="scores"):
        nonmetric_unlearn(f, X, y, X1, E_X, E_y, scores=[1.0])
    with pytest.raises(HitabError, match="E must be"):
        metric_unlearn(f, X, y, X1, arr((0.4, 0.1)), E_y)
    with pytest.raises(HitabError, match="G must be"):
        metric_unlearn(f, X, y[:1], X1, E_X, E_y)
    with pytest.raises(HitabError, match="labels"):
        metric_unlearn(f, X, np.array([0.5, 1.0]), X1, E_X, E_y)
    clf = KNN(k=1).fit(X, y, X1)
    with pytest.raises(HitabError, match="mu"):
        gather_knn(clf, np.array([0.4]), 1, X, y, mu=-1)
    with pytest.raises(HitabError, match="1-dimensional"):
        gather_tree(C45().fit(X, y, X1), arr((0.4,)), 1, X, y)


@pytest.mark.parametrize(
    "make", [lambda: KNN(k=3), lambda: C45(), lambda: C45(pruning="pep"), lambda: SVM(gamma=2.0)]
)
def test_gathering_agrees_with_predict(make: object) -> None:
    rng = np.random.default_rng(1)
    X = rng.random((40, 2))
    y = (X[:, 0] * 3).astype(int)
    y[rng.random(40) < 0.2] = rng.integers(0, 3)  # some noise
    assert callable(make)
    clf = make().fit(X, y, X2)
    gather = gather_for(clf)
    for x in rng.random((25, 2)):
        pred = int(clf.predict(x[None, :])[0])
        assert gather(clf, x, pred, X, y).tolist() == []
        wrong = (pred + 1) % 3
        got = gather(clf, x, wrong, X, y)
        assert np.all(y[got] == pred)
