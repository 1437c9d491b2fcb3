"""C4.5: hand-computed split scores, toroidal arcs, multiway categories, PEP and flat evaluation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hitab.errors import FormatError, HitabError, NotFittedError
from hitab.learn.base import TransitionClassifier
from hitab.learn.c45 import (
    C45,
    SplitKind,
    Tree,
    entropy,
    gain_ratio,
    information_gain,
    split_info,
)
from hitab.model.features import Column, Domain

ANGLE = Column("angle", Domain.toroidal(360.0))
ZONE = Column("zone", Domain.categorical(["n", "ne", "e", "s"]))


def test_entropy_values() -> None:
    assert entropy([1, 1]) == pytest.approx(1.0)
    assert entropy([1, 1, 1, 1]) == pytest.approx(2.0)
    assert entropy([4, 0]) == 0.0
    assert entropy([0, 0]) == 0.0
    # -(9/14) log2(9/14) - (5/14) log2(5/14) = 0.40977 + 0.53051
    assert entropy([9, 5]) == pytest.approx(0.940286, abs=1e-6)
    # -(3/4) log2(3/4) - (1/4) log2(1/4) = 0.31128 + 0.5
    assert entropy([3, 1]) == pytest.approx(0.811278, abs=1e-6)


def test_entropy_rejects_bad_counts() -> None:
    with pytest.raises(ValueError, match="non-negative"):
        entropy([1, -1])
    with pytest.raises(ValueError, match="1-dimensional"):
        entropy([[1, 2]])


def test_gain_ratio_of_outlook_by_hand() -> None:
    # Quinlan's "play tennis" table split on Outlook: parent 9 yes / 5 no;
    # sunny 2 yes / 3 no, overcast 4 / 0, rain 3 / 2.
    #   H(S)        = 0.94029                     (see test_entropy_values)
    #   H(sunny)    = H(rain) = -(2/5)log2(2/5) - (3/5)log2(3/5) = 0.52877 + 0.44218 = 0.97095
    #   H(overcast) = 0
    #   expected    = 5/14 * 0.97095 + 4/14 * 0 + 5/14 * 0.97095 = 0.69354
    #   gain        = 0.94029 - 0.69354 = 0.24675
    #   split info  = -2 * (5/14) log2(5/14) - (4/14) log2(4/14) = 2 * 0.53051 + 0.51639 = 1.57741
    #   gain ratio  = 0.24675 / 1.57741 = 0.15643
    parent = [9, 5]
    children = [[2, 3], [4, 0], [3, 2]]
    assert information_gain(parent, children) == pytest.approx(0.24675, abs=1e-5)
    assert split_info([5, 4, 5]) == pytest.approx(1.57741, abs=1e-5)
    assert gain_ratio(parent, children) == pytest.approx(0.15643, abs=1e-5)


def test_information_gain_checks_children_add_up() -> None:
    with pytest.raises(ValueError, match="add up"):
        information_gain([3, 3], [[1, 1], [1, 1]])
    assert gain_ratio([3, 0], [[3, 0]]) == 0.0  # a single branch has no split information


# Quinlan's play-tennis data: outlook, temperature, humidity, windy -> play.
OUTLOOK = Column("outlook", Domain.categorical(["sunny", "overcast", "rain"]))
TEMPERATURE = Column("temperature", Domain.categorical(["hot", "mild", "cool"]))
HUMIDITY = Column("humidity", Domain.categorical(["high", "normal"]))
WINDY = Column("windy", Domain.boolean())
TENNIS = np.array(
    [
        [0, 0, 0, 0, 0],
        [0, 0, 0, 1, 0],
        [1, 0, 0, 0, 1],
        [2, 1, 0, 0, 1],
        [2, 2, 1, 0, 1],
        [2, 2, 1, 1, 0],
        [1, 2, 1, 1, 1],
        [0, 1, 0, 0, 0],
        [0, 2, 1, 0, 1],
        [2, 1, 1, 0, 1],
        [0, 1, 1, 1, 1],
        [1, 1, 0, 1, 1],
        [1, 0, 1, 0, 1],
        [2, 1, 0, 1, 0],
    ]
)


def test_play_tennis_tree() -> None:
    X, y = TENNIS[:, :4].astype(float), TENNIS[:, 4]
    clf = C45().fit(X, y, [OUTLOOK, TEMPERATURE, HUMIDITY, WINDY])
    t = clf.tree_
    # Outlook has the best gain ratio among the features with at least average gain.
    assert t.feature[0] == 0
    assert t.kind[0] == SplitKind.DISCRETE
    assert t.n_children[0] == 3
    assert np.array_equal(clf.predict(X), y)
    rules = clf.render(["no", "yes"]).splitlines()
    assert rules == [
        "outlook = sunny and humidity = high -> no  [3/3]",
        "outlook = sunny and humidity = normal -> yes  [2/2]",
        "outlook = overcast -> yes  [4/4]",
        "outlook = rain and windy = false -> yes  [3/3]",
        "outlook = rain and windy = true -> no  [2/2]",
    ]


def test_only_features_with_average_gain_compete_on_ratio() -> None:
    # Feature A isolates one example (tiny split information, high ratio, low gain); feature B
    # splits 10/10 into 7:3 and 3:7. C4.5 must pick B although A's gain ratio is higher.
    b = np.repeat([0.0, 1.0], 10)
    y = np.array([0] * 7 + [1] * 3 + [0] * 3 + [1] * 7)
    a = np.zeros(20)
    a[19] = 1.0  # a class-1 example
    gain_a = information_gain([10, 10], [[10, 9], [0, 1]])
    gain_b = information_gain([10, 10], [[7, 3], [3, 7]])
    assert gain_ratio([10, 10], [[10, 9], [0, 1]]) > gain_ratio([10, 10], [[7, 3], [3, 7]])
    assert gain_a < (gain_a + gain_b) / 2
    clf = C45(max_depth=1).fit(np.column_stack([a, b]), y, [WINDY, Column("b", Domain.boolean())])
    assert clf.tree_.feature[0] == 1


def test_root_threshold_maximises_gain_over_midpoints() -> None:
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 10, 30).round(1)
    y = ((x > 6.3) ^ (rng.random(30) < 0.2)).astype(int)
    clf = C45(max_depth=1).fit(x[:, None], y, [Column("x", Domain.continuous(0, 10))])
    values = np.unique(x)
    mids = (values[1:] + values[:-1]) / 2
    counts = np.bincount(y, minlength=2)
    gains = [
        information_gain(
            counts,
            [np.bincount(y[x <= t], minlength=2), np.bincount(y[x > t], minlength=2)],
        )
        for t in mids
    ]
    assert clf.tree_.lo[0] == pytest.approx(mids[int(np.argmax(gains))])


def test_midpoint_thresholds() -> None:
    col = [Column("x", Domain.continuous(0, 10))]
    clf = C45().fit(np.array([[1.0], [2.0], [4.0], [7.0]]), [0, 0, 1, 1], col)
    assert clf.tree_.lo[0] == 3.0
    # Duplicated values: the candidates lie between *distinct* consecutive values (2 and 5).
    clf = C45().fit(np.array([[1.0], [1.0], [2.0], [5.0], [5.0]]), [0, 0, 0, 1, 1], col)
    assert clf.tree_.lo[0] == 3.5
    assert clf.render(["a", "b"]).splitlines() == ["x <= 3.5 -> a  [3/3]", "x > 3.5 -> b  [2/2]"]


NORTH = np.array([340.0, 345.0, 350.0, 355.0, 0.0, 5.0, 10.0, 15.0])
OTHER = np.array([60.0, 100.0, 140.0, 180.0, 220.0, 260.0, 300.0])


def test_toroidal_class_around_zero_needs_one_arc() -> None:
    angles = np.concatenate([NORTH, OTHER])
    y = np.array([1] * NORTH.size + [0] * OTHER.size)
    # Any single threshold leaves an impure side: a class spanning 0 is not an interval of [0, 360).
    values = np.unique(angles)
    for t in (values[1:] + values[:-1]) / 2:
        sides = [y[angles <= t], y[angles > t]]
        assert max(entropy(np.bincount(s, minlength=2)) for s in sides) > 0
    clf = C45(max_depth=1).fit(angles[:, None], y, [ANGLE])
    t = clf.tree_
    assert t.kind[0] == SplitKind.ARC
    assert t.n_leaves == 2
    assert np.array_equal(clf.predict(angles[:, None]), y)
    # The arc wraps around 0: it runs from the midpoint of 300 and 340 to that of 15 and 60.
    assert (t.lo[0], t.hi[0]) == (320.0, 37.5)
    assert clf.render(["other", "north"]).splitlines() == [
        "angle in [320, 37.5) -> north  [8/8]",
        "angle not in [320, 37.5) -> other  [7/7]",
    ]
    queries = np.array([[359.9], [-5.0], [725.0], [37.4], [37.5], [319.9], [320.0], [180.0]])
    assert clf.predict(queries).tolist() == [1, 1, 1, 1, 0, 0, 1, 0]


def test_toroidal_arc_not_wrapping() -> None:
    angles = np.array([10.0, 30.0, 50.0, 170.0, 180.0, 190.0, 250.0, 300.0, 340.0])
    y = np.array([0, 0, 0, 1, 1, 1, 0, 0, 0])
    clf = C45(max_depth=1).fit(angles[:, None], y, [ANGLE])
    assert (clf.tree_.lo[0], clf.tree_.hi[0]) == (110.0, 220.0)
    assert np.array_equal(clf.predict(angles[:, None]), y)


def test_toroidal_in_random_data_beats_or_equals_a_threshold() -> None:
    # An arc split includes every threshold split (an arc ending at the wrap point), so the
    # arc-aware tree's root gain is at least the best threshold gain on the same data.
    rng = np.random.default_rng(11)
    x = rng.integers(0, 360, 40).astype(float)
    y = rng.integers(0, 2, 40)
    arc = C45(max_depth=1).fit(x[:, None], y, [ANGLE])
    thr = C45(max_depth=1).fit(x[:, None], y, [Column("x", Domain.continuous(0, 360))])
    counts = np.bincount(y, minlength=2)

    def root_gain(clf: C45) -> float:
        t = clf.tree_
        if t.n_nodes == 1:
            return 0.0
        return information_gain(counts, [t.counts[1], t.counts[2]])

    assert root_gain(arc) >= root_gain(thr) - 1e-12


def test_categorical_multiway_with_unseen_value() -> None:
    # zone "s" (index 3) never occurs in training.
    zones = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2, 2], dtype=float)
    y = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2, 0])
    clf = C45().fit(zones[:, None], y, [ZONE])
    t = clf.tree_
    assert t.kind[0] == SplitKind.DISCRETE
    assert t.n_children[0] == 4
    unseen = t.first_child[0] + 3
    assert t.feature[unseen] == -1
    assert t.n_samples[unseen] == 0
    assert np.array_equal(t.counts[unseen], t.counts[0])  # the parent's counts
    assert clf.predict_proba(np.array([[3.0]]))[0].tolist() == pytest.approx([0.4, 0.3, 0.3])
    assert np.array_equal(clf.responsible_examples(np.array([3.0])), np.arange(10))
    assert np.array_equal(clf.responsible_examples(np.array([1.0])), [3, 4, 5])
    text = clf.render(["a", "b", "c"])
    assert "zone = ne -> b  [3/3]" in text
    assert "zone = e -> c  [3/4; a 1/4]" in text
    assert "zone = s -> a  [4/10; b 3/10, c 3/10]  (no examples: parent's counts)" in text


def test_invalid_discrete_values_raise() -> None:
    with pytest.raises(HitabError, match="zone"):
        C45().fit(np.array([[0.0], [4.0]]), [0, 1], [ZONE])
    with pytest.raises(HitabError, match=r"zone'? got value 1\.5, expected an index"):
        C45().fit(np.array([[0.0], [1.5]]), [0, 1], [ZONE])
    clf = C45().fit(np.array([[0.0], [1.0]]), [0, 1], [ZONE])
    with pytest.raises(HitabError, match=r"got value 7, expected an index"):
        clf.predict(np.array([[7.0]]))


def test_boolean_split() -> None:
    vis = np.array([0.0, 0.0, 1.0, 1.0, 1.0])
    clf = C45().fit(vis[:, None], [0, 0, 1, 1, 1], [Column("ball-visible", Domain.boolean())])
    assert clf.render(["Search", "Go"]).splitlines() == [
        "ball-visible = false -> Search  [2/2]",
        "ball-visible = true -> Go  [3/3]",
    ]


def _noisy_blocks() -> tuple[np.ndarray, np.ndarray]:
    # Class 0 on [0, 1], class 1 on [2, 3], one mislabelled class-1 example inside class 0's block.
    x = np.concatenate([np.linspace(0, 1, 10), [0.55], np.linspace(2, 3, 10)])
    y = np.array([0] * 10 + [1] + [1] * 10)
    return x[:, None], y


def test_pep_prunes_noise_and_keeps_the_real_split() -> None:
    X, y = _noisy_blocks()
    col = [Column("x", Domain.continuous(0, 3))]
    full = C45().fit(X, y, col)
    pruned = C45(pruning="pep").fit(X, y, col)
    assert full.tree_.n_leaves == 4  # the noisy example gets a leaf of its own
    assert np.array_equal(full.predict(X), y)
    # Left node (10 + 1 examples): e'(t) = 1 + 1/2 = 1.5; its subtree E' = 0 + 3/2 = 1.5 with
    # SE = sqrt(1.5 * 9.5 / 11) = 1.14, so 1.5 <= 2.64: pruned. Root: e'(t) = 10.5 against
    # E' = 4/2 = 2, SE = sqrt(2 * 19 / 21) = 1.35: kept.
    t = pruned.tree_
    assert t.n_leaves == 2
    assert t.kind[0] == SplitKind.THRESHOLD
    assert t.lo[0] == 1.5
    assert t.counts[1].tolist() == [10, 1]
    assert pruned.render(["A", "B"]).splitlines() == [
        "x <= 1.5 -> A  [10/11; B 1/11]",
        "x > 1.5 -> B  [10/10]",
    ]
    # Examples survive pruning: the pruned leaf holds all 11 of its subtree's examples.
    assert np.array_equal(pruned.subtree_examples(1), np.arange(11))


def test_pep_keeps_a_tree_without_noise() -> None:
    x = np.concatenate([np.linspace(0, 1, 6), np.linspace(2, 3, 6), np.linspace(4, 5, 6)])
    y = np.repeat([0, 1, 2], 6)
    col = [Column("x", Domain.continuous(0, 5))]
    full = C45().fit(x[:, None], y, col)
    pruned = C45(pruning="pep").fit(x[:, None], y, col)
    assert pruned.tree_.n_nodes == full.tree_.n_nodes == 5


def test_single_leaf_renders_always_with_distribution() -> None:
    X = np.zeros((10, 1))
    y = np.array([0] * 6 + [1] * 3 + [2])
    clf = C45().fit(X, y, [Column("x", Domain.continuous(0, 1))])
    assert clf.tree_.n_nodes == 1
    assert clf.render(["Forward", "Left", "Right"]) == (
        "always -> Forward  [6/10; Left 3/10, Right 1/10]"
    )
    pure = C45().fit(X, np.zeros(10, dtype=int), [Column("x", Domain.continuous(0, 1))])
    assert pure.render(["Forward"]) == "always -> Forward  [10/10]"


def test_leaf_sampling_frequencies_match_leaf_proportions() -> None:
    # A random walk: one leaf holding Forward 6, Left 3, Right 1.
    X = np.zeros((10, 1))
    y = np.array([0] * 6 + [1] * 3 + [2])
    clf = C45().fit(X, y, [Column("x", Domain.continuous(0, 1))])
    n = 20_000
    draws = clf.sample(np.zeros((n, 1)), np.random.default_rng(123))
    freq = np.bincount(draws, minlength=3) / n
    p = np.array([0.6, 0.3, 0.1])
    se = np.sqrt(p * (1 - p) / n)
    assert np.all(np.abs(freq - p) < 3 * se), (freq, p, se)


def test_mixed_leaf_sampling_only_at_that_leaf() -> None:
    X, y = _noisy_blocks()
    clf = C45(pruning="pep").fit(X, y, [Column("x", Domain.continuous(0, 3))])
    n = 20_000
    rng = np.random.default_rng(5)
    left = clf.sample(np.full((n, 1), 0.2), rng)
    right = clf.sample(np.full((n, 1), 2.5), rng)
    p = 1 / 11
    assert abs(np.mean(left == 1) - p) < 3 * math.sqrt(p * (1 - p) / n)
    assert np.all(right == 1)


def test_responsible_and_subtree_examples() -> None:
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 10, (40, 2))
    y = (X[:, 0] > 5).astype(int) + (X[:, 1] > 7).astype(int)
    cols = [Column("a", Domain.continuous(0, 10)), Column("b", Domain.continuous(0, 10))]
    clf = C45().fit(X, y, cols)
    t = clf.tree_
    leaves = clf.leaf_index(X)
    assert np.all(t.feature[leaves] == -1)
    for i in range(40):
        resp = clf.responsible_examples(X[i])
        assert i in resp
        assert np.all(leaves[resp] == leaves[i])
        assert np.array_equal(resp, np.flatnonzero(leaves == leaves[i]))
        parent = clf.parent_of(int(leaves[i]))
        assert set(resp) <= set(clf.subtree_examples(parent))
    assert clf.parent_of(0) == -1
    assert np.array_equal(clf.subtree_examples(0), np.arange(40))
    for node in np.flatnonzero(t.feature >= 0):
        kids = range(t.first_child[node], t.first_child[node] + t.n_children[node])
        union = np.sort(np.concatenate([clf.subtree_examples(int(k)) for k in kids]))
        assert np.array_equal(union, clf.subtree_examples(int(node)))
        assert all(clf.parent_of(int(k)) == node for k in kids)
    with pytest.raises(HitabError, match="node id"):
        clf.subtree_examples(t.n_nodes)
    with pytest.raises(NotFittedError):
        C45().parent_of(0)


def test_render_mixed_rule() -> None:
    cols = [
        Column("distance-to(home)", Domain.continuous(0, 20)),
        Column("ball-visible", Domain.boolean()),
    ]
    # Four identical feature vectors (3 Release, 1 Wait) make a mixed leaf.
    X = np.array([[2.0, 1.0]] * 4 + [[8.0, 1.0], [9.0, 1.0], [2.0, 0.0], [7.0, 0.0]])
    y = np.array([1, 1, 1, 0, 0, 0, 0, 0])
    clf = C45().fit(X, y, cols)
    # Root: distance at 4.5 has gain 0.348 (ratio 0.364), ball-visible 0.204 (below average).
    assert clf.render(["Wait", "Release"]).splitlines() == [
        "distance-to(home) <= 4.5 and ball-visible = false -> Wait  [1/1]",
        "distance-to(home) <= 4.5 and ball-visible = true -> Release  [3/4; Wait 1/4]",
        "distance-to(home) > 4.5 -> Wait  [3/3]",
    ]
    assert clf.render().splitlines()[1].endswith("-> 1  [3/4; 0 1/4]")


def test_hyperparameters_are_validated_in_fit() -> None:
    X, y = np.array([[0.0], [1.0]]), [0, 1]
    for bad in ({"min_samples_leaf": 0}, {"max_depth": -1}, {"pruning": "rep"}):
        clf = C45(**bad)
        with pytest.raises(HitabError):
            clf.fit(X, y)


def test_min_samples_leaf_and_max_depth() -> None:
    rng = np.random.default_rng(1)
    X = rng.uniform(0, 1, (60, 3))
    y = rng.integers(0, 3, 60)
    for msl in (1, 3, 7):
        t = C45(min_samples_leaf=msl).fit(X, y).tree_
        assert t.n_samples[t.feature < 0].min() >= msl
    for depth in (0, 1, 2, 3):
        assert C45(max_depth=depth).fit(X, y).tree_.max_depth <= depth
    assert C45(max_depth=0).fit(X, y).tree_.n_nodes == 1


def test_json_round_trip_keeps_tree_arrays() -> None:
    X = np.column_stack([np.concatenate([NORTH, OTHER]), np.arange(15) % 4])
    y = np.array([1] * NORTH.size + [0] * OTHER.size)
    clf = C45(pruning="pep").fit(X, y, [ANGLE, ZONE])
    back = TransitionClassifier.from_dict(json.loads(json.dumps(clf.to_dict())))
    assert isinstance(back, C45)
    for name in Tree.__dataclass_fields__:
        assert np.array_equal(getattr(back.tree_, name), getattr(clf.tree_, name)), name
    assert back.render() == clf.render()
    broken = clf.to_dict()
    broken["state"]["first_child"][0] = 0  # the root as its own child
    with pytest.raises(FormatError, match="inconsistent"):
        TransitionClassifier.from_dict(broken)
    del broken["state"]["samples"]
    with pytest.raises(FormatError, match="malformed"):
        TransitionClassifier.from_dict(broken)


# Flat-array evaluation against a plain recursive walk, on random mixed data.
MIXED = [
    Column("c", Domain.continuous(-5, 5)),
    ANGLE,
    ZONE,
    Column("flag", Domain.boolean()),
]


def _naive_leaf(t: Tree, x: np.ndarray, node: int = 0) -> int:
    if t.feature[node] < 0:
        return node
    v = float(x[t.feature[node]])
    lo, hi = float(t.lo[node]), float(t.hi[node])
    if t.kind[node] == SplitKind.THRESHOLD:
        branch = 0 if v <= lo else 1
    elif t.kind[node] == SplitKind.ARC:
        inside = lo <= v < hi if lo <= hi else (v >= lo or v < hi)
        branch = 0 if inside else 1
    else:
        branch = int(v)
    return _naive_leaf(t, x, int(t.first_child[node]) + branch)


def _mixed_rows(rng: np.random.Generator, n: int, grid: bool) -> np.ndarray:
    c = rng.integers(-5, 6, n).astype(float) if grid else rng.uniform(-5, 5, n)
    a = rng.integers(0, 36, n) * 10.0 if grid else rng.uniform(0, 360, n)
    return np.column_stack([c, a, rng.integers(0, 4, n), rng.integers(0, 2, n)]).astype(float)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 40),
    n_classes=st.integers(1, 4),
    grid=st.booleans(),
    msl=st.integers(1, 3),
    max_depth=st.one_of(st.none(), st.integers(0, 4)),
    pruning=st.sampled_from(["none", "pep"]),
)
def test_flat_evaluation_matches_recursive_walk(
    seed: int,
    n: int,
    n_classes: int,
    grid: bool,
    msl: int,
    max_depth: int | None,
    pruning: str,
) -> None:
    rng = np.random.default_rng(seed)
    X = _mixed_rows(rng, n, grid)
    y = rng.integers(0, n_classes, n)
    clf = C45(min_samples_leaf=msl, max_depth=max_depth, pruning=pruning).fit(X, y, MIXED)
    t = clf.tree_
    # Queries: the training rows, fresh rows, and rows sitting exactly on every threshold and
    # arc end (where <= versus < matters).
    edges = []
    for node in np.flatnonzero(t.kind == SplitKind.THRESHOLD):
        edges.append((int(t.feature[node]), float(t.lo[node])))
    for node in np.flatnonzero(t.kind == SplitKind.ARC):
        edges += [
            (int(t.feature[node]), float(t.lo[node])),
            (int(t.feature[node]), float(t.hi[node])),
        ]
    on_edge = X[rng.integers(0, n, len(edges))].copy()
    for row, (j, v) in enumerate(edges):
        on_edge[row, j] = v
    Q = np.concatenate([X, _mixed_rows(rng, 50, grid), on_edge])
    leaves = clf.leaf_index(Q)
    assert leaves.tolist() == [_naive_leaf(t, q) for q in Q]
    # Every training example sits in the stored example slice of the leaf it reaches.
    for i, leaf in enumerate(leaves[:n]):
        assert i in t.samples[t.start[leaf] : t.stop[leaf]]
    # Leaves hold the counts of their examples; inner nodes the sum of their children.
    for node in range(t.n_nodes):
        mine = y[t.samples[t.start[node] : t.stop[node]]]
        if t.stop[node] > t.start[node]:
            expected = np.bincount(np.searchsorted(clf.classes_, mine), minlength=n_classes)
            assert np.array_equal(t.counts[node], expected[: clf.classes_.size])
    proba = clf.predict_proba(Q)
    assert np.allclose(proba.sum(axis=1), 1.0)


def test_arc_starting_at_zero_and_tiny_negative_angles() -> None:
    # The cut between 350 and 10 is exactly 0, so the arc is [0, 75). An angle of -1e-20 is 0 on
    # the circle (np.mod alone would give 360.0, outside the arc).
    angles = np.array([10.0, 30.0, 50.0, 100.0, 200.0, 300.0, 350.0])
    y = np.array([1, 1, 1, 0, 0, 0, 0])
    clf = C45(max_depth=1).fit(angles[:, None], y, [ANGLE])
    assert (clf.tree_.lo[0], clf.tree_.hi[0]) == (0.0, 75.0)
    assert ANGLE.domain.normalise(np.array([-1e-20]))[0] == 0.0
    assert clf.predict(np.array([[-1e-20], [0.0], [359.99]])).tolist() == [1, 1, 0]
