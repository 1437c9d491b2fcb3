"""The order of the basic behaviors' hooks, per agent and step, on every runtime and domain.

Line 930 of the dissertation: when an automaton changes state it "stops performing S_t's
behavior and starts performing S_t+1's"; ``docs/model.md`` (One timestep, step 4) and the
backends' promise of equal trajectories say the same. So for every agent: ``stop`` of the old
behavior, then ``start`` and ``step`` of the new one, whether each behavior is compiled or
plain Python and whichever has the lower number in the program.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pytest
from hooklog import (
    Line,
    attach,
    every_domain,
    first_difference,
    line_vocabulary,
    logged_vocabulary,
    per_agent_fields,
    plugin_domain,
)

from hitab.model.automaton import Automaton, Catalog, State, StateKind, Vocabulary
from hitab.model.behaviors import FunctionBehavior
from hitab.model.features import IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.testing import random_library

RuntimeFactory = Callable[[World, Automaton, Catalog], Runtime]
RUNTIMES: dict[str, RuntimeFactory] = {"reference": ReferenceInterpreter}
for _b in available_backends():
    RUNTIMES[_b] = lambda w, a, c, b=_b: VectorisedRuntime(w, a, c, backend=b)


def _switching(first: str, vocab: Vocabulary) -> tuple[Automaton, Catalog]:
    """States ``start``, then ``a`` and ``c`` in the order ``first`` says; no examples (the
    test forces every change)."""
    runs = ["a", "c"] if first == "a" else ["c", "a"]
    states = (
        State("start", StateKind.START),
        *(State(r, StateKind.BEHAVIOR, Ref(r)) for r in runs),
    )
    a = Automaton("switch", states, (Ref("x"),))
    return a, Catalog(vocab)


def _force(rt: Runtime, state: str) -> None:
    index = rt.program.nodes[0].automaton.state_names.index(state)
    rt.step(np.full(rt.n_agents, index, dtype=np.intp))


@pytest.mark.parametrize("name", sorted(RUNTIMES))
def test_a_plain_python_stop_does_not_undo_the_next_behaviors_step(name: str) -> None:
    """``c``'s stop sets x = 0 and ``a``'s step sets x = 7, both in plain Python (the feature
    is compiled, so the compiled step runs): after c -> a every agent has x = 7. The compiled
    backend used to run ``a`` (the lower number) before stopping ``c``, leaving x = 0."""

    def zero(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
        w.x[idx] = 0.0  # type: ignore[attr-defined]

    def seven(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
        w.x[idx] = 7.0  # type: ignore[attr-defined]

    base = line_vocabulary(False, False)
    vocab = Vocabulary.build(
        base.features.values(),
        [FunctionBehavior("a", seven), FunctionBehavior("c", lambda w, i, a: None, stop=zero)],
        [],
    )
    automaton, catalog = _switching("a", vocab)
    rt = RUNTIMES[name](Line(4, 0), automaton, catalog)
    if isinstance(rt, VectorisedRuntime):
        rt.wait_compiled()
    _force(rt, "c")
    _force(rt, "a")
    assert rt.world.x.tolist() == [7.0] * 4  # type: ignore[attr-defined]
    if name == "numba":
        assert isinstance(rt, VectorisedRuntime)
        assert rt.compiled


@pytest.mark.parametrize("name", sorted(RUNTIMES))
@pytest.mark.parametrize("first", ["a", "c"])
@pytest.mark.parametrize(
    ("compiled_a", "compiled_c"), list(itertools.product([False, True], [False, True]))
)
def test_hooks_run_stop_start_step_in_every_mix(
    name: str, first: str, compiled_a: bool, compiled_c: bool
) -> None:
    """Each hook appends its digit to the agent's x (c: start 1, step 2, stop 3; a: 4, 5, 6):
    c, then a, then c again reads 12, 12345, 12345612, for every mix of compiled and plain
    Python behaviors and both numberings."""
    automaton, catalog = _switching(first, line_vocabulary(compiled_a, compiled_c))
    rt = RUNTIMES[name](Line(3, 0), automaton, catalog)
    if isinstance(rt, VectorisedRuntime):
        rt.wait_compiled()
    x = rt.world.x  # type: ignore[attr-defined]
    for state, want in [("c", 12.0), ("a", 12345.0), ("c", 12345612.0), ("c", 123456122.0)]:
        _force(rt, state)
        assert rt.world.x.tolist() == [want] * 3, (state, x)  # type: ignore[attr-defined]


DOMAINS = every_domain()


def _python(vocab: Vocabulary, mix: str, seed: int) -> set[str]:
    """The behaviors that run logged in plain Python: all (``"python"``), or a seeded half
    (``"mixed"``: the others compiled where the world has compiled forms)."""
    names = sorted(vocab.behaviors)
    if mix == "python":
        return set(names)
    shuffled = np.random.default_rng(seed).permutation(names)
    return {str(n) for n in shuffled[: max(len(names) // 2, 1)]}


@pytest.mark.parametrize("mix", ["mixed", "python"])
@pytest.mark.parametrize("domain", sorted(DOMAINS))
def test_hook_order_matches_the_reference_on_every_domain(domain: str, mix: str) -> None:
    """Random libraries over each domain's vocabulary, the demonstrator forcing root states now
    and then and agents restarted between steps: every runtime calls the same hooks, in the
    same order, per step and agent, with the agent's rows of the world equal at each call."""
    spec = DOMAINS[domain]  # every registered domain, the plug-in's too
    fields = per_agent_fields(spec.world)
    calls = 0
    for seed in range(3):
        python = _python(spec.vocabulary, mix, seed)
        vocab = logged_vocabulary(spec.vocabulary, python.__contains__)
        case = random_library(vocab, seed, depth=2 + seed % 2)
        n_states = len(case.root.states)
        logs, runs = {}, {}
        for name, make in RUNTIMES.items():
            world = spec.world(6, seed)
            logs[name] = attach(world, fields)
            runs[name] = rt = make(world, case.root, case.catalog)
            if isinstance(rt, VectorisedRuntime):
                rt.wait_compiled()
        demonstrator = np.random.default_rng(1000 + seed)
        n = runs["reference"].n_agents
        for _ in range(60):
            pick = demonstrator.integers(0, n_states, size=n)
            forced = np.where(demonstrator.random(n) < 0.2, pick, -1)
            again = np.flatnonzero(demonstrator.random(n) < 0.05)
            for rt in runs.values():
                rt.step(forced)
                rt.restart_agents(again)
        calls += sum(len(v) for v in logs["reference"].values())
        for name in RUNTIMES:
            where = first_difference(logs["reference"], logs[name])
            assert where is None, f"{domain}, {mix}, seed {seed}, {name}: {where}"
    assert calls > 30, f"{domain}, {mix}: only {calls} hook calls were logged"


def test_every_registered_domain_has_its_hook_order_compared() -> None:
    """The domain comparison above is parametrised over every domain registered now (the
    plug-in's registered as its entry point would), with and without compiled behaviors: a
    domain registered after the list was drawn up, or left out of it, fails here."""
    registered = set(every_domain())
    marks = getattr(test_hook_order_matches_the_reference_on_every_domain, "pytestmark", [])
    params = {m.args[0]: list(m.args[1]) for m in marks if m.name == "parametrize"}
    assert params["mix"] == ["mixed", "python"]
    missing = registered - set(params["domain"])
    assert not missing, f"registered domains whose hook order is not compared: {sorted(missing)}"
    assert plugin_domain().name in params["domain"]
