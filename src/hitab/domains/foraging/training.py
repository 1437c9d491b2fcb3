"""Training the box-foraging behaviors with scripted teachers, and building the hierarchies.

:func:`train_behaviors` produces every trained automaton of the foraging experiments, bottom-up
(dissertation section 7.4): the agents' ``wander``, ``goto(X)``, ``return-with-box``, ``join(X)``
and ``forage`` with :class:`~hitab.training.session.TrainingSession` and the scripts of
:mod:`hitab.domains.foraging.teachers` as teachers; then ``control-forage-1`` on one level-1
controller over five agents, and ``control-forage-2`` on one level-2 controller over 25, both with
:class:`~hitab.teams.coaching.ControllerSession`. Each behavior is first demonstrated (training
mode) and then corrected (testing mode: the teacher overrules the learned automaton where it
disagrees). Everything is drawn from the seed, so the same seed trains the same automata.

Training scenes are small fields with a few boxes. The agents' scenes use boxes that one agent
can pull (need 1): with a single trainee and no teammates, that is the only way to demonstrate
pulling a box home. :func:`hand_coded_behaviors` gives the same automata without examples; their
transitions are the scripts' rules, installed when a hierarchy is built.

:func:`build_hierarchy` arranges a world's agents under any number of controller levels
(``parse_structure("5x5x5x5")``); levels 2 and up all run the one trained ``control-forage-2``,
renamed per level (:func:`~hitab.domains.foraging.teachers.for_level`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    ARRIVE,
    control_forage_name,
    controller_scripts,
    controller_spec,
    for_level,
)
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog, State, StateKind
from hitab.model.document import automaton_from_dict, automaton_to_dict
from hitab.model.world import SUPERIOR_TARGET
from hitab.runtime.base import Runtime
from hitab.runtime.policies import Script, install_hand_coded
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.teams.coaching import ControllerSession, correct, demonstrate
from hitab.teams.hierarchy import Hierarchy
from hitab.training.library import Library, SampleCounts
from hitab.training.session import TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import ScriptTeacher, View, coach, run_teacher

AGENT_ORDER = ("wander", "goto", "return-with-box", "join", "forage")
"""The agents' automata in training (and dependency) order."""


