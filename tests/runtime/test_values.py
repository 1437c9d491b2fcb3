"""Values outside a feature's domain are refused at run time, as learning refuses them.

Learning (C4.5) refuses a boolean 0.7 or a category 1.4; running used to round them silently.
Every runtime now raises :class:`~hitab.errors.FeatureValueError`, naming the feature, the state
and the agent. Also: training mode's ``forced`` argument is checked with hitab's own errors.
"""

from __future__ import annotations

import re
from functools import partial
from typing import ClassVar

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import DefinitionError, FeatureValueError, HitabError
from hitab.model.automaton import Automaton, Catalog, Example, State, StateKind, Vocabulary
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime import ReferenceInterpreter, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.runtime.base import Runtime

RUNTIMES: list[type[Runtime]] = [
    ReferenceInterpreter,
    *(partial(VectorisedRuntime, backend=b) for b in available_backends()),  # type: ignore[misc]
]


class Probed(Testbed):
    """The testbed with one more feature per kind, whose values the test sets (``probe``)."""

    VOCABULARY: ClassVar[Vocabulary]

    def __init__(self, n_agents: int, seed: int | None = 0) -> None:
        super().__init__(n_agents, seed)
        self.probe = {"lit": np.zeros(n_agents), "kind": np.zeros(n_agents)}
        self.probe["level"] = np.full(n_agents, 0.5)
        self.probe["angle"] = np.zeros(n_agents)


def _probe(name: str) -> object:
    def fn(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        if not isinstance(world, Probed):
            raise TypeError("a probe feature outside the probed testbed")
        out: FloatArray = world.probe[name][idx]
        return out

    return fn


_PROBES = {
    "lit": Domain.boolean(),
    "kind": Domain.categorical(["a", "b", "c"]),
    "level": Domain.continuous(0.0, 1.0),
    "angle": Domain.toroidal(2 * np.pi),
}
Probed.VOCABULARY = Vocabulary.build(
    [
        *Testbed.VOCABULARY.features.values(),
        *(FeatureSpec(name, d, _probe(name)) for name, d in _PROBES.items()),  # type: ignore[arg-type]
    ],
    Testbed.VOCABULARY.behaviors.values(),
    Testbed.VOCABULARY.targets.values(),
)


def _automaton() -> Automaton:
    """Two states reading every probe; examples that make the tree split on each of them."""
    features = tuple(Ref(name) for name in _PROBES)
    examples = []
    for lit in (0.0, 1.0):
        for kind in (0.0, 1.0, 2.0):
            v = {"lit": lit, "kind": kind, "level": 0.5, "angle": 1.0}
            nxt = "rest" if lit and kind == 2.0 else "start"
            examples.append(Example("start", nxt, v))
            examples.append(Example("rest", "rest", v))
    return Automaton(
        "probing",
        (State("start", StateKind.START), State("rest", StateKind.BEHAVIOR, Ref("rest"))),
        features,
        examples=tuple(examples),
    )


def _run(runtime: type[Runtime], feature: str, value: float, agent: int = 2) -> Runtime:
    world = Probed(4, 0)
    rt = runtime(world, _automaton(), Catalog(Probed.VOCABULARY))
    rt.step()  # every value valid so far
    world.probe[feature][agent] = value
    return rt


@pytest.mark.parametrize("runtime", RUNTIMES)
@pytest.mark.parametrize(
    ("feature", "value", "expected"),
    [
        ("lit", 0.7, "0 or 1"),
        ("lit", 2.0, "0 or 1"),
        ("kind", 1.4, "a category index in [0, 3)"),
        ("kind", 3.0, "a category index in [0, 3)"),
        ("kind", -1.0, "a category index in [0, 3)"),
        ("level", np.nan, "a finite number"),
        ("level", np.inf, "a finite number"),
        ("angle", -np.inf, "a finite number"),
        ("lit", np.nan, "0 or 1"),
    ],
)
def test_a_value_outside_the_domain_is_refused(
    runtime: type[Runtime], feature: str, value: float, expected: str
) -> None:
    rt = _run(runtime, feature, value)
    with pytest.raises(FeatureValueError, match=re.escape(expected)) as info:
        rt.step()
    err = info.value
    assert (err.feature, err.automaton, err.agent) == (feature, "probing", 2)
    assert err.state in ("start", "rest")
    assert f"agent 2 in state {err.state!r} of automaton 'probing'" in str(err)


@pytest.mark.parametrize("runtime", RUNTIMES)
@pytest.mark.parametrize(
    ("feature", "value"), [("lit", 1.0), ("lit", -0.0), ("kind", 2.0), ("level", 7.5)]
)
def test_values_in_the_domain_run(runtime: type[Runtime], feature: str, value: float) -> None:
    """Continuous bounds scale, they do not limit: 7.5 in [0, 1] runs, as learning allows."""
    _run(runtime, feature, value).step()


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_forced_states_are_checked_with_hitab_errors(runtime: type[Runtime]) -> None:
    world = Probed(4, 0)
    rt = runtime(world, _automaton(), Catalog(Probed.VOCABULARY))
    with pytest.raises(HitabError, match=r"shape \(4,\), got shape \(3,\)"):
        rt.step(np.array([0, 1, -1]))
    with pytest.raises(HitabError, match=r"in \[-1, 2\), got values from -1 to 5"):
        rt.step(np.array([0, 1, 5, -1]))
    with pytest.raises(HitabError, match="integer state indices, got an array of float64"):
        rt.step(np.array([0.0, 1.0, 0.0, -1.0]))
    rt.step(np.array([1, -1, -1, 0]))  # a valid one still runs
    assert rt.stacks()[0, 0] == 1


def test_messages_use_the_right_article() -> None:
    with pytest.raises(DefinitionError, match="is an increment-counter state and cannot run"):
        State("count", StateKind.INCREMENT_COUNTER, Ref("rest"))
    with pytest.raises(DefinitionError, match="is a flag state and cannot run"):
        State("done", StateKind.FLAG, Ref("rest"))
