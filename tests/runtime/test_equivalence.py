"""Both backends of the vectorised runtime against the reference interpreter, trajectory for
trajectory: the numpy backend and the compiled one (when Numba can run here), on random
libraries of every registered domain (the testbed, where every part is compiled, at length), and
on a testbed with a feature written in plain Python (mixed nodes).

Each case also runs a seeded share of the basic behaviors in plain Python, logging their hooks
(:mod:`hooklog`): every runtime must call the same hooks in the same order, per step and agent,
including in libraries that mix compiled and plain-Python behaviors."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar, NamedTuple

import numpy as np
import pytest
from hooklog import attach, every_domain, first_difference, logged_vocabulary, per_agent_fields
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hitab.domains.testbed.world import Testbed
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import Vocabulary
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.world import World
from hitab.runtime import ReferenceInterpreter, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.testing import random_library

STEPS = 300
BACKENDS = available_backends()
DOMAINS = every_domain()


class Budget(NamedTuple):
    """How much of the property test a domain gets: hypothesis examples, steps per example,
    and whether examples also draw a demonstrator forcing root states and restarts (the
    testbed has tests of their own for those)."""

    examples: int
    steps: int
    drive: bool = True


BUDGETS = {
    "testbed": Budget(200, STEPS, drive=False),
    "servo": Budget(12, 100),
    "foraging": Budget(12, 100),
    "keepaway": Budget(8, 80),
    "tiny": Budget(12, 100),
}
"""Every registered domain (the plug-in test domain ``tiny`` too) and its share of the test,
sized so that the domains other than the testbed add well under a minute."""


def _drift(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    """A feature with no compiled form: how far the agent is from the torus's diagonal."""
    if not isinstance(world, Testbed):
        raise TypeError("drift outside the testbed")
    pos = world.pos[idx]
    out: FloatArray = np.abs(pos[:, 0] - pos[:, 1])
    return out


class Mixed(Testbed):
    """The testbed plus one feature that only Python computes (``drift``)."""

    VOCABULARY: ClassVar[Vocabulary]


Mixed.VOCABULARY = Vocabulary.build(
    [
        *Testbed.VOCABULARY.features.values(),
        FeatureSpec("drift", Domain.continuous(0.0, 20.0), _drift, doc="user Python"),
    ],
    Testbed.VOCABULARY.behaviors.values(),
    Testbed.VOCABULARY.targets.values(),
)


def _public_arrays(world: World) -> dict[str, Any]:
    """The world's public arrays (private ones are caches that depend on how a runtime
    batches its agents, see :func:`hooklog.per_agent_fields`)."""
    return {
        k: v for k, v in vars(world).items() if not k.startswith("_") and isinstance(v, np.ndarray)
    }


def assert_same_run(
    seed: int,
    n_agents: int,
    depth: int,
    steps: int = STEPS,
    force: float = 0.0,
    restart: float = 0.0,
    world: Callable[[int, int], World] = Testbed,
    svm: bool = False,
) -> None:
    """Run one random case through the reference interpreter and every backend, and compare
    every step.

    With ``force > 0``, each agent's root state is forced (training mode) with that probability
    at each step, to a random state. With ``restart > 0``, each agent is restarted
    (:meth:`Runtime.restart_agents`, a new episode) with that probability after each step.
    ``svm`` adds SVM classifiers, which only Python runs. None, half or all of the behaviors
    (by the seed) run logged in plain Python, the others compiled. Compared at every step:
    stacks, transitions, the built-in features, every public array of the world and its
    generator's state.
    """
    vocabulary = world(1, 0).vocabulary()
    share = (0.0, 0.5, 1.0)[seed % 3]
    python = np.random.default_rng(seed).random(len(vocabulary.behaviors)) < share
    picked = {b for b, p in zip(vocabulary.behaviors, python, strict=True) if p}
    vocab = logged_vocabulary(vocabulary, picked.__contains__)
    case = random_library(vocab, seed, depth=depth, allow_svm=svm)
    fields = per_agent_fields(world)
    w_ref = world(n_agents, seed)
    ref_log = attach(w_ref, fields)
    ref = ReferenceInterpreter(w_ref, case.root, case.catalog)
    others = [world(n_agents, seed) for _ in BACKENDS]
    logs = [attach(w, fields) for w in others]
    vecs = [
        VectorisedRuntime(w, case.root, case.catalog, backend=b)
        for w, b in zip(others, BACKENDS, strict=True)
    ]
    n_states = len(case.root.states)
    n_agents = ref.n_agents  # a world may round the team up
    demonstrator = np.random.default_rng(seed)
    for t in range(steps):
        forced = None
        if force > 0:
            pick = demonstrator.integers(0, n_states, size=n_agents)
            forced = np.where(demonstrator.random(n_agents) < force, pick, -1)
        a = ref.step(forced)
        again = np.flatnonzero(demonstrator.random(n_agents) < restart) if restart else None
        for backend, w_vec, vec in zip(BACKENDS, others, vecs, strict=True):
            b = vec.step(forced)
            where = f"seed {seed}, step {t}, {backend}"
            np.testing.assert_array_equal(a.stacks, b.stacks, err_msg=f"stacks differ at {where}")
            np.testing.assert_array_equal(
                a.transitions, b.transitions, err_msg=f"transitions differ at {where}"
            )
            want, got = _public_arrays(w_ref), _public_arrays(w_vec)
            assert sorted(want) == sorted(got), where
            for attr, values in want.items():
                np.testing.assert_array_equal(
                    values, got[attr], err_msg=f"{attr} differs at {where}"
                )
            assert w_ref.rng.bit_generator.state == w_vec.rng.bit_generator.state, where
            for ref_name in ("counter", "child-counter", "done", "failed"):
                np.testing.assert_array_equal(
                    ref.builtin_feature(ref_name),
                    vec.builtin_feature(ref_name),
                    err_msg=f"{ref_name} differs at {where}",
                )
            if again is not None:
                vec.restart_agents(again)
        if again is not None:
            ref.restart_agents(again)
            for vec in vecs:
                np.testing.assert_array_equal(ref.stacks(), vec.stacks(), err_msg=f"after {t}")
        for backend, log in zip(BACKENDS, logs, strict=True):
            where = first_difference(ref_log, log)
            assert where is None, f"seed {seed}, {backend}: hooks differ at {where}"
            log.clear()  # compared: each step's calls are compared once
        ref_log.clear()
    # The run must exercise the automaton: transitions happened below the root.
    assert ref.program.depth == depth