@dataclass(frozen=True)
class ForagingBehaviors:
    """The automata of a foraging team: trained, or hand-coded (drafts plus scripts).

    Attributes:
        agents: the agents' library, dependencies first (:data:`AGENT_ORDER`).
        level1: ``control-forage-1``.
        upper: ``control-forage-2``, the automaton of every level >= 2 (renamed per level).
        counts: sample counts of each trained automaton by name (empty when hand-coded).
        hand_coded: True when the transitions are the scripts' rules, not learned.
    """

    agents: tuple[Automaton, ...]
    level1: Automaton
    upper: Automaton
    counts: Mapping[str, SampleCounts] = field(default_factory=dict)
    hand_coded: bool = False

    @property
    def label(self) -> str:
        """``"trained"`` or ``"hand-coded"``."""
        return "hand-coded" if self.hand_coded else "trained"

    def agent_catalog(self) -> Catalog:
        """The agents' vocabulary and library."""
        return Catalog(Foraging.VOCABULARY, self.agents)

    def controller_libraries(self, levels: int) -> list[list[Automaton]]:
        """Each controller level's library, level 1 first."""
        libs = [[self.level1]]
        libs += [[for_level(self.upper, k)] for k in range(2, levels + 1)]
        return libs[:levels]

    def scripts(self, levels: int) -> tuple[Script, ...]:
        """The scripts whose rules replace the transitions when hand-coded."""
        return (*AGENT_SCRIPTS, *controller_scripts(levels))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (the automata as ``hitab.automaton/1`` objects, with their examples)."""
        return {
            "hand_coded": self.hand_coded,
            "agents": [automaton_to_dict(a) for a in self.agents],
            "level1": automaton_to_dict(self.level1),
            "upper": automaton_to_dict(self.upper),
            "counts": {k: [c.total, c.provided] for k, c in self.counts.items()},
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ForagingBehaviors:
        """Inverse of :meth:`to_dict`."""
        agents = [automaton_from_dict(a) for a in d["agents"]]
        known = {a.name for a in agents}
        # The object form names what a state runs; whether that is an automaton is resolved
        # against the library (as hitab.model.document.parse does). Controller states run
        # wrappers, which are basic behaviors.
        agents = [
            a.replace(
                states=tuple(
                    State(s.name, StateKind.AUTOMATON, s.run)
                    if s.run is not None and s.run.name in known
                    else s
                    for s in a.states
                )
            )
            for a in agents
        ]
        return cls(
            tuple(agents),
            automaton_from_dict(d["level1"]),
            automaton_from_dict(d["upper"]),
            {k: SampleCounts(int(v[0]), int(v[1])) for k, v in d["counts"].items()},
            bool(d["hand_coded"]),
        )


def hand_coded_behaviors() -> ForagingBehaviors:
    """The hand-coded team: the scripts' drafts, run by the scripts' rules."""
    from hitab.domains.foraging.teachers import control_forage_1_draft, control_forage_upper_draft

    return ForagingBehaviors(
        tuple(s.draft for s in AGENT_SCRIPTS),
        control_forage_1_draft(),
        control_forage_upper_draft(2),
        {},
        True,
    )


def build_hierarchy(
    world: Foraging,
    behaviors: ForagingBehaviors,
    branching: Sequence[int] = (),
    *,
    runtime: type[Runtime] = VectorisedRuntime,
) -> Hierarchy:
    """The world's agents under ``len(branching)`` controller levels running ``behaviors``.

    With no levels every agent runs ``forage`` on its own; otherwise the top level runs
    ``control-forage-N`` and every level below is commanded from above.
    """
    levels = len(branching)
    h = Hierarchy(
        world,
        behaviors.agent_catalog(),
        agent_root="forage",
        branching=tuple(branching),
        top=control_forage_name(levels) if levels else None,
        controller_libraries=behaviors.controller_libraries(levels),
        specs=[controller_spec()] * levels,
        runtime=runtime,
    )
    if behaviors.hand_coded:
        install_hand_coded(h.runtimes, behaviors.scripts(levels))
    return h


# -- training the agents ----------------------------------------------------------------------


def _episodes(full: int, effort: float, least: int) -> int:
    """Episodes of a short-episode trainer at ``effort`` (``full`` at 1, never below ``least``)."""
    return max(least, round(full * effort))


def _random_heading(world: Foraging, rng: np.random.Generator) -> None:
    world.heading[0] = rng.uniform(0.0, 2 * np.pi)


def _after_flag(t0: list[int]) -> Callable[[View], bool]:
    """Stop an episode once the trainee is back in ``start`` (a flag was raised)."""
    return lambda v: v.state == "start" and v.t > t0[0]


def _train_wander(lib: Library, script: Script, seed: int, effort: float = 1.0) -> None:
    """Demonstrate the random walk, saying "keep doing this" at every step the walk stays.

    Each entry into a turn records, besides the change, the default example "keep turning";
    with one exit per turn that would make every learned turn last two steps on average (six
    times the heading noise of the one-step turns shown). So the demonstrator deletes that
    default example whenever it starts a turn, as a trainer who saw the agent wiggle would.
    """
    session = TrainingSession(
        Foraging(1, seed, size=(60.0, 60.0), boxes=(1,)), script.draft, library=lib
    )
    rng = np.random.default_rng(seed)
    for _ in range(300):
        state = session.state
        want = script.choose(state, session.features(), rng)
        if want != state:
            ids = session.select(want)
            if want != "forward" and len(ids) == 2:
                session.delete(ids[1])
        elif state != "start":
            session.keep_doing()
        session.step()
    session.save()


def _train_goto(lib: Library, script: Script, seed: int, effort: float = 1.0) -> None:
    world = Foraging(1, seed, size=(60.0, 60.0), boxes=(1,))
    rng = np.random.default_rng(seed)
    session = TrainingSession(world, script.draft, library=lib, bindings={"X": SUPERIOR_TARGET})
    teacher = ScriptTeacher(script, seed=seed)

    def arrived(v: View) -> bool:
        return v.state == "start" and v.features["distance-to(X)"] < ARRIVE

    for episode in range(_episodes(8, effort, 4)):
        world.place("agent", 0, *rng.uniform(5.0, 55.0, size=2))
        _random_heading(world, rng)
        session.restart()
        mode = run_teacher if episode < 2 else coach
        for _ in range(3):
            # The demonstrator drags the target elsewhere now and then, mid-way as well.
            world.superior_target[0] = rng.uniform(5.0, 55.0, size=2)
            mode(session, teacher, int(rng.integers(60, 400)), stop=arrived)
    session.save()


def _train_return(lib: Library, script: Script, seed: int, effort: float = 1.0) -> None:
    world = Foraging(1, seed, size=(60.0, 60.0), boxes=(1, 1))
    rng = np.random.default_rng(seed)
    session = TrainingSession(world, script.draft, library=lib)
    teacher = ScriptTeacher(script, seed=seed)
    t0 = [0]
    for episode in range(_episodes(10, effort, 5)):
        while True:
            box = rng.uniform(8.0, 52.0, size=2)
            if np.hypot(*(box - world.deposit)) > 15.0:
                break
        world.place("box", 0, *box)
        # A second box: next to the deposit every other episode (so that a delivered box is
        # not told apart from a held one by whether a box is in sight), else in a corner.
        angle = rng.uniform(0, 2 * np.pi)
        near = world.deposit + (world.box_r[1] + 7.0) * np.array([np.cos(angle), np.sin(angle)])
        world.place("box", 1, *(near if episode % 2 == 0 else np.array([2.0, 2.0])))
        angle = rng.uniform(0, 2 * np.pi)
        # Now and then the demonstrator starts it with no box in sight.
        gap = 22.0 if episode % 5 == 4 else world.box_r[0] + rng.uniform(1.0, 9.0)
        world.place("agent", 0, *(box + gap * np.array([np.cos(angle), np.sin(angle)])))
        _random_heading(world, rng)
        session.restart()
        t0[0] = world.t
        mode = run_teacher if episode < 3 else coach
        mode(session, teacher, 1500, stop=_after_flag(t0))
    session.save()


def _train_join(lib: Library, script: Script, seed: int, effort: float = 1.0) -> None:
    world = Foraging(1, seed, size=(60.0, 60.0), boxes=(1,))
    rng = np.random.default_rng(seed)
    grab = Foraging.VOCABULARY.behaviors["grab-box"]
    session = TrainingSession(world, script.draft, library=lib, bindings={"X": SUPERIOR_TARGET})
    teacher = ScriptTeacher(script, seed=seed)
    t0 = [0]
    for episode in range(_episodes(9, effort, 6)):
        box = rng.uniform(10.0, 50.0, size=2)
        world.place("box", 0, *box)
        angle = rng.uniform(0, 2 * np.pi)
        rim = np.array([np.cos(angle), np.sin(angle)]) * world.box_r[0]
        world.place("agent", 0, *(box + 1.5 * rim))
        kind = episode % 3
        if kind < 2:  # the demonstrator hands the trainee the box
            grab.step(world, np.array([0]), ())
        if kind == 0:  # X is at the same box (another holder's place on the rim)
            world.superior_target[0] = box - rim
        else:  # X is well away from the box
            while True:
                far = rng.uniform(5.0, 55.0, size=2)
                if np.hypot(*(far - box)) > 25.0:
                    break
            world.superior_target[0] = far
        _random_heading(world, rng)
        session.restart()
        t0[0] = world.t
        mode = run_teacher if episode < 3 else coach
        mode(session, teacher, 1200, stop=_after_flag(t0))
    session.save()


def _train_forage(lib: Library, script: Script, seed: int, effort: float = 1.0) -> None:
    world = Foraging(1, seed, size=(60.0, 60.0), boxes=(1, 1, 1, 1))
    session = TrainingSession(world, script.draft, library=lib)
    teacher = ScriptTeacher(script, seed=seed)
    steps = int(3000 * effort)
    run_teacher(session, teacher, steps)
    for _ in range(2):
        coach(session, teacher, steps)
    session.save()


_AGENT_TRAINERS: dict[str, Callable[[Library, Script, int, float], None]] = {
    "wander": _train_wander,
    "goto": _train_goto,
    "return-with-box": _train_return,
    "join": _train_join,
    "forage": _train_forage,
}


def train_agents(seed: int = 0, effort: float = 1.0) -> tuple[Automaton, ...]:
    """Train the agents' automata in :data:`AGENT_ORDER`; return them, dependencies first.

    Args:
        seed: seed of the scenes and of the teachers.
        effort: scales the training (1: the experiments' training; less is faster and gives
            fewer examples, e.g. for tests): the length of the long episodes and the number of
            the short ones.
    """
    lib = Library(Database(":memory:"), Foraging)
    scripts = {s.name: s for s in AGENT_SCRIPTS}
    for k, name in enumerate(AGENT_ORDER):
        _AGENT_TRAINERS[name](lib, scripts[name], seed * 1000 + k, effort)
    return tuple(lib.get(name) for name in AGENT_ORDER)


# -- training the controllers -----------------------------------------------------------------


def _train_controller(
    build: Callable[[Automaton, int], Hierarchy],
    script: Script,
    seed: int,
    *,
    demonstrations: int,
    corrections: int,
    steps: int,
) -> Automaton:
    rng = np.random.default_rng(seed)
    session = ControllerSession(build, draft=script.draft)

    in_return = [0]

    def take_a_box_away(s: ControllerSession) -> None:
        # Now and then the demonstrator moves a box that agents hold (as another team might
        # deliver it first), so that the teacher shows what to do when a box is lost: most
        # often just as the group starts to return with it, when nobody can see it any more.
        world = s.hierarchy.world
        in_return[0] = in_return[0] + 1 if s.state == "return" else 0
        chance = 0.25 if in_return[0] == 2 else 1 / 1500
        if s.state == "join" and s.features()["everyone-is-done"]:
            chance = 0.5  # the group has gathered, and the box is gone
        if not isinstance(world, Foraging) or rng.random() >= chance:
            return
        held = np.unique(world.attached[world.attached >= 0])
        if held.size:
            b = int(rng.choice(held))
            r = float(world.box_r[b])
            world.place("box", b, *(rng.uniform(0.0, 1.0, size=2) * (world.size - 2 * r) + r))

    for episode in range(demonstrations + corrections):
        if episode:
            session.restart(episode)
        if episode < demonstrations:
            demonstrate(session, script, steps, rng, scene=take_a_box_away)
        else:
            correct(session, script, steps, rng, scene=take_a_box_away)
    return session.automaton


def train_controllers(
    agents: Sequence[Automaton], seed: int = 0, effort: float = 1.0
) -> tuple[Automaton, Automaton]:
    """Train ``control-forage-1`` (one controller, 5 agents) then ``control-forage-2`` (25).

    ``effort`` scales the episodes' length (see :func:`train_agents`).

    Returns:
        the level-1 and the level-2 automaton.
    """
    catalog = Catalog(Foraging.VOCABULARY, agents)
    spec = controller_spec()
    l1_script, l2_script = controller_scripts(2)

    def one_level(a: Automaton, episode: int) -> Hierarchy:
        world = Foraging(5, seed * 1000 + 10 + episode, size=(70.0, 70.0), boxes=(5, 5))
        return Hierarchy(world, catalog, branching=(5,), top=a, specs=[spec])

    level1 = _train_controller(
        one_level,
        l1_script,
        seed * 1000 + 7,
        demonstrations=2,
        corrections=3,
        steps=int(3000 * effort),
    )

    def two_levels(a: Automaton, episode: int) -> Hierarchy:
        world = Foraging(25, seed * 1000 + 40 + episode, size=(90.0, 90.0), boxes=(25, 5, 5))
        return Hierarchy(
            world,
            catalog,
            branching=(5, 5),
            top=a,
            controller_libraries=[[level1], []],
            specs=[spec, spec],
        )

    upper = _train_controller(
        two_levels,
        l2_script,
        seed * 1000 + 8,
        demonstrations=2,
        corrections=2,
        steps=int(4000 * effort),
    )
    return level1, upper


def train_behaviors(seed: int = 0, effort: float = 1.0) -> ForagingBehaviors:
    """Every trained automaton of the foraging experiments, with its sample counts.

    ``effort`` scales the long training episodes (see :func:`train_agents`).
    """
    agents = train_agents(seed, effort)
    level1, upper = train_controllers(agents, seed, effort)
    counts = {a.name: SampleCounts.of(a) for a in (*agents, level1, upper)}
    return ForagingBehaviors(agents, level1, upper, counts, False)


def sample_counts_table(behaviors: ForagingBehaviors) -> list[tuple[str, int, int]]:
    """``(automaton, provided examples, all examples)`` rows in training order."""
    names = [*AGENT_ORDER, behaviors.level1.name, behaviors.upper.name]
    rows = []
    for name in names:
        c = behaviors.counts.get(name)
        if c is None:
            raise HitabError(f"no sample counts for {name!r}: were the behaviors trained?")
        rows.append((name, c.provided, c.total))
    return rows


__all__ = [
    "AGENT_ORDER",
    "ForagingBehaviors",
    "build_hierarchy",
    "hand_coded_behaviors",
    "sample_counts_table",
    "train_agents",
    "train_behaviors",
    "train_controllers",
]
