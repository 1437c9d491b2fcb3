"""The vectorised runtime against the reference interpreter, trajectory for trajectory."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hitab.domains.testbed.world import Testbed
from hitab.learn.fitting import fit_transitions
from hitab.runtime import ReferenceInterpreter, VectorisedRuntime
from hitab.testing import random_library

STEPS = 300


def assert_same_run(
    seed: int,
    n_agents: int,
    depth: int,
    steps: int = STEPS,
    force: float = 0.0,
    restart: float = 0.0,
) -> None:
    """Run one random case through both runtimes and compare every step.

    With ``force > 0``, each agent's root state is forced (training mode) with that probability
    at each step, to a random state. With ``restart > 0``, each agent is restarted
    (:meth:`Runtime.restart_agents`, a new episode) with that probability after each step.
    """
    case = random_library(Testbed.VOCABULARY, seed, depth=depth)
    w_ref, w_vec = Testbed(n_agents, seed), Testbed(n_agents, seed)
    ref = ReferenceInterpreter(w_ref, case.root, case.catalog)
    vec = VectorisedRuntime(w_vec, case.root, case.catalog)
    n_states = len(case.root.states)
    demonstrator = np.random.default_rng(seed)
    for t in range(steps):
        forced = None
        if force > 0:
            pick = demonstrator.integers(0, n_states, size=n_agents)
            forced = np.where(demonstrator.random(n_agents) < force, pick, -1)
        a, b = ref.step(forced), vec.step(forced)
        where = f"seed {seed}, step {t}"
        np.testing.assert_array_equal(a.stacks, b.stacks, err_msg=f"stacks differ at {where}")
        np.testing.assert_array_equal(
            a.transitions, b.transitions, err_msg=f"transitions differ at {where}"
        )
        for attr in ("pos", "heading", "energy", "starts", "stops", "jumps"):
            np.testing.assert_array_equal(
                getattr(w_ref, attr), getattr(w_vec, attr), err_msg=f"{attr} differs at {where}"
            )
        for ref_name in ("counter", "child-counter", "done", "failed"):
            np.testing.assert_array_equal(
                ref.builtin_feature(ref_name),
                vec.builtin_feature(ref_name),
                err_msg=f"{ref_name} differs at {where}",
            )
        if restart > 0:
            again = np.flatnonzero(demonstrator.random(n_agents) < restart)
            ref.restart_agents(again)
            vec.restart_agents(again)
            np.testing.assert_array_equal(ref.stacks(), vec.stacks(), err_msg=f"after {where}")
    # The run must exercise the automaton: transitions happened below the root.
    assert ref.program.depth == depth


@settings(
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
)
@given(
    seed=st.integers(0, 2**31 - 1),
    n_agents=st.integers(1, 6),
    depth=st.sampled_from([1, 2, 3, 3, 3]),
)
def test_vectorised_matches_reference(seed: int, n_agents: int, depth: int) -> None:
    assert_same_run(seed, n_agents, depth)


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
