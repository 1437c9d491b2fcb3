"""Training keepaway's two decompositions with scripted demonstrators and behavior bootstrapping.

:data:`CURRICULUM` holds the lessons of both decompositions (chapter 6), one
:class:`~hitab.training.curriculum.Lesson` per automaton, bottom-up, each driven by its
demonstrator (:mod:`hitab.domains.keepaway.teachers`) through a
:class:`~hitab.training.session.TrainingSession` exactly as a human would drive it: the lower
automata on one keeper among two idle teammates (``Keepaway(1)``), demonstrated and then
corrected; the top level by behavior bootstrapping (the lesson's
:class:`~hitab.training.curriculum.Round`) on a field of three keepers, in the order of the
dissertation:

- decomposition A (line 1416): (0) ``control`` or ``get-open`` when started, among do-nothing
  teammates; (1) the ball-controlling keeper passes, then gets open, while the other two get
  open; (2) an open keeper goes to ``control`` when yelled at;
- decomposition B (line 1465): (0) ``get-open`` and ``get-ball`` among do-nothing teammates;
  (1) an open keeper waits for the ball when yelled at.

"An example is recorded only when the other agents are in a relevant state" (line 1383): each
round says what relevant means as the pairs of top-level states the trainee's two teammates may
be in (:class:`TeammatesIn`, :data:`RELEVANT`); while they are in another, the demonstrator
drives but nothing is recorded. The pairs, with the text:

- round 0 (both): ``(start, start)``, "in the context of do-nothing teammates" (line 1374);
- A, round 1: ``(get-open, get-open)``, "one agent to CONTROLBALL while the other two keepers
  performed GetOpen" (line 1416);
- A, round 2: ``(control, get-open)`` or ``(get-open, get-open)``: the passer still controls the
  ball (its pass is under way) or has let it go, the third keeper is open;
- B, round 1: ``(get-ball, get-open)`` or ``(get-open, get-open)``: the same for B's states.

Rounds after the first start in testing mode: the demonstrator watches the distributed behavior
and corrects only the transitions the round teaches (the round's ``teaches``), as line 1416
describes one new transition per round.

:func:`train` teaches one decomposition into a private library and returns what the experiment
measures. :func:`train_without_bootstrap` is the control: the same demonstrator shows the whole
top level to one keeper among idle teammates, no rounds, until it has recorded as many examples
as bootstrapping did. Everything is drawn from the seed, so the same seed trains the same automata.

**Choices** (the text does not say): decomposition A is trained with the takers at a quarter of
their speed (line 1420: slowed "to ease the collection of training examples"), decomposition B at
full speed (line 1469 says the second experiment addressed that weakness); the lower automata
are trained in scenes a demonstrator sets up by hand (ball and keeper placed, the ball rolled
now and then, the takers put far away or close), listed in each ``_scene_*`` function and
:data:`LOWER`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from hitab.domains.keepaway.teachers import DECOMPOSITIONS, Demonstrator, Part, Thresholds
from hitab.domains.keepaway.world import KEEPERS, Keepaway
from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.model.document import to_document
from hitab.model.world import World
from hitab.training.curriculum import (
    Curriculum,
    Episode,
    Hook,
    Lesson,
    Option,
    Over,
    Round,
    RoundLog,
    SessionFn,
    Setup,
    agent_session,
)
from hitab.training.library import Library, SampleCounts
from hitab.training.session import TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import View

TRAIN_SPEED = {"A": 0.25, "B": 1.0}
"""The takers' speed while each decomposition is trained (see the module docstring)."""
Document = dict[str, Any]


# -- who is doing what --------------------------------------------------------------------------


def teammate_states(session: TrainingSession) -> tuple[str, ...]:
    """The top-level states of the trainee's teammates, sorted (``start`` for a teammate that
    does not exist, a do-nothing keeper past ``n_agents``)."""
    world = session.world
    if not isinstance(world, Keepaway):
        raise HitabError(f"keepaway training needs a keepaway world, got {world.name!r}")
    mates = world.teammates(np.array([session.trainee]))[0]
    top = session.runtime.stacks()[:, 0]
    names = session.automaton.state_names
    return tuple(sorted(names[int(top[m])] if m >= 0 else "start" for m in mates))


