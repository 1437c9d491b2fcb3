"""Training the box-foraging behaviors with scripted teachers.

:data:`CURRICULUM` produces every trained automaton of the foraging experiments, bottom-up
(dissertation section 7.4), one :class:`~hitab.training.curriculum.Lesson` each: the agents'
``wander``, ``goto(X)``, ``return-with-box``, ``join(X)`` and ``forage`` with
:class:`~hitab.training.session.TrainingSession` and the scripts of
:mod:`hitab.domains.foraging.teachers` as teachers; then ``control-forage-1`` on one level-1
controller over five agents, and ``control-forage-2`` on one level-2 controller over 25, both
with :class:`~hitab.teams.session.TeamSession`, the same session on a team's top level. Each
behavior is first demonstrated (training mode) and then corrected (testing mode: the teacher
overrules the learned automaton where it disagrees). Everything is drawn from the seed, so the
same seed trains the same automata; :func:`train_behaviors` teaches it into a private library
and returns what the experiments run.

Training scenes are small fields with a few boxes. The agents' scenes use boxes that one agent
can pull (need 1): with a single trainee and no teammates, that is the only way to demonstrate
pulling a box home. The hand-coded team (:func:`~hitab.domains.foraging.teams.hand_coded_behaviors`)
runs the same scripts' rules directly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from hitab.domains.foraging.design import Design
from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    ARRIVE,
    control_forage_name,
    controller_scripts,
    controller_spec,
)
from hitab.domains.foraging.teams import AGENT_ORDER, ForagingBehaviors
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog
from hitab.model.world import SUPERIOR_TARGET, World
from hitab.runtime.policies import Script
from hitab.teams.hierarchy import Hierarchy, controller_vocabulary
from hitab.teams.session import TeamSession, team_library
from hitab.training.curriculum import (
    SEED_STRIDE,
    Curriculum,
    Episode,
    Lesson,
    Option,
    SessionFn,
    Setup,
    Taught,
    agent_session,
)
from hitab.training.library import Library, SampleCounts
from hitab.training.session import TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import ScriptTeacher, Teacher, View

# -- the agents' lessons -----------------------------------------------------------------------


def _episodes(full: int, effort: float, least: int) -> int:
    """Episodes of a short-episode lesson at ``effort`` (``full`` at 1, never below ``least``)."""
    return max(least, round(full * effort))


def _field(world: World) -> Foraging:
    if not isinstance(world, Foraging):
        raise HitabError(f"the foraging curriculum needs a foraging world, got {world.name!r}")
    return world


def _small_field(boxes: tuple[int, ...]) -> Callable[[Setup], World]:
    """A 60 x 60 field with ``boxes`` (each box's need) for one trainee, from the lesson's seed."""
    return lambda s: Foraging(1, s.lesson_seed, size=(60.0, 60.0), boxes=boxes)


def _random_heading(world: Foraging, rng: np.random.Generator) -> None:
    world.heading[0] = rng.uniform(0.0, 2 * np.pi)


def _after_flag(v: View, ep: Episode) -> bool:
    """The trainee is back in ``start`` after the episode began: a flag was raised."""
    return v.state == "start" and v.t > ep.start


class _WanderTeacher(ScriptTeacher):
    """The random walk's demonstrator: "keep doing this" at every step the walk stays.

    Each entry into a turn records, besides the change, the default example "keep turning";
    with one exit per turn that would make every learned turn last two steps on average (six
    times the heading noise of the one-step turns shown). So the demonstrator deletes that
    default example whenever it starts a turn, as a trainer who saw the agent wiggle would.
    """

    def keep_doing(self, view: View) -> bool:
        return view.state != "start"

    def keeps_default(self, view: View, state: str) -> bool:
        return state == "forward"


def _place_goto(ep: Episode) -> None:
    world = _field(ep.world)
    world.place("agent", 0, *ep.rng.uniform(5.0, 55.0, size=2))
    _random_heading(world, ep.rng)


def _drag_target(ep: Episode) -> None:
    # The demonstrator drags the target elsewhere now and then, mid-way as well.
    _field(ep.world).superior_target[0] = ep.rng.uniform(5.0, 55.0, size=2)


def _arrived(v: View, ep: Episode) -> bool:
    return v.state == "start" and v.features["distance-to(X)"] < ARRIVE


def _place_return(ep: Episode) -> None:
    world, rng = _field(ep.world), ep.rng
    while True:
        box = rng.uniform(8.0, 52.0, size=2)
        if np.hypot(*(box - world.deposit)) > 15.0:
            break
    world.place("box", 0, *box)
    # A second box: next to the deposit every other episode (so that a delivered box is not
    # told apart from a held one by whether a box is in sight), else in a corner.
    angle = rng.uniform(0, 2 * np.pi)
    near = world.deposit + (world.box_r[1] + 7.0) * np.array([np.cos(angle), np.sin(angle)])
    world.place("box", 1, *(near if ep.index % 2 == 0 else np.array([2.0, 2.0])))
    angle = rng.uniform(0, 2 * np.pi)
    # Now and then the demonstrator starts it with no box in sight.
    gap = 22.0 if ep.index % 5 == 4 else world.box_r[0] + rng.uniform(1.0, 9.0)
    world.place("agent", 0, *(box + gap * np.array([np.cos(angle), np.sin(angle)])))
    _random_heading(world, rng)


def _place_join(ep: Episode) -> None:
    world, rng = _field(ep.world), ep.rng
    box = rng.uniform(10.0, 50.0, size=2)
    world.place("box", 0, *box)
    angle = rng.uniform(0, 2 * np.pi)
    rim = np.array([np.cos(angle), np.sin(angle)]) * world.box_r[0]
    world.place("agent", 0, *(box + 1.5 * rim))
    kind = ep.index % 3
    if kind < 2:  # the demonstrator hands the trainee the box
        Foraging.VOCABULARY.behaviors["grab-box"].step(world, np.array([0]), ())
    if kind == 0:  # X is at the same box (another holder's place on the rim)
        world.superior_target[0] = box - rim
    else:  # X is well away from the box
        while True:
            far = rng.uniform(5.0, 55.0, size=2)
            if np.hypot(*(far - box)) > 25.0:
                break
        world.superior_target[0] = far
    _random_heading(world, rng)


def _agent_lessons(effort: float) -> tuple[Lesson, ...]:
    wander, goto, ret, join, forage = AGENT_SCRIPTS
    to_x = {"X": SUPERIOR_TARGET}

    def script_teacher(script: Script) -> Callable[[int], Teacher]:
        return lambda seed: ScriptTeacher(script, seed=seed)

    return (
        Lesson(
            "wander",
            lambda: wander.draft,
            agent_session(_small_field((1,))),
            lambda seed: _WanderTeacher(wander, seed=seed),
            summary="the random walk, shown step by step",
            steps=300,
            restart=False,
        ),
        Lesson(
            "goto",
            lambda: goto.draft,
            agent_session(_small_field((1,)), bindings=to_x),
            script_teacher(goto),
            summary="servo to X (the target dragged elsewhere three times an episode)",
            episodes=_episodes(8, effort, 4),
            steps=lambda ep: int(ep.rng.integers(60, 400)),
            demonstrations=2,
            runs=3,
            place=_place_goto,
            before_run=_drag_target,
            over=_arrived,
        ),
        Lesson(
            "return-with-box",
            lambda: ret.draft,
            agent_session(_small_field((1, 1))),
            script_teacher(ret),
            summary="fetch a box in sight and pull it home",
            episodes=_episodes(10, effort, 5),
            steps=1500,
            demonstrations=3,
            place=_place_return,
            over=_after_flag,
        ),
        Lesson(
            "join",
            lambda: join.draft,
            agent_session(_small_field((1,)), bindings=to_x),
            script_teacher(join),
            summary="let go of a box held away from X, then go to X",
            episodes=_episodes(9, effort, 6),
            steps=1200,
            demonstrations=3,
            place=_place_join,
            over=_after_flag,
        ),
        Lesson(
            "forage",
            lambda: forage.draft,
            agent_session(_small_field((1, 1, 1, 1))),
            script_teacher(forage),
            summary="wander, and return with every box seen",
            episodes=3,
            steps=int(3000 * effort),
            restart=False,
        ),
    )


# -- the controllers' lessons ----------------------------------------------------------------------


def _one_level(seed: int, episode: int) -> Foraging:
    return Foraging(5, SEED_STRIDE * seed + 10 + episode, size=(70.0, 70.0), boxes=(5, 5))


def _two_levels(seed: int, episode: int) -> Foraging:
    return Foraging(25, SEED_STRIDE * seed + 40 + episode, size=(90.0, 90.0), boxes=(25, 5, 5))


def _agents(setup: Setup) -> Catalog:
    """The agents' library as saved (trimmed) by the agents' lessons."""
    return Catalog(Foraging.VOCABULARY, [setup.library.get(name) for name in AGENT_ORDER])


def _take_a_box_away(ep: Episode) -> None:
    """Now and then the demonstrator moves a box that agents hold (as another team might
    deliver it first), so that the teacher shows what to do when a box is lost: most often
    just as the group starts to return with it, when nobody can see it any more."""
    s, rng, notes = ep.session, ep.rng, ep.notes
    world = s.base_world
    notes["in_return"] = notes.get("in_return", 0) + 1 if s.state == "return" else 0
    chance = 0.25 if notes["in_return"] == 2 else 1 / 1500
    if s.state == "gather" and s.features()["everyone-is-done"]:
        chance = 0.5  # the group has gathered, and the box is gone
    if not isinstance(world, Foraging) or rng.random() >= chance:
        return
    held = np.unique(world.attached[world.attached >= 0])
    if held.size:
        b = int(rng.choice(held))
        r = float(world.box_r[b])
        world.place("box", b, *(rng.uniform(0.0, 1.0, size=2) * (world.size - 2 * r) + r))


def _new_field(fields: Callable[[int, int], Foraging]) -> Callable[[Episode], None]:
    """Episode ``k >= 1`` on a fresh field (episode 0 on the one the team was built on)."""

    def place(ep: Episode) -> None:
        if ep.index:
            ep.session.reset_world(fields(ep.seed, ep.index))

    return place


def _controller_lessons(effort: float, design: Design) -> tuple[Lesson, ...]:
    spec = controller_spec(design)
    l1_script, l2_script = controller_scripts(2, design)
    level1 = control_forage_name(1)

    def level1_session(setup: Setup, draft: Automaton) -> TrainingSession:
        team = Hierarchy(_one_level(setup.seed, 0), _agents(setup), branching=(5,), specs=[spec])
        return TeamSession(team, draft, library=team_library(setup.library.db, team))

    def level2_session(setup: Setup, draft: Automaton) -> TrainingSession:
        agents = _agents(setup)
        own = controller_vocabulary(agents, spec, has_superior=False)
        below = Library(setup.library.db, f"{Foraging.name}:L1", vocabulary=own)
        team = Hierarchy(
            _two_levels(setup.seed, 0),
            agents,
            branching=(5, 5),
            controller_libraries=[[setup.automaton(level1, below)], []],
            specs=[spec, spec],
        )
        return TeamSession(team, draft, library=team_library(setup.library.db, team))

    def lesson(
        script: Script, session: SessionFn, fields: Callable[[int, int], Foraging], **kw: Any
    ) -> Lesson:
        """A controller's lesson: two demonstrations, then corrections, each episode after the
        first on a fresh field, the teacher taking a held box away now and then."""
        return Lesson(
            script.name,
            lambda: script.draft,
            session,
            lambda seed: ScriptTeacher(script, seed=seed),
            demonstrations=2,
            place=_new_field(fields),
            restart=False,
            scene=_take_a_box_away,
            **kw,
        )

    return (
        lesson(
            l1_script,
            level1_session,
            _one_level,
            summary="one level-1 controller over five agents",
            episodes=5,
            steps=int(3000 * effort),
            seed=7,
        ),
        lesson(
            l2_script,
            level2_session,
            _two_levels,
            summary="one level-2 controller over five level-1 controllers (25 agents)",
            episodes=4,
            steps=int(4000 * effort),
            seed=8,
        ),
    )


def lessons(design: Design | None = None, effort: float = 1.0) -> tuple[Lesson, ...]:
    """The foraging lessons: the agents' (:data:`AGENT_ORDER`), then the controllers'.

    Args:
        design: the controllers' design (the agents' lessons do not depend on it).
        effort: scales the training (1: the experiments' training; less is faster and gives
            fewer examples, e.g. for tests): the length of the long episodes and the number of
            the short ones.
    """
    return (*_agent_lessons(effort), *_controller_lessons(effort, design or Design()))


def _effort(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 < value <= 10:
        raise HitabError(f"--effort must be a number in (0, 10], got {text!r}")
    return value


def behaviors(
    library: Library, taught: Mapping[str, Taught], options: Mapping[str, Any]
) -> ForagingBehaviors:
    """The trained behaviors, as the foraging experiments read them: the agents' automata as
    the library holds them (trimmed), the controllers' as trained.

    Raises:
        HitabError: a lesson was not taught in this run.
    """
    names = [*AGENT_ORDER, control_forage_name(1), control_forage_name(2)]
    missing = [n for n in names if n not in taught]
    if missing:
        raise HitabError(f"the foraging behaviors need every lesson; not taught: {missing}")
    agents = tuple(library.get(name) for name in AGENT_ORDER)
    level1, upper = taught[names[-2]].automaton, taught[names[-1]].automaton
    counts = {a.name: SampleCounts.of(a) for a in (*agents, level1, upper)}
    return ForagingBehaviors(agents, level1, upper, counts, False, options["design"])


CURRICULUM = Curriculum(
    Foraging.name,
    lessons,
    options=(
        Option(
            "design",
            "the controllers' design, e.g. gather=join,help=lacking (docs/foraging.md)",
            Design(),
            Design.parse,
        ),
        Option(
            "effort", "scales the training: 1 as in the experiments, less is faster", 1.0, _effort
        ),
    ),
    summary="the agents' five behaviors, then the level-1 and level-2 controllers (section 7.4)",
    export=lambda library, taught, options: behaviors(library, taught, options).to_dict(),
)
"""The foraging curriculum (``hitab train foraging``)."""


def train_behaviors(
    seed: int = 0, effort: float = 1.0, design: Design | None = None
) -> ForagingBehaviors:
    """Every trained automaton of the foraging experiments, with its sample counts: the
    curriculum taught into a fresh in-memory library.

    ``effort`` scales the long training episodes (see :func:`lessons`); ``design`` is the
    controllers' design (the agents' automata do not depend on it).
    """
    options = CURRICULUM.values(design=design or Design(), effort=effort)
    library = Library(Database(":memory:"), Foraging)
    taught = CURRICULUM.run(library, seed, options=options)
    return behaviors(library, taught, options)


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
    "CURRICULUM",
    "behaviors",
    "lessons",
    "sample_counts_table",
    "train_behaviors",
]