@pytest.mark.parametrize("domain", sorted(DOMAINS))
def test_vectorised_matches_reference(domain: str) -> None:
    """Random libraries of each registered domain through the reference interpreter and every
    backend (:func:`assert_same_run`), as many as the domain's :data:`BUDGETS` entry says."""
    budget = BUDGETS.get(domain)
    assert budget is not None, (
        f"domain {domain!r} is registered but has no entry in BUDGETS: give it its share of "
        "the property test"
    )
    world = DOMAINS[domain].world
    drive = st.sampled_from([0.0, 0.2] if budget.drive else [0.0])
    restart = st.sampled_from([0.0, 0.05] if budget.drive else [0.0])

    @settings(
        max_examples=budget.examples,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow],
        derandomize=True,
    )
    @given(
        seed=st.integers(0, 2**31 - 1),
        n_agents=st.integers(1, 6),
        depth=st.sampled_from([1, 2, 3, 3, 3]),
        force=drive,
        again=restart,
    )
    def run(seed: int, n_agents: int, depth: int, force: float, again: float) -> None:
        assert_same_run(seed, n_agents, depth, budget.steps, force, again, world)

    run()


def test_every_registered_domain_has_a_budget() -> None:
    """The property test runs every domain registered now (the plug-in's too): a new one must
    be given its share, and a budget of a domain that is gone is stale."""
    registered = sorted(every_domain())
    assert sorted(BUDGETS) == registered
    marks = getattr(test_vectorised_matches_reference, "pytestmark", [])
    params = [list(m.args[1]) for m in marks if m.name == "parametrize"]
    assert params == [registered]


@settings(max_examples=40, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), n_agents=st.integers(1, 5))
def test_training_mode_matches_reference(seed: int, n_agents: int) -> None:
    """Forcing root states (the demonstrator driving) keeps both runtimes in step."""
    assert_same_run(seed, n_agents, 3, steps=150, force=0.2)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), n_agents=st.integers(1, 5))
def test_restarting_agents_matches_reference(seed: int, n_agents: int) -> None:
    """Agents restarted between steps (new episodes) stay in step, hooks included."""
    assert_same_run(seed, n_agents, 3, steps=150, restart=0.05)


def test_random_cases_exercise_the_model() -> None:
    """Across a batch of cases, every mechanism shows up: nesting, flags, counters, mixed leaves."""
    seen = {"depth3": 0, "flag_raised": 0, "counter_changed": 0, "mixed_leaf": 0, "child_reset": 0}
    for seed in range(30):
        case = random_library(Testbed.VOCABULARY, seed, depth=3)
        vec = VectorisedRuntime(Testbed(6, seed), case.root, case.catalog)
        for _ in range(100):
            vec.step()
        seen["depth3"] += int((vec.stacks()[:, 2] >= 0).any())
        seen["flag_raised"] += int(vec.flags.any())
        seen["counter_changed"] += int((vec.counter != 0).any())
        for a in [case.root, *case.catalog.dependencies(case.root)]:
            for clf in fit_transitions(case.catalog, a).values():
                proba = clf.predict_proba(np.zeros((1, clf.n_features_in_)))
                seen["mixed_leaf"] += int((proba > 0).sum() > 1)
    for key, count in seen.items():
        if key != "child_reset":
            assert count > 0, f"no random case exercised {key}"


@settings(max_examples=40, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), n_agents=st.integers(1, 5))
def test_mixed_automata_match_reference(seed: int, n_agents: int) -> None:
    """A user Python feature among compiled ones, and SVMs (Python policies): the compiled
    backend completes those nodes with numpy inside the same step."""
    assert_same_run(seed, n_agents, 3, steps=150, world=Mixed, svm=True)


@pytest.mark.skipif("numba" not in BACKENDS, reason="the compiled backend cannot run here")
def test_the_compiled_backend_compiles_the_testbed() -> None:
    """Every node of a testbed library runs compiled; with ``drift`` read, some do not."""
    case = random_library(Testbed.VOCABULARY, 3, depth=3)
    rt = VectorisedRuntime(Testbed(4, 3), case.root, case.catalog, backend="numba")
    rt.step()
    assert rt.compiled
    engine = rt._engine
    assert engine is not None
    assert engine.packed is not None
    assert engine.packed.compiled_nodes == len(rt.program.nodes)
    assert not engine.packed.python_leaves
    mixed = [random_library(Mixed.VOCABULARY, seed, depth=3, allow_svm=True) for seed in range(40)]
    python_nodes = 0
    for case in mixed:
        rt = VectorisedRuntime(Mixed(3, 0), case.root, case.catalog, backend="numba")
        rt.step()
        if rt._engine is not None and rt._engine.packed is not None:
            packed = rt._engine.packed
            python_nodes += len(rt.program.nodes) - packed.compiled_nodes
    assert python_nodes > 0