@dataclass(frozen=True)
class TeammatesIn:
    """A recording condition: the trainee's two teammates are in one of ``allowed``.

    Attributes:
        allowed: pairs of top-level state names, each sorted.
    """

    allowed: frozenset[tuple[str, str]]

    @classmethod
    def of(cls, *pairs: tuple[str, str]) -> TeammatesIn:
        """The condition allowing ``pairs`` (in any order)."""
        return cls(frozenset(tuple(sorted(p)) for p in pairs))  # type: ignore[misc]

    def __call__(self, session: TrainingSession) -> bool:
        return teammate_states(session) in self.allowed

    def describe(self) -> str:
        """The pairs as text, e.g. ``(get-open, get-open)``."""
        return " or ".join(f"({a}, {b})" for a, b in sorted(self.allowed))


# -- scenes -------------------------------------------------------------------------------------


def _field(world: World) -> Keepaway:
    if not isinstance(world, Keepaway):
        raise HitabError(f"keepaway training needs a keepaway world, got {world.name!r}")
    return world


def _closest_keeper(w: Keepaway) -> int:
    return int(np.argmin(np.hypot(*(w.pos[0, :KEEPERS] - w.ball_pos[0]).T)))


def _swap(w: Keepaway, a: int, b: int) -> None:
    """Exchange the places (and bodies) of keepers ``a`` and ``b`` of field 0."""
    pa, pb = w.pos[0, a].copy(), w.pos[0, b].copy()
    w.set_scene(0, players={a: tuple(pb), b: tuple(pa)}, bodies={a: w.body[0, b], b: w.body[0, a]})


def _restart_game(w: Keepaway) -> None:
    """A fresh episode in field 0 (the referee's placement). The session's ``restart()`` that
    follows every scene restarts every automaton, so the world's pending restarts are dropped
    (else the runtime would restart the trainee once more after its first step)."""
    w.new_episode([0])
    w.episode_restarts()


def restart_with(w: Keepaway, trainee: int, *, closest: bool, rng: np.random.Generator) -> None:
    """A fresh episode (the referee's placement) with keeper ``trainee`` (a slot of field 0)
    closest to the ball, or not: the demonstrator restarts the game and swaps two keepers."""
    _restart_game(w)
    k = _closest_keeper(w)
    if closest and k != trainee:
        _swap(w, k, trainee)
    elif not closest and k == trainee:
        _swap(w, trainee, int(rng.choice([s for s in range(KEEPERS) if s != trainee])))


def _takers_away(
    w: Keepaway, ball: np.ndarray, rng: np.random.Generator
) -> dict[int, tuple[float, float]]:
    """The takers in the corner opposite the ball (offset inward by U(0, 3), as a reset)."""
    corner = -np.sign(np.where(ball == 0, 1.0, ball)) * 10.0
    return {
        t: tuple(corner - np.sign(corner) * rng.uniform(0.0, 3.0, 2))
        for t in (KEEPERS, KEEPERS + 1)
    }


def _near(rng: np.random.Generator, at: np.ndarray, low: float, high: float) -> np.ndarray:
    """A point ``U(low, high)`` away from ``at`` in a random direction, inside the region (a
    point outside is brought 0.5 m inside the line, which may bring it nearer)."""
    a = rng.uniform(-math.pi, math.pi)
    p = at + rng.uniform(low, high) * np.array([math.cos(a), math.sin(a)])
    out: np.ndarray = np.clip(p, -9.5, 9.5)
    return out


def _heading(src: np.ndarray, dst: np.ndarray) -> float:
    return float(math.atan2(dst[1] - src[1], dst[0] - src[0]))


def _scene_approach(w: Keepaway, k: int, rng: np.random.Generator) -> None:
    """The ball somewhere, the keeper facing it 8-12 m away in the first two episodes (to
    show every speed), 1.5-12 m later; the takers far away."""
    _restart_game(w)
    ball = rng.uniform(-7.0, 7.0, 2)
    me = _near(rng, ball, 8.0 if k < 2 else 1.5, 12.0)
    w.set_scene(
        0,
        players={0: tuple(me), **_takers_away(w, ball, rng)},
        bodies={0: _heading(me, ball)},
        ball=tuple(ball),
    )


