"""Training the box-foraging behaviors with scripted teachers.

:func:`train_behaviors` produces every trained automaton of the foraging experiments, bottom-up
(dissertation section 7.4): the agents' ``wander``, ``goto(X)``, ``return-with-box``, ``join(X)``
and ``forage`` with :class:`~hitab.training.session.TrainingSession` and the scripts of
:mod:`hitab.domains.foraging.teachers` as teachers; then ``control-forage-1`` on one level-1
controller over five agents, and ``control-forage-2`` on one level-2 controller over 25, both
with :class:`~hitab.teams.session.TeamSession`, the same session on a team's top level. Each
behavior is first demonstrated (training mode) and then corrected (testing mode: the teacher
overrules the learned automaton where it disagrees). Everything is drawn from the seed, so the
same seed trains the same automata.

Training scenes are small fields with a few boxes. The agents' scenes use boxes that one agent
can pull (need 1): with a single trainee and no teammates, that is the only way to demonstrate
pulling a box home. The hand-coded team (:func:`~hitab.domains.foraging.teams.hand_coded_behaviors`)
runs the same scripts' rules directly.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from hitab.domains.foraging.design import Design
from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    ARRIVE,
    controller_scripts,
    controller_spec,
)
from hitab.domains.foraging.teams import AGENT_ORDER, ForagingBehaviors
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog
from hitab.model.world import SUPERIOR_TARGET
from hitab.runtime.policies import Script
from hitab.teams.hierarchy import Hierarchy
from hitab.teams.session import TeamSession, team_library
from hitab.training.library import Library, SampleCounts
from hitab.training.session import TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import ScriptTeacher, View, coach, run_teacher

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
    team: Hierarchy,
    scene: Callable[[int], Foraging],
    script: Script,
    seed: int,
    *,
    demonstrations: int,
    corrections: int,
    steps: int,
) -> Automaton:
    """Train the top level of ``team`` with ``script`` as the teacher, one episode per scene.

    Episode 0 runs on ``team``'s world, episode ``k`` on ``scene(k)``; the first
    ``demonstrations`` episodes are in training mode, the rest in testing mode with corrections.
    """
    rng = np.random.default_rng(seed)
    session = TeamSession(team, script.draft, library=team_library(Database(":memory:"), team))
    teacher = ScriptTeacher(script, seed=seed)
    in_return = [0]

    def take_a_box_away(s: TrainingSession) -> None:
        # Now and then the demonstrator moves a box that agents hold (as another team might
        # deliver it first), so that the teacher shows what to do when a box is lost: most
        # often just as the group starts to return with it, when nobody can see it any more.
        world = s.base_world
        in_return[0] = in_return[0] + 1 if s.state == "return" else 0
        chance = 0.25 if in_return[0] == 2 else 1 / 1500
        if s.state == "gather" and s.features()["everyone-is-done"]:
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
            session.reset_world(scene(episode))
        mode = run_teacher if episode < demonstrations else coach
        mode(session, teacher, steps, scene=take_a_box_away)
    return session.automaton


def train_controllers(
    agents: Sequence[Automaton], seed: int = 0, effort: float = 1.0, design: Design | None = None
) -> tuple[Automaton, Automaton]:
    """Train ``control-forage-1`` (one controller, 5 agents) then ``control-forage-2`` (25).

    ``effort`` scales the episodes' length (see :func:`train_agents`); ``design`` is the
    controllers' (:class:`~hitab.domains.foraging.design.Design`, default the text's reading).

    Returns:
        the level-1 and the level-2 automaton.
    """
    catalog = Catalog(Foraging.VOCABULARY, agents)
    spec = controller_spec(design)
    l1_script, l2_script = controller_scripts(2, design)

    def one_level(episode: int) -> Foraging:
        return Foraging(5, seed * 1000 + 10 + episode, size=(70.0, 70.0), boxes=(5, 5))

    level1 = _train_controller(
        Hierarchy(one_level(0), catalog, branching=(5,), specs=[spec]),
        one_level,
        l1_script,
        seed * 1000 + 7,
        demonstrations=2,
        corrections=3,
        steps=int(3000 * effort),
    )

    def two_levels(episode: int) -> Foraging:
        return Foraging(25, seed * 1000 + 40 + episode, size=(90.0, 90.0), boxes=(25, 5, 5))

    team = Hierarchy(
        two_levels(0),
        catalog,
        branching=(5, 5),
        controller_libraries=[[level1], []],
        specs=[spec, spec],
    )
    upper = _train_controller(
        team,
        two_levels,
        l2_script,
        seed * 1000 + 8,
        demonstrations=2,
        corrections=2,
        steps=int(4000 * effort),
    )
    return level1, upper


def train_behaviors(
    seed: int = 0, effort: float = 1.0, design: Design | None = None
) -> ForagingBehaviors:
    """Every trained automaton of the foraging experiments, with its sample counts.

    ``effort`` scales the long training episodes (see :func:`train_agents`); ``design`` is the
    controllers' design (the agents' automata do not depend on it).
    """
    d = design or Design()
    agents = train_agents(seed, effort)
    level1, upper = train_controllers(agents, seed, effort, d)
    counts = {a.name: SampleCounts.of(a) for a in (*agents, level1, upper)}
    return ForagingBehaviors(agents, level1, upper, counts, False, d)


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
    "sample_counts_table",
    "train_agents",
    "train_behaviors",
    "train_controllers",
]
