"""The headless demo: a scripted demonstrator teaches one agent, the team runs what it learned.

The behavior taught on the testbed world is stateful: *seek* the beacon while energy lasts,
*jump* (one-shot) when near the beacon, go *home* when energy runs low and *rest* there until energy
is high again. Whether a tired agent half-way home should keep going home or rest depends on the
state it is in, not only on the features: that is what the automaton's states are for.

The demonstrator drives a :class:`~hitab.training.session.TrainingSession` through
:func:`~hitab.training.teacher.run_teacher`, so examples are recorded exactly as for a human: only
when it changes the agent's state, plus the default "keep doing this" example unless the new state
is one-shot, and an explicit "keep doing this" now and then.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from rich.console import Console

from hitab.domains.testbed.world import Testbed
from hitab.learn.render import describe
from hitab.model.automaton import Automaton, Catalog, Example, State, StateKind
from hitab.model.document import dumps, to_document
from hitab.model.refs import Ref
from hitab.runtime import VectorisedRuntime
from hitab.training.session import TrainingSession
from hitab.training.teacher import FunctionTeacher, run_teacher

FEATURES = ("energy", "near(beacon)", "near(home)", "distance-to(home)")


def draft() -> Automaton:
    """The automaton's structure, chosen by the demonstrator; the transitions are learned."""
    return Automaton(
        "seek-and-rest",
        (
            State("start", StateKind.START),
            State("seek", StateKind.BEHAVIOR, Ref("goto", ("beacon",))),
            State("jump", StateKind.BEHAVIOR, Ref("jump")),
            State("home", StateKind.BEHAVIOR, Ref("goto", ("home",))),
            State("rest", StateKind.BEHAVIOR, Ref("rest")),
        ),
        tuple(Ref.parse(f) for f in FEATURES),
    )


def teacher(state: str, f: Mapping[str, float]) -> str:
    """The scripted demonstrator: which state it would choose now.

    Seek the beacon; jump when near it; then go home and rest until energy is back.
    """
    if state == "rest":
        return "seek" if f["energy"] > 0.9 else "rest"
    if state in ("home", "jump"):
        return "rest" if f["near(home)"] else "home"
    if state == "seek" and f["near(beacon)"]:
        return "jump"
    return "seek"


KEEP_EVERY = 15
"""The demonstrator adds an explicit "keep doing this" example every this many steps in a state, so
the agent learns, e.g., to rest until energy is high, not until the midpoint of two examples."""


def demonstrate(steps: int, seed: int) -> list[Example]:
    """Drive one agent with :func:`teacher` in a training session; return the examples recorded.

    The session records examples exactly as for a human demonstrator: on every change of state
    (plus the default example unless the new state is one-shot) and on explicit "keep doing this".
    """
    session = TrainingSession(Testbed(1, seed), draft())
    run_teacher(session, FunctionTeacher(teacher, keep_every=KEEP_EVERY), steps)
    return list(session.automaton.examples)


def run_demo(
    *, agents: int, steps: int, seed: int, save: Path | None, console: Console
) -> dict[str, float]:
    """Demonstrate, learn, run a team of ``agents`` for ``steps`` and report what happened."""
    examples = demonstrate(600, seed)
    automaton = draft().replace(examples=tuple(examples))
    vocab = Testbed.VOCABULARY
    catalog = Catalog(vocab, [automaton])
    console.print(
        f"demonstration: {len(examples)} examples recorded on state changes", markup=False
    )
    console.print(describe(automaton, catalog), markup=False)
    world = Testbed(agents, seed + 1)
    rt = VectorisedRuntime(world, automaton, catalog)
    counts = np.zeros(len(automaton.states), dtype=np.int64)
    t0 = time.perf_counter()
    for _ in range(steps):
        rec = rt.step()
        counts += np.bincount(rec.stacks[:, 0], minlength=len(counts))
    dt = time.perf_counter() - t0
    share = {
        s.name: float(c) / (steps * agents) for s, c in zip(automaton.states, counts, strict=True)
    }
    console.print(
        f"ran {agents} agents for {steps} steps in {dt:.2f} s "
        f"({agents * steps / dt:,.0f} agent-steps/s)",
        markup=False,
    )
    console.print(
        "time share per state: " + json.dumps({k: round(v, 3) for k, v in share.items()}),
        markup=False,
    )
    console.print(f"jumps per agent: {world.jumps.mean():.2f}", markup=False)
    if save is not None:
        save.write_text(dumps(to_document(automaton, catalog, Testbed.name)))
        console.print(f"saved to {save}", markup=False)
    return share