def _scene_goto(w: Keepaway, k: int, rng: np.random.Generator) -> None:
    """As for approaching, but the keeper faces anywhere."""
    _scene_approach(w, k, rng)
    w.set_scene(0, bodies={0: rng.uniform(-math.pi, math.pi)})


def _scene_control(w: Keepaway, k: int, rng: np.random.Generator) -> None:
    """The referee's placement with the trainee at the ball; every other episode the ball is
    rolled past him (so that it gets away before the takers come: error handling)."""
    restart_with(w, 0, closest=True, rng=rng)
    if k % 2 == 1:
        me = w.pos[0, 0]
        start = _near(rng, me, 3.0, 4.0)
        speed = rng.uniform(0.5, 0.8)
        aim = me + rng.uniform(-0.5, 0.5, 2)
        w.set_scene(
            0, ball=tuple(start), ball_vel=tuple(speed * (aim - start) / np.hypot(*(aim - start)))
        )


def _scene_with_ball(w: Keepaway, k: int, rng: np.random.Generator) -> None:
    """The trainee somewhere inside with the ball at his feet, rolling slowly every other
    episode; every third episode a taker already within 4 m, else the takers in their corner."""
    _restart_game(w)
    me = rng.uniform(-6.0, 6.0, 2)
    ball = _near(rng, me, 0.4, 0.8)
    vel = rng.uniform(-0.4, 0.4, 2) if k % 2 == 1 else np.zeros(2)
    players = {0: tuple(me)}
    if k % 3 == 2:
        players[KEEPERS] = tuple(_near(rng, me, 2.0, 3.5))
    w.set_scene(0, players=players, ball=tuple(ball), ball_vel=tuple(vel))


def _scene_get_ball(w: Keepaway, k: int, rng: np.random.Generator) -> None:
    """The referee's placement with the trainee closest to the ball (or, every third episode,
    not), the ball rolled in a random direction every other episode."""
    restart_with(w, 0, closest=k % 3 != 2, rng=rng)
    if k % 2 == 1:
        w.set_scene(0, ball=tuple(w.ball_pos[0]), ball_vel=tuple(rng.uniform(-0.8, 0.8, 2)))


def _scene_wait(w: Keepaway, k: int, rng: np.random.Generator) -> None:
    """A pass coming: the ball 12-16 m away across the field (less where the region ends),
    rolling toward the trainee at 2 m per cycle; the takers far away."""
    _restart_game(w)
    me = rng.uniform(-6.0, 6.0, 2)
    a = math.atan2(-me[1], -me[0]) + rng.uniform(-math.pi / 3, math.pi / 3)  # across the field
    start = np.clip(me + rng.uniform(12.0, 16.0) * np.array([math.cos(a), math.sin(a)]), -9.5, 9.5)
    vel = 2.0 * (me - start) / np.hypot(*(me - start))
    w.set_scene(
        0,
        players={0: tuple(me), **_takers_away(w, start, rng)},
        ball=tuple(start),
        ball_vel=tuple(vel),
    )


# -- the lower automata ---------------------------------------------------------------------------

HELD_BEFORE_TAKEN = 5
"""Cycles the trainee has the ball before the demonstrator takes it away (see :data:`LOWER`)."""


def _at_rest_in(state: str, steps: int) -> Over:
    return lambda v, ep: v.state == state and v.steps_in_state >= steps


def _flag_raised(v: View, ep: Episode) -> bool:
    """Back in ``start`` after the episode began: a flag state was entered."""
    return v.state == "start" and v.t > ep.start + 1


def _reached(v: View, ep: Episode) -> bool:
    return v.features["distance-to(ball)"] < Thresholds().stop_within and v.t > ep.start + 3


SceneFn = Callable[[Keepaway, int, np.random.Generator], None]
"""``scene(field, episode, rng)``: the demonstrator sets up an episode of the keeper's field."""

