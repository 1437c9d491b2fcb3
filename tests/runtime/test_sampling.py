"""Each classifier's sampling rule on every runtime: the reference interpreter, the numpy
backend and the compiled one (C4.5 and K-NN in the kernel, the SVM as a Python policy inside
the compiled step) choose the same next states, under majority and under proportional
sampling alike."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.model.automaton import Automaton, Catalog, ClassifierSpec, Example, State, StateKind
from hitab.model.refs import Ref
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.runtime.backend import available_backends

S, B = StateKind.START, StateKind.BEHAVIOR
STATES = (
    State("start", S),
    State("go", B, Ref("wander")),
    State("rest", B, Ref("rest")),
    State("left", B, Ref("turn-left")),
)
FEATURES = (Ref("energy"), Ref("heading"), Ref("zone"))
SPECS = {
    "c45": {"min_samples_leaf": 2},
    "knn": {"k": 3},
    "svm": {},
}


def _runtimes(world: type[Testbed], n: int, a: Automaton) -> dict[str, Runtime]:
    catalog = Catalog(Testbed.VOCABULARY)
    out: dict[str, Runtime] = {"reference": ReferenceInterpreter(world(n, 5), a, catalog)}
    for b in available_backends():
        rt = VectorisedRuntime(world(n, 5), a, catalog, backend=b)
        rt.wait_compiled()
        out[b] = rt
    return out


def _noisy(kind: str, sampling: str) -> Automaton:
    """Random examples from every state (the same seed for every classifier): mixed leaves and
    split votes wherever the labels disagree nearby."""
    rng = np.random.default_rng(11)
    names = [s.name for s in STATES]
    examples = []
    for _ in range(40):
        values = {
            "energy": float(rng.uniform(0, 1)),
            "heading": float(rng.uniform(0, 2 * np.pi)),
            "zone": float(rng.integers(0, 4)),
        }
        examples.append(Example(names[rng.integers(0, 4)], names[rng.integers(1, 4)], values))
    spec = ClassifierSpec(kind, {**SPECS[kind], "sampling": sampling})
    return Automaton("noisy", STATES, FEATURES, examples=tuple(examples), classifier=spec)


@pytest.mark.parametrize("sampling", ["majority", "proportional"])
@pytest.mark.parametrize("kind", sorted(SPECS))
def test_every_runtime_chooses_alike(kind: str, sampling: str) -> None:
    runs = _runtimes(Testbed, 12, _noisy(kind, sampling))
    ref = runs.pop("reference")
    for t in range(120):
        a = ref.step()
        for name, rt in runs.items():
            b = rt.step()
            where = f"{kind}, {sampling}, {name}, step {t}"
            np.testing.assert_array_equal(a.stacks, b.stacks, err_msg=where)
            np.testing.assert_array_equal(a.transitions, b.transitions, err_msg=where)
    numba = runs.get("numba")
    if isinstance(numba, VectorisedRuntime):
        assert numba.compiled
        engine = numba._engine
        assert engine is not None
        assert engine.packed is not None
        # C4.5 and K-NN are decided in the kernel (their rule is in the tables), the SVM not.
        assert (engine.packed.compiled_nodes == 1) is (kind != "svm")


@pytest.mark.parametrize("kind", ["c45", "knn"])
def test_majority_takes_the_plurality_and_proportional_draws(kind: str) -> None:
    """From ``start``, three examples at one point: two go, one rests. Under majority every
    agent goes; drawn, about a third rest. The same agents rest on every runtime."""
    values = {"energy": 0.5, "heading": 1.0, "zone": 2.0}
    examples = tuple(Example("start", to, values) for to in ("go", "rest", "go"))
    chosen = {}
    for sampling in ("majority", "proportional"):
        params = {"k": 3} if kind == "knn" else {}
        spec = ClassifierSpec(kind, {**params, "sampling": sampling})
        a = Automaton("odds", STATES, FEATURES, examples=examples, classifier=spec)
        runs = _runtimes(Testbed, 300, a)
        firsts = {name: rt.step().stacks[:, 0] for name, rt in runs.items()}
        for name, got in firsts.items():
            np.testing.assert_array_equal(firsts["reference"], got, err_msg=name)
        chosen[sampling] = firsts["reference"]
    assert chosen["majority"].tolist() == [1] * 300  # go, for every agent
    resting = float(np.mean(chosen["proportional"] == 2))
    assert 0.25 < resting < 0.42, resting


def test_a_knn_vote_tie_under_majority_goes_to_the_nearest_on_every_runtime() -> None:
    """2-NN with one neighbour of each class: ``KNN.predict`` gives the tie to the nearer
    one's class (``rest``, the higher state index), and so does the compiled kernel."""
    near = {"energy": 0.50, "heading": 1.0, "zone": 2.0}
    far = {"energy": 0.60, "heading": 1.0, "zone": 2.0}
    examples = (Example("start", "go", far), Example("start", "rest", near))
    spec = ClassifierSpec("knn", {"k": 2, "sampling": "majority"})
    a = Automaton("tie", STATES, FEATURES, examples=examples, classifier=spec)
    runs = _runtimes(Testbed, 20, a)
    for name, rt in runs.items():
        world = rt.world
        assert isinstance(world, Testbed)
        world.energy[:] = 0.52  # nearer to the rest example, in the start step's features
        assert rt.step().stacks[:, 0].tolist() == [2] * 20, name
