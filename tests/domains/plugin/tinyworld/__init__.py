"""A third-party domain, as another package would ship one: registered through the
``hitab.domains`` entry point of its distribution metadata (``tinyworld-0.1.dist-info``), never
named anywhere in hitab. It declares a curriculum of one lesson, which ``hitab train tiny`` and
the trainer page run as they run the built-in domains'."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from hitab import (
    Automaton,
    Curriculum,
    Domain,
    DomainSpec,
    Drawing,
    FeatureSpec,
    FunctionBehavior,
    FunctionTeacher,
    Lesson,
    Ref,
    State,
    StateKind,
    Vocabulary,
    World,
)
from hitab.model.features import FloatArray, IntArray
from hitab.training.curriculum import Episode, agent_session


class Tiny(World):
    """Agents on a line, stepping left or right."""

    name: ClassVar[str] = "tiny"
    n_uniforms: ClassVar[int] = 0
    drawing: ClassVar[Drawing] = Drawing(agent_size=0.5)

    def __init__(self, n_agents: int, seed: int | None = 0) -> None:
        super().__init__(n_agents, seed)
        self.x = self.rng.uniform(0.0, 10.0, size=self.n_agents)

    def advance(self) -> None:
        self.x = np.clip(self.x, 0.0, 10.0)
        self.t += 1

    def snapshot(self) -> dict[str, Any]:
        return {"t": self.t, "x": self.x.tolist()}

    def scene(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "bounds": [0.0, -1.0, 10.0, 1.0],
            "agents": {
                "x": self.x.tolist(),
                "y": [0.0] * self.n_agents,
                "heading": [0.0] * self.n_agents,
            },
            "objects": [],
            "targets": {},
        }

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        raise ValueError(f"tiny has no target {target!r}")


def _x(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    assert isinstance(w, Tiny)
    return np.asarray(w.x[idx], dtype=np.float64)


def _move(step: float) -> Any:
    def fn(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
        assert isinstance(w, Tiny)
        w.x[idx] += step

    return fn


Tiny.VOCABULARY = Vocabulary.build(
    [FeatureSpec("x", Domain.continuous(0.0, 10.0), _x)],
    [FunctionBehavior("left", _move(-0.1)), FunctionBehavior("right", _move(0.1))],
    [],
)


def middle_draft() -> Automaton:
    """``middle``: step toward the middle of the line."""
    b = StateKind.BEHAVIOR
    return Automaton(
        "middle",
        (
            State("start", StateKind.START),
            State("left", b, Ref("left")),
            State("right", b, Ref("right")),
        ),
        (Ref("x"),),
    )


def toward_middle(state: str, f: Mapping[str, float]) -> str:
    return "right" if f["x"] < 5.0 else "left"


def _anywhere(ep: Episode) -> None:
    assert isinstance(ep.world, Tiny)
    ep.world.x[0] = ep.rng.uniform(0.0, 10.0)


CURRICULUM = Curriculum(
    "tiny",
    (
        Lesson(
            "middle",
            middle_draft,
            agent_session(lambda setup: Tiny(1, setup.lesson_seed)),
            lambda seed: FunctionTeacher(toward_middle),
            summary="step toward the middle",
            episodes=6,
            steps=60,
            place=_anywhere,
            quiet=2,
        ),
    ),
)

DOMAIN = DomainSpec(Tiny, "agents on a line (a test plug-in)", curriculum=CURRICULUM)