LOWER: Mapping[str, tuple[SceneFn, int, Over, bool]] = {
    "approach-ball": (_scene_approach, 120, _at_rest_in("stop", 3), False),
    "goto-ball": (_scene_goto, 150, _reached, False),
    "control-ball": (_scene_control, 400, _flag_raised, False),
    "freeze-and-hold": (_scene_with_ball, 200, _flag_raised, True),
    "hold-and-pass": (_scene_with_ball, 200, _flag_raised, True),
    "get-ball": (_scene_get_ball, 300, _flag_raised, True),
    "wait-for-ball": (_scene_wait, 100, _flag_raised, False),
}
"""How each lower automaton is taught: ``(scene, steps per episode, end, take the ball)``.
An episode also ends when the referee starts a new one. With *take the ball*, in every third
episode (the second, fifth, ...) the demonstrator takes the ball away from the trainee once he
has had it for :data:`HELD_BEFORE_TAKEN` cycles, to show what to do when possession is lost."""


def _take_ball(ep: Episode) -> None:
    w = _field(ep.world)
    if ep.index % 3 != 1 or ep.notes["held"] < 0:
        return
    ep.notes["held"] = ep.notes["held"] + 1 if w.derived().kickable[0, 0] else 0
    if ep.notes["held"] == HELD_BEFORE_TAKEN:
        w.set_scene(0, ball=tuple(_near(ep.rng, w.pos[0, 0], 3.0, 4.0)))
        ep.notes["held"] = -1  # once per episode


def _lower_lesson(part: Part, speed: float, seed: int) -> Lesson:
    """One lower automaton taught to one keeper among idle teammates: a demonstration, then
    corrections until two episodes in a row need none."""
    scene, steps, until, take_ball = LOWER[part.name]

    def place(ep: Episode) -> None:
        scene(_field(ep.world), ep.index, ep.rng)
        ep.notes["held"] = 0

    def over(v: View, ep: Episode) -> bool:
        return bool(_field(v.world).restarted[0]) or until(v, ep)

    return Lesson(
        part.name,
        part.draft,
        agent_session(lambda s: Keepaway(1, s.lesson_seed, taker_speed=speed)),
        lambda _: Demonstrator(part),
        summary="one keeper among idle teammates, in scenes set up by hand",
        episodes=12,
        steps=steps,
        place=place,
        over=over,
        scene=_take_ball if take_ball else None,
        quiet=2,
        seed=seed,
    )


# -- the top level: bootstrapping ------------------------------------------------------------------

IDLE = TeammatesIn.of(("start", "start"))
RELEVANT: Mapping[str, tuple[TeammatesIn, ...]] = {
    "A": (
        IDLE,
        TeammatesIn.of(("get-open", "get-open")),
        TeammatesIn.of(("control", "get-open"), ("get-open", "get-open")),
    ),
    "B": (IDLE, TeammatesIn.of(("get-ball", "get-open"), ("get-open", "get-open"))),
}
"""Each bootstrapping round's recording condition (see the module docstring)."""


def _placer(trainee_at_ball: bool | None) -> Hook:
    """Each episode with the trainee closest to the ball (True), away from it (False), or
    alternately (None, starting closest)."""

    def place(ep: Episode) -> None:
        at_ball = trainee_at_ball if trainee_at_ball is not None else ep.index % 2 == 0
        restart_with(_field(ep.world), ep.session.trainee, closest=at_ball, rng=ep.rng)

    return place


def _new_episode(v: View, ep: Episode) -> bool:
    """The referee started a new episode in the trainee's field."""
    return bool(_field(v.world).restarted[v.agent])


def _first_choice(v: View, ep: Episode) -> bool:
    """A new episode, or the trainee has left ``start`` (round 0 teaches only the first choice)."""
    return _new_episode(v, ep) or (v.state != "start" and v.steps_in_state >= 1)


def _rounds(decomposition: str) -> tuple[Round, ...]:
    a, b = RELEVANT["A"], RELEVANT["B"]
    if decomposition == "A":
        return (
            Round(
                2,
                5,
                2,
                teaches=frozenset({"start"}),
                relevant=a[0],
                place=_placer(None),
                over=_first_choice,
            ),
            Round(3, 400, 0, teaches=frozenset({"control"}), relevant=a[1], place=_placer(True)),
            Round(4, 400, 0, teaches=frozenset({"get-open"}), relevant=a[2], place=_placer(False)),
        )
    return (
        Round(
            4,
            300,
            2,
            teaches=frozenset({"start", "get-open", "get-ball"}),
            relevant=b[0],
            place=_placer(None),
        ),
        Round(
            4, 400, 0, teaches=frozenset({"get-open", "wait"}), relevant=b[1], place=_placer(False)
        ),
    )


