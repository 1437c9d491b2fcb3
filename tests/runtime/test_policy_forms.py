"""Policies' compiled forms (``hitab.runtime.forms``): each built-in kernel against the numpy
``choose`` it stands for, on the same rows and uniforms, and a classifier whose compiled form is
registered here, from a test module, running compiled and equal to the reference interpreter."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hitab.domains.foraging.teachers import AGENT_SCRIPTS
from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.learn import C45, KNN, SVM, TransitionClassifier, register_classifier
from hitab.learn._tree import SplitKind, in_arc
from hitab.learn.fitting import unregister_classifier
from hitab.model.automaton import ClassifierSpec, StateKind
from hitab.model.features import Column, Domain, FloatArray, IntArray
from hitab.runtime import ReferenceInterpreter, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.runtime.forms import (
    Call,
    Layout,
    PolicyFormError,
    check_policy_form,
    compiled_choices,
    layout_of,
    register_policy_form,
    unregister_policy_form,
)
from hitab.runtime.jit import kernel
from hitab.runtime.policies import HandCoded, Script
from hitab.testing import random_library

needs_numba = pytest.mark.skipif(
    "numba" not in available_backends(), reason="the compiled backend cannot run here"
)

COLUMNS = [
    Column("d", Domain.continuous(0.0, 10.0)),
    Column("angle", Domain.toroidal(2 * np.pi)),
    Column("zone", Domain.categorical(["a", "b", "c"])),
    Column("near", Domain.boolean()),
]


def _rows(rng: np.random.Generator, n: int) -> FloatArray:
    """Rows of :data:`COLUMNS`, half of them on a coarse grid so that values repeat (mixed
    leaves, ties in distance and in votes)."""
    X = np.column_stack(
        [
            rng.uniform(-1.0, 11.0, n),
            rng.uniform(0.0, 2 * np.pi, n),
            rng.integers(0, 3, n),
            rng.integers(0, 2, n),
        ]
    ).astype(np.float64)
    grid = rng.random(n) < 0.5
    X[grid, 0] = np.round(X[grid, 0])
    X[grid, 1] = np.round(X[grid, 1])
    return X


def _fitted(factory: Any, seed: int) -> Iterator[TransitionClassifier]:
    rng = np.random.default_rng(seed)
    for _ in range(12):
        n = int(rng.integers(1, 40))
        X, y = _rows(rng, n), rng.integers(0, int(rng.integers(1, 5)), n) * 2 + 1
        yield factory(rng).fit(X, y, COLUMNS)


def _c45(rng: np.random.Generator) -> C45:
    return C45(
        min_samples_leaf=int(rng.integers(1, 3)),
        max_depth=None if rng.random() < 0.6 else int(rng.integers(1, 4)),
        pruning="pep" if rng.random() < 0.3 else "none",
        sampling="majority" if rng.random() < 0.3 else "proportional",
    )


def _knn(rng: np.random.Generator) -> KNN:
    return KNN(
        k=int(rng.integers(1, 6)),
        sampling="majority" if rng.random() < 0.5 else "proportional",
    )


@needs_numba
@pytest.mark.parametrize(("name", "factory"), [("c45", _c45), ("knn", _knn)])
def test_the_classifier_kernels_choose_as_numpy(name: str, factory: Any) -> None:
    """``c45_choose`` is ``C45.choose`` and ``knn_choose`` ``KNN.choose`` (both samplings), on
    every column kind, row by row with the same uniforms; C4.5's trees include arcs that wrap
    around 0 (the arc rule of ``learn/_tree.py`` compiled into the kernel)."""
    wraps = 0
    for seed in range(4):
        for clf in _fitted(factory, seed):
            rng = np.random.default_rng(seed)
            X, u = _rows(rng, 300), rng.random(300)
            check_policy_form(clf, X, u)
            if isinstance(clf, C45):
                t = clf.tree_
                wraps += int(((t.kind == SplitKind.ARC) & (t.lo > t.hi)).sum())
    assert name == "knn" or wraps > 0, "no tree split on an arc around 0"


@needs_numba
def test_hand_coded_kernels_choose_as_numpy() -> None:
    """A mix draws with ``mix_choose`` as ``HandCoded.choose`` does; a compiled rule (box
    foraging's) is called with its state's index."""
    draft = AGENT_SCRIPTS[0].draft
    names = [s.name for s in draft.states if s.kind is not StateKind.FLAG]
    mix = Script(draft, mix={n: 1 / len(names) for n in names})
    rng = np.random.default_rng(0)
    columns = [str(f) for f in draft.features]
    X, u = rng.uniform(0.0, 3.0, (200, len(columns))), rng.random(200)
    u[:3] = [0.0, 1 / len(names), np.nextafter(1.0, 0.0)]
    check_policy_form(HandCoded(mix, "start", columns), X, u)
    for script in AGENT_SCRIPTS:
        if script.compiled is None:
            continue
        cols = [str(f) for f in script.draft.features]
        X = rng.uniform(0.0, 3.0, (200, len(cols)))
        for s in script.draft.states:
            if s.kind is not StateKind.FLAG:
                check_policy_form(HandCoded(script, s.name, cols), X, u)


def test_what_has_no_compiled_form_runs_in_python() -> None:
    """The SVM, a subclass of a built-in classifier (it may choose otherwise) and a rule
    without a compiled form have no layout; the check says so."""

    class Picky(C45):
        pass

    X, y = np.array([[0.0, 0.0, 0.0, 0.0], [5.0, 1.0, 1.0, 1.0]]), np.array([0, 1])
    ruled = next(s for s in AGENT_SCRIPTS if s.rule is not None)
    rule = Script(ruled.draft, ruled.rule)
    policies = [SVM().fit(X, y, COLUMNS), Picky().fit(X, y, COLUMNS)]
    for p in [*policies, HandCoded(rule, "start", ["x"])]:
        assert layout_of(p) is None
        assert compiled_choices(p, X, np.zeros(2)) is None
    with pytest.raises(PolicyFormError, match="SVM has no compiled form"):
        check_policy_form(policies[0], X, np.zeros(2))


def test_in_arc_is_the_arc_of_both_kinds() -> None:
    x = np.array([0.0, 1.0, 2.0, 3.0, 5.0, 6.0])
    assert in_arc(x, 1.0, 3.0).tolist() == [False, True, True, False, False, False]
    assert in_arc(x, 5.0, 1.0).tolist() == [True, False, False, False, True, True]
    assert bool(in_arc(5.0, 5.0, 1.0))
    assert not bool(in_arc(1.0, 5.0, 1.0))


# -- a classifier of this module, with its compiled form registered from here -----------------


class Centroid(TransitionClassifier):
    """The class whose mean training row is nearest (squared differences summed column by
    column; a tie to the lower class). Deterministic, so ``choose`` is ``predict``."""

    kind = "test-centroid"
    means_: FloatArray

    def __init__(self, *, sampling: str = "majority") -> None:
        self.sampling = sampling

    def _fit(self, X: FloatArray, y: IntArray) -> None:
        self.means_ = np.array([X[y == c].mean(axis=0) for c in self.classes_])

    def _nearest(self, X: FloatArray) -> IntArray:
        X = self._check_X(X)
        acc = np.zeros((X.shape[0], self.classes_.size))
        for j in range(X.shape[1]):
            diff = X[:, j, None] - self.means_[None, :, j]
            acc += diff * diff
        out: IntArray = np.argmin(acc, axis=1)
        return out

    def predict_proba(self, X: FloatArray) -> FloatArray:
        return np.eye(self.classes_.size)[self._nearest(X)]

    def render(self, class_names: Sequence[str] | None = None) -> str:
        return f"nearest of {self.classes_.size} centroids"

    def responsible_examples(self, x: FloatArray) -> IntArray:
        return np.zeros(0, dtype=np.intp)

    def _state_dict(self) -> dict[str, Any]:
        return {"means": self.means_.tolist()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.means_ = np.asarray(state["means"], dtype=np.float64)


def centroid_layout(p: Centroid) -> Layout:
    """Ints: the number of classes and of columns, then the classes; floats: the means."""
    n_cls, nf = p.means_.shape
    ints = [n_cls, nf, *p.classes_.tolist()]
    return Layout(centroid_choose, ints, p.means_.ravel().tolist())


@kernel
def centroid_choose(ints: Any, floats: Any, X: Any, row: int, u: float, scratch: Any) -> int:
    """:meth:`Centroid.choose` for row ``X[row]``."""
    n_cls, nf = ints[0], ints[1]
    best, best_d = 0, np.inf
    for c in range(n_cls):
        acc = 0.0
        for j in range(nf):
            diff = X[row, j] - floats[c * nf + j]
            acc += diff * diff
        if acc < best_d:
            best, best_d = c, acc
    return int(ints[2 + best])


@pytest.fixture
def centroid_form() -> Iterator[None]:
    """``Centroid`` registered, as a classifier and with its compiled form, for one test."""
    register_classifier(Centroid)
    register_policy_form(Centroid, centroid_layout, [centroid_choose])
    try:
        yield
    finally:
        unregister_policy_form(Centroid)
        unregister_classifier(Centroid.kind)


@pytest.mark.usefixtures("centroid_form")
def test_a_classifier_registered_from_outside_runs_compiled_and_equals_the_reference() -> None:
    """Random testbed libraries with every classifier a ``Centroid``: the compiled backend runs
    every node compiled (the generated module calls this module's kernel), and the reference,
    numpy and compiled runtimes agree step for step."""
    X = _rows(np.random.default_rng(1), 50)
    check_policy_form(Centroid().fit(X, np.arange(50) % 3, COLUMNS), X, np.zeros(50))
    for seed in range(3):
        case = random_library(Testbed.VOCABULARY, seed, depth=2)
        catalog = case.catalog
        for a in [*catalog.dependencies(case.root), case.root]:
            catalog.add(a.replace(classifier=ClassifierSpec("test-centroid")), replace=True)
        root = catalog[case.root.name]
        ref = ReferenceInterpreter(Testbed(5, seed), root, catalog)
        runs = [
            VectorisedRuntime(Testbed(5, seed), root, catalog, backend=b)
            for b in available_backends()
        ]
        for t in range(120):
            want = ref.step()
            for rt in runs:
                got = rt.step()
                where = f"seed {seed}, step {t}, {rt.backend}"
                np.testing.assert_array_equal(want.stacks, got.stacks, err_msg=where)
                np.testing.assert_array_equal(want.transitions, got.transitions, err_msg=where)
                np.testing.assert_array_equal(ref.world.pos, rt.world.pos, err_msg=where)  # type: ignore[attr-defined]
        for rt in runs:
            if rt.backend == "numba":
                engine = rt._engine
                assert engine is not None
                assert engine.packed is not None
                assert engine.packed.compiled_nodes == len(rt.program.nodes)
                plain = getattr(centroid_choose, "py_func", centroid_choose)
                assert (plain, Call.CHOOSE) in engine.packed.forms.choose
                text = Path(engine.kernel.__file__).read_text()
                assert f"from {__name__} import centroid_choose as _choose_" in text


def test_registering_checks_its_arguments() -> None:
    with pytest.raises(HitabError, match="expected a class"):
        register_policy_form(Centroid(), centroid_layout)  # type: ignore[arg-type]
    with pytest.raises(HitabError, match="layout of Centroid is not callable"):
        register_policy_form(Centroid, "centroid_layout")  # type: ignore[arg-type]
