"""The headless demo: a scripted demonstrator teaches one agent, the team runs what it learned.

The behavior taught on the testbed world is stateful: *seek* the beacon while energy lasts,
*jump* (one-shot) when near the beacon, go *home* when energy runs low and *rest* there until energy
is high again. Whether a tired agent half-way home should keep going home or rest depends on the
state it is in, not only on the features: that is what the automaton's states are for.

The demonstrator records examples exactly as a human would: only when it changes the agent's
state, plus the default "keep doing this" example unless the new state is one-shot.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from rich.console import Console

from hitab.model.automaton import Automaton, Catalog, Example, State, StateKind
from hitab.model.document import dumps, to_document
from hitab.model.refs import Ref
from hitab.render import describe
from hitab.runtime import VectorisedRuntime
from hitab.worlds.testbed import Testbed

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


def teacher(state: str, f: dict[str, float]) -> str:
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
    """Drive one agent with :func:`teacher` and record examples on every change of state."""
    a = draft()
    world = Testbed(1, seed)
    vocab = world.vocabulary()
    idx = np.array([0])
    all_features = [
        Ref(s.name, (t,) * len(s.params))
        for s in vocab.features.values()
        for t in (sorted(vocab.targets) if s.params else [""])
    ]
    examples: list[Example] = []
    state = "start"
    since = 0
    for _ in range(steps):
        world.begin_step()
        values = {str(r): float(world.feature(r, idx)[0]) for r in all_features}
        new = teacher(state, values)
        since = since + 1 if new == state else 0
        if new != state:
            examples.append(Example(state, new, values))
            st = a.state(new)
            if st.run is None or not vocab.behaviors[st.run.name].one_shot:
                examples.append(Example(new, new, values))
        elif new != "start" and since % KEEP_EVERY == 0:
            examples.append(Example(new, new, values))
        st = a.state(new)
        if st.run is not None:
            b = vocab.behaviors[st.run.name]
            if new != state:
                b.start(world, idx, st.run.args)
            if not (b.one_shot and new == state):
                b.step(world, idx, st.run.args)
        state = new
        world.advance()
    return examples


def run_demo(
    *, agents: int, steps: int, seed: int, save: Path | None, console: Console
) -> dict[str, float]:
    """Demonstrate, learn, run a team of ``agents`` for ``steps`` and report what happened."""
    examples = demonstrate(600, seed)
    automaton = draft().replace(examples=tuple(examples))
    vocab = Testbed.vocabulary()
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