ROUNDS: Mapping[str, tuple[Round, ...]] = {d: _rounds(d) for d in ("A", "B")}
"""The bootstrapping rounds of each decomposition (lines 1416 and 1465): episodes, steps per
episode, demonstrations, the from-states the demonstrator corrects, when an example is relevant,
where each episode puts the trainee. Rounds after the first start in testing mode: the
demonstrator watches the distributed behavior and corrects only the transitions the round
teaches."""


def _top_session(speed: float) -> SessionFn:
    return agent_session(lambda s: Keepaway(KEEPERS, s.lesson_seed, taker_speed=speed))


def _top_lesson(part: Part, decomposition: str) -> Lesson:
    return Lesson(
        part.name,
        part.draft,
        _top_session(TRAIN_SPEED[decomposition]),
        lambda _: Demonstrator(part),
        summary="the top level, by behavior bootstrapping on a field of three keepers",
        over=_new_episode,
        rounds=ROUNDS[decomposition],
        seed=100,
    )


def _check(decomposition: str) -> tuple[Part, ...]:
    parts = DECOMPOSITIONS.get(decomposition)
    if parts is None:
        raise HitabError(
            f"unknown decomposition {decomposition!r}, expected one of {list(DECOMPOSITIONS)}"
        )
    return parts


def _lower_lessons(decomposition: str) -> tuple[Lesson, ...]:
    parts = _check(decomposition)
    speed = TRAIN_SPEED[decomposition]
    return tuple(_lower_lesson(p, speed, k) for k, p in enumerate(parts[:-1]))


def lessons(decomposition: tuple[str, ...] = ("A", "B")) -> tuple[Lesson, ...]:
    """The lessons of each decomposition: its lower automata bottom-up, then its top level."""
    out: list[Lesson] = []
    for d in decomposition:
        out += [*_lower_lessons(d), _top_lesson(_check(d)[-1], d)]
    return tuple(out)


def _decomposition(text: str) -> str:
    if text not in DECOMPOSITIONS:
        raise HitabError(f"decomposition must be A or B, got {text!r}")
    return text


CURRICULUM = Curriculum(
    Keepaway.name,
    lessons,
    options=(
        Option(
            "decomposition",
            "A or B (repeat for both; default both)",
            ("A", "B"),
            _decomposition,
            repeatable=True,
        ),
    ),
    summary="both decompositions of chapter 6, their top levels by behavior bootstrapping",
)
"""The keepaway curriculum (``hitab train keepaway``)."""


@dataclass(frozen=True)
class RoundResult:
    """The top level as it stood after one round of bootstrapping.

    Attributes:
        round: its index.
        trainee: the keeper trained in it.
        counts: the top level's sample counts then.
        document: the top level then, with the automata it runs (``hitab.automaton/1``).
        corrections: how often the demonstrator stepped in during the round.
    """

    round: int
    trainee: int
    counts: SampleCounts
    document: Document
    corrections: int


