"""Episodic worlds: agents whose episode the world restarts start their automata afresh,
in both runtimes and under a hierarchy."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.model import Automaton, Catalog, Example, Ref, State, StateKind
from hitab.model.features import IntArray
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.teams.hierarchy import Hierarchy

S, B = StateKind.START, StateKind.BEHAVIOR


class Episodic(Testbed):
    """Agent 0's episode ends every fifth step."""

    def advance(self) -> None:
        super().advance()
        self._again = np.array([0]) if self.t % 5 == 0 else np.zeros(0, dtype=np.intp)

    def episode_restarts(self) -> IntArray:
        out: IntArray = getattr(self, "_again", np.zeros(0, dtype=np.intp))
        self._again = np.zeros(0, dtype=np.intp)
        return out


CHAIN = Automaton(
    "chain",
    (State("start", S), State("a", B, Ref("rest")), State("b", B, Ref("goto", ("home",)))),
    (),
    (),
    (Example("start", "a", {}), Example("a", "b", {}), Example("b", "b", {})),
)


@pytest.mark.parametrize("kind", [VectorisedRuntime, ReferenceInterpreter])
def test_a_restarted_episode_starts_from_start(kind: type[Runtime]) -> None:
    rt = kind(Episodic(2, 0), CHAIN, Catalog(Testbed.VOCABULARY))
    names = []
    for _ in range(7):
        rt.step()
        names.append((rt.stack_names(0)[0], rt.stack_names(1)[0]))
    # agent 0 is back in start after steps 5; agent 1 never restarts
    assert names == [
        ("a", "a"),
        ("b", "b"),
        ("b", "b"),
        ("b", "b"),
        ("start", "b"),
        ("a", "b"),
        ("b", "b"),
    ]
    assert isinstance(rt.world, Testbed)
    assert rt.world.stops[0] == 1  # goto stopped by the restart
    assert rt.world.starts[0] == 2  # goto started again in the new episode


def test_a_flat_team_restarts_its_agents_episodes() -> None:
    h = Hierarchy(Episodic(2, 0), Catalog(Testbed.VOCABULARY), agent_root=CHAIN)
    for _ in range(5):
        h.step()
    assert h.runtimes[0].stack_names(0) == ["start"]
    assert h.runtimes[0].stack_names(1) == ["b"]