@dataclass(frozen=True)
class Trained:
    """One decomposition, trained.

    Attributes:
        decomposition: ``"A"`` or ``"B"``.
        seed: the training seed.
        document: the top level with every automaton it runs, as saved (trimmed).
        counts: sample counts per automaton, in training order.
        rounds: the top level after each round of bootstrapping.
    """

    decomposition: str
    seed: int
    document: Document
    counts: Mapping[str, SampleCounts]
    rounds: tuple[RoundResult, ...]

    @property
    def total(self) -> SampleCounts:
        """The counts summed over the decomposition's automata."""
        return SampleCounts(
            sum(c.total for c in self.counts.values()),
            sum(c.provided for c in self.counts.values()),
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (:meth:`from_dict` reads it back)."""
        return {
            "decomposition": self.decomposition,
            "seed": self.seed,
            "document": self.document,
            "counts": {k: [c.total, c.provided] for k, c in self.counts.items()},
            "rounds": [
                {
                    "round": r.round,
                    "trainee": r.trainee,
                    "counts": [r.counts.total, r.counts.provided],
                    "document": r.document,
                    "corrections": r.corrections,
                }
                for r in self.rounds
            ],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Trained:
        """Read :meth:`to_dict`'s form."""
        return cls(
            d["decomposition"],
            int(d["seed"]),
            d["document"],
            {k: SampleCounts(int(v[0]), int(v[1])) for k, v in d["counts"].items()},
            tuple(
                RoundResult(
                    int(r["round"]),
                    int(r["trainee"]),
                    SampleCounts(int(r["counts"][0]), int(r["counts"][1])),
                    r["document"],
                    int(r["corrections"]),
                )
                for r in d["rounds"]
            ),
        )


def _counts(
    library: Library, parts: tuple[Part, ...], top: SampleCounts
) -> dict[str, SampleCounts]:
    counts = {p.name: SampleCounts.of(library.get(p.name)) for p in parts[:-1]}
    counts[parts[-1].name] = top
    return counts


def train_lower(decomposition: str, seed: int = 0) -> Library:
    """Train the lower automata of a decomposition, bottom-up, into a fresh in-memory library."""
    library = Library(Database(":memory:"), Keepaway)
    Curriculum(Keepaway.name, _lower_lessons(decomposition)).run(library, seed)
    return library


def train(decomposition: str, seed: int = 0) -> Trained:
    """Train every automaton of a decomposition (see the module docstring)."""
    parts = _check(decomposition)
    library = Library(Database(":memory:"), Keepaway)
    rounds: list[RoundResult] = []

    def after(lesson: Lesson, session: TrainingSession, log: RoundLog) -> None:
        doc = to_document(session.automaton, session.catalog, Keepaway.name)
        rounds.append(RoundResult(log.round, log.trainee, log.counts, doc, log.corrections))

    taught = CURRICULUM.run(
        library, seed, options={"decomposition": (decomposition,)}, after_round=after
    )
    top = parts[-1].name
    counts = _counts(library, parts, taught[top].counts)
    return Trained(decomposition, seed, library.export(top), counts, tuple(rounds))


CONTROL_EPISODES = 40
"""Episodes the control without bootstrapping may take to reach its budget of examples."""


def control_lesson(
    decomposition: str, budget: int, *, max_episodes: int = CONTROL_EPISODES
) -> Lesson:
    """The control's top level: shown to one keeper among idle teammates, no rounds, by the
    same demonstrator teaching every transition, in episodes set up alternately with the
    trainee closest to the ball and away from it (a demonstration, then corrections), until the
    session holds ``budget`` examples or more."""
    part = _check(decomposition)[-1]
    top = _top_session(TRAIN_SPEED[decomposition])

    def session(setup: Setup, draft: Automaton) -> TrainingSession:
        s = top(setup, draft)
        s.held = np.arange(KEEPERS) != s.trainee
        return s

    def enough(s: TrainingSession) -> bool:
        return s.counts.total >= budget

    return Lesson(
        part.name,
        part.draft,
        session,
        lambda _: Demonstrator(part),
        summary="the top level without bootstrapping (the control)",
        episodes=max_episodes,
        steps=400,
        place=_placer(None),
        over=lambda v, ep: _new_episode(v, ep) or enough(ep.session),
        enough=enough,
        seed=200,
    )


def train_without_bootstrap(
    decomposition: str, budget: int, seed: int = 0, *, max_episodes: int = CONTROL_EPISODES
) -> Trained:
    """The control: the top level shown to one keeper among idle teammates, no rounds.

    The lower automata are trained as by :func:`train` (same seed, so the same automata), then
    the top level by :func:`control_lesson`.

    Returns:
        the result, its ``rounds`` empty.
    """
    parts = _check(decomposition)
    control = control_lesson(decomposition, budget, max_episodes=max_episodes)
    library = Library(Database(":memory:"), Keepaway)
    plan = (*_lower_lessons(decomposition), control)
    taught = Curriculum(Keepaway.name, plan).run(library, seed)
    counts = _counts(library, parts, taught[control.name].counts)
    return Trained(decomposition, seed, library.export(control.name), counts, ())


__all__ = [
    "CONTROL_EPISODES",
    "CURRICULUM",
    "LOWER",
    "RELEVANT",
    "ROUNDS",
    "TRAIN_SPEED",
    "RoundResult",
    "TeammatesIn",
    "Trained",
    "control_lesson",
    "lessons",
    "restart_with",
    "teammate_states",
    "train",
    "train_lower",
    "train_without_bootstrap",
]
