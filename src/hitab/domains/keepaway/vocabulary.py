"""The keepers' vocabulary: features, basic behaviors and targets of both decompositions.

Targets (:meth:`Keepaway.resolve`): ``ball``, ``closest-keeper``, ``second-keeper``,
``closest-taker``, ``second-taker``, ``centre``.

Features (dissertation lines 1400 and 1446; names of the dissertation in brackets):

- ``distance-to(X)`` [DistanceTo(X); DistanceToBall is ``distance-to(ball)``], metres;
- ``direction-to(X)`` [DirectionTo(X)]: X's bearing from the body, radians (toroidal);
- ``i-was-yelled-at`` [IWasYelledAt, YelledAt]: a passer yelled at me (see
  :meth:`Keepaway.advance` for how long it lasts);
- ``ball-is-kickable`` [BallIsKickable]: the ball is within my kickable distance;
- ``a-teammate-is-closer-to-ball`` [ATeammateIsCloserToBall];
- ``closest-to-ball`` [ClosestToBall]: no teammate is closer to the ball (the first of equals);
- ``defender-close`` [DefenderClose]: a taker within 4 m;
- ``possess-ball`` [PossessBall]: the ball is kickable for me and no taker is closer to it;
- ``fastest-to-ball``: the framework's test for who intercepts (the fewest predicted cycles);
- ``min-taker-distance(X)``, ``min-taker-angle(X)``: the framework's state variables for a
  teammate X (distance from X to the nearer taker; smallest angle at me between X and a taker,
  degrees);
- ``random-draw``: a fresh uniform in [0, 1) each step (the Random baseline's die; from the
  world's step uniforms, so a run stays reproducible).

Basic behaviors (all vectorised; kicks do nothing when the ball is not kickable, as a server
kick fails then):

- the framework's (decomposition B and the baselines): ``hold-ball``, ``pass-ball(X)`` (kick the
  ball to X, a teammate in the baselines, arriving at 1.2 m per cycle), ``pass-and-yell`` (to
  the teammate with the best hand-coded score, yelling at him; arriving at the world's
  ``pass_and_yell_end_speed``, 1.2 m per cycle unless an ablation says otherwise), ``get-open``,
  ``intercept``,
  ``receive`` (stop, then face the ball), ``go-to-ball``, ``freeze`` (one-shot: one kick on
  entry);
- decomposition A's: ``go-fast``, ``go-medium``, ``go-slow`` (dash 100, 90, 75), ``stop``,
  ``pass`` (to the most open teammate by the passer's angle, yelling; the ball arrives at the
  world's ``pass_end_speed``: 0 by default, the framework's kick speed for a ball that stops at
  its target, proportional to the distance, lines 1396 and 1407), ``get-open-field``,
  ``turn-to-ball``.

Every feature and behavior reads the world as the agent sees it (``Keepaway.derived``, the
server's quantised view and the framework's world model: :mod:`hitab.domains.keepaway.senses`);
its own position, velocity and body are exact.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from hitab.domains.keepaway.physics import direction, norm, wrap
from hitab.domains.keepaway.skills import (
    PASS_END_SPEED,
    Commands,
    freeze_ball,
    hold_ball,
    intercept,
    kick_to,
    move_to_pos,
    power_for_dash,
    turn_body_to_point,
)
from hitab.domains.keepaway.support import (
    get_open,
    get_open_field,
    min_taker_angle,
    min_taker_distance,
    openness,
    pick_receiver,
    subtended,
)
from hitab.domains.keepaway.world import (
    BALL,
    CENTRE,
    CLOSEST_KEEPER,
    CLOSEST_TAKER,
    KEEPERS,
    SECOND_KEEPER,
    SECOND_TAKER,
    Keepaway,
)
from hitab.errors import HitabError
from hitab.model.automaton import Vocabulary
from hitab.model.behaviors import FunctionBehavior, TargetSpec
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.world import World

DEFENDER_CLOSE = 4.0
"""``defender-close``: a taker within 4 m (the framework's and the dissertation's figure)."""
KEEPER_HOLD = 0.7
"""``holdBall()``'s default for keepers: the ball kept 0.7 of the margin from the body."""
MAX_DISTANCE = 40.0
"""Upper bound of distance features (the region's diagonal is 28.3 m)."""
STILL = 0.05
"""``receive`` brakes until the keeper is slower than this (m per cycle), then faces the ball."""
GO = {"go-fast": 100.0, "go-medium": 90.0, "go-slow": 75.0}
"""Decomposition A's dashes straight ahead (dissertation line 1395)."""


def _kw(world: World) -> Keepaway:
    if not isinstance(world, Keepaway):
        raise HitabError(f"a keepaway feature or behavior was run on world {world.name!r}")
    return world


def _bool(x: object) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


# -- features ------------------------------------------------------------------------------


def _distance_to(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w = _kw(world)
    return norm(w.resolve(args[0], idx) - w.keepers(idx).pos)


def _direction_to(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w = _kw(world)
    me = w.keepers(idx)
    rel = w.resolve(args[0], idx) - me.pos
    here = norm(rel) == 0.0  # nothing to face: straight ahead
    out: FloatArray = np.where(here, 0.0, wrap(direction(rel) - me.body))
    return out


def _at(world: World, idx: IntArray) -> tuple[Keepaway, IntArray, IntArray]:
    w = _kw(world)
    f, s = w.field_and_slot(idx)
    return w, f, s


def _yelled(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    return _bool(w.yelled_at[f, s])


def _kickable(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    return _bool(w.derived().kickable[f, s])


def _near(w: Keepaway, f: IntArray, s: IntArray) -> FloatArray:
    """Each player's distance to the ball as agents ``(f, s)`` see them: shape (n, 5)."""
    out: FloatArray = w.derived().near[f, s]
    return out


def _teammate_closer(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    d = _near(w, f, s)
    mine = d[np.arange(len(idx)), s]
    return _bool((d[:, :KEEPERS] < mine[:, None]).any(axis=1))


def _closest_to_ball(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    return _bool(np.argmin(_near(w, f, s)[:, :KEEPERS], axis=1) == s)


def _fastest(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    return _bool(w.derived().fastest[f, s] == s)


def _defender_close(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    return _bool(min_taker_distance(w, idx, w.pos[f, s]) < DEFENDER_CLOSE)


def _possess(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w, f, s = _at(world, idx)
    d = _near(w, f, s)
    mine = d[np.arange(len(idx)), s]
    return _bool(w.derived().kickable[f, s] & (d[:, KEEPERS:].min(axis=1) >= mine))


def _min_taker_distance(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w = _kw(world)
    return min_taker_distance(w, idx, w.resolve(args[0], idx))


def _min_taker_angle(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w = _kw(world)
    return min_taker_angle(w, idx, w.resolve(args[0], idx))


def _random_draw(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    out: FloatArray = _kw(world).step_uniforms[idx, 0]
    return out


# -- behaviors -----------------------------------------------------------------------------


def _issue(w: Keepaway, idx: IntArray, cmds: Commands, yell_to: IntArray | None = None) -> None:
    """Write commands (and yells) into the rows of agents ``idx`` only."""
    f, s = w.field_and_slot(idx)
    w.cmd[f, s] = cmds.kind
    w.cmd_a[f, s] = cmds.a
    w.cmd_b[f, s] = cmds.b
    if yell_to is not None:
        w.yell_to[f, s] = yell_to


def _with_ball(w: Keepaway, idx: IntArray) -> IntArray:
    """The agents of ``idx`` with the ball within kickable distance (the others cannot kick)."""
    f, s = w.field_and_slot(idx)
    out: IntArray = idx[w.derived().kickable[f, s]]
    return out


def _ball_opponent(w: Keepaway, idx: IntArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The taker closest to each agent's ball, as the agent sees them: position, body angle
    and distance to the ball."""
    f, s = w.field_and_slot(idx)
    d = _near(w, f, s)[:, KEEPERS:]
    t = KEEPERS + np.argmin(d, axis=1)
    v = w.derived().view
    return v.pos[f, s, t], v.body[f, s, t], d.min(axis=1)


def _kick_behavior(
    choose: Callable[[Keepaway, IntArray], tuple[Commands, IntArray | None]],
) -> Callable[[World, IntArray, tuple[str, ...]], None]:
    """A behavior that kicks with the ball and issues nothing without it."""

    def step(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        w = _kw(world)
        _issue(w, idx, Commands.none(len(idx)))
        have = _with_ball(w, idx)
        if have.size:
            cmds, yell = choose(w, have)
            _issue(w, have, cmds, yell)

    return step


def _hold(w: Keepaway, idx: IntArray) -> tuple[Commands, IntArray | None]:
    opp, body, dist = _ball_opponent(w, idx)
    return hold_ball(w.keepers(idx), KEEPER_HOLD, opp, body, dist, w.params), None


def _kick_to_slot(w: Keepaway, idx: IntArray, slot: IntArray, end_speed: float) -> Commands:
    f, s = w.field_and_slot(idx)
    return _kick_at(w, idx, w.derived().view.pos[f, s, slot], end_speed)


def _kick_at(
    w: Keepaway, idx: IntArray, at: FloatArray, end_speed: float = PASS_END_SPEED
) -> Commands:
    _, _, dist = _ball_opponent(w, idx)
    return kick_to(w.keepers(idx), at, end_speed, dist, w.params)


def _pass_ball(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
    def choose(w: Keepaway, have: IntArray) -> tuple[Commands, IntArray | None]:
        return _kick_at(w, have, w.resolve(args[0], have)), None

    _kick_behavior(choose)(world, idx, args)


def _scored_pass(
    score: Callable[[Keepaway, IntArray, FloatArray], FloatArray],
    end_speed: Callable[[Keepaway], float] = lambda w: PASS_END_SPEED,
) -> Callable[[Keepaway, IntArray], tuple[Commands, IntArray | None]]:
    """Pass to the teammate with the higher ``score`` and yell at him; the ball arrives at
    ``end_speed(world)`` metres per cycle."""

    def choose(w: Keepaway, idx: IntArray) -> tuple[Commands, IntArray | None]:
        f, s = w.field_and_slot(idx)
        mates = w.derived().mates[f, s]
        seen = w.seen(idx)
        n = np.arange(len(idx))
        scores = np.stack([score(w, idx, seen[n, mates[:, k]]) for k in range(2)], axis=1)
        to = pick_receiver(w, idx, scores)
        return _kick_to_slot(w, idx, to, end_speed(w)), to

    return choose


def _freeze(w: Keepaway, idx: IntArray) -> tuple[Commands, IntArray | None]:
    return freeze_ball(w.keepers(idx), w.params), None


def _moving(make: Callable[[Keepaway, IntArray], Commands]) -> Callable[..., None]:
    """A behavior whose command for the agents is ``make(world, idx)``."""

    def step(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        w = _kw(world)
        _issue(w, idx, make(w, idx))

    return step


def _intercept(w: Keepaway, idx: IntArray) -> Commands:
    f, s = w.field_and_slot(idx)
    d = w.derived()
    return intercept(w.keepers(idx), d.path[f, s], d.reach[f, s], w.params)


def _brake(w: Keepaway, idx: IntArray) -> Commands:
    me = w.keepers(idx)
    return Commands.dash(power_for_dash(me, np.zeros_like(me.pos), 1, w.params))


def _face_ball(w: Keepaway, idx: IntArray) -> Commands:
    me = w.keepers(idx)
    return turn_body_to_point(me, me.ball + me.ball_vel, w.params)


def _receive(w: Keepaway, idx: IntArray) -> Commands:
    me = w.keepers(idx)
    return _brake(w, idx).where(norm(me.vel) > STILL, _face_ball(w, idx))


def _go_to_ball(w: Keepaway, idx: IntArray) -> Commands:
    me = w.keepers(idx)
    return move_to_pos(me, me.ball, w.params)


def _dash(power: float) -> Callable[[Keepaway, IntArray], Commands]:
    return lambda w, idx: Commands.dash(np.full(len(idx), power))


Keepaway.VOCABULARY = Vocabulary.build(
    features=[
        FeatureSpec(
            "distance-to",
            Domain.continuous(0.0, MAX_DISTANCE),
            _distance_to,
            ("X",),
            "distance to X, metres",
        ),
        FeatureSpec(
            "direction-to",
            Domain.toroidal(2 * math.pi),
            _direction_to,
            ("X",),
            "bearing of X from the body, radians (counter-clockwise)",
        ),
        FeatureSpec("i-was-yelled-at", Domain.boolean(), _yelled, (), "a passer yelled at me"),
        FeatureSpec(
            "ball-is-kickable", Domain.boolean(), _kickable, (), "the ball is within 1.085 m"
        ),
        FeatureSpec(
            "a-teammate-is-closer-to-ball",
            Domain.boolean(),
            _teammate_closer,
            (),
            "another keeper is closer to the ball",
        ),
        FeatureSpec(
            "closest-to-ball",
            Domain.boolean(),
            _closest_to_ball,
            (),
            "I am the keeper closest to the ball",
        ),
        FeatureSpec(
            "fastest-to-ball",
            Domain.boolean(),
            _fastest,
            (),
            "I am the keeper predicted to reach the ball first",
        ),
        FeatureSpec("defender-close", Domain.boolean(), _defender_close, (), "a taker within 4 m"),
        FeatureSpec(
            "possess-ball",
            Domain.boolean(),
            _possess,
            (),
            "the ball is kickable for me and no taker is closer to it",
        ),
        FeatureSpec(
            "min-taker-distance",
            Domain.continuous(0.0, MAX_DISTANCE),
            _min_taker_distance,
            ("X",),
            "distance from X to the nearer taker, metres",
        ),
        FeatureSpec(
            "min-taker-angle",
            Domain.continuous(0.0, 180.0),
            _min_taker_angle,
            ("X",),
            "smallest angle at me between X and a taker, degrees",
        ),
        FeatureSpec(
            "random-draw",
            Domain.continuous(0.0, 1.0),
            _random_draw,
            (),
            "a fresh uniform draw in [0, 1) each step",
        ),
    ],
    behaviors=[
        FunctionBehavior(
            "hold-ball", _kick_behavior(_hold), doc="keep the ball close, away from takers"
        ),
        FunctionBehavior(
            "pass-ball",
            _pass_ball,
            params=("X",),
            doc="kick the ball to X (a teammate: closest-keeper, second-keeper) at 1.2 m/cycle",
        ),
        FunctionBehavior(
            "pass-and-yell",
            _kick_behavior(_scored_pass(openness, lambda w: w.pass_and_yell_end_speed)),
            doc="pass to the teammate with the best openness score, yelling at him",
        ),
        FunctionBehavior("get-open", _moving(get_open), doc="move to the least congested point"),
        FunctionBehavior("intercept", _moving(_intercept), doc="reach the ball soonest"),
        FunctionBehavior("receive", _moving(_receive), doc="stop, then face the ball"),
        FunctionBehavior("go-to-ball", _moving(_go_to_ball), doc="move to the ball"),
        FunctionBehavior(
            "freeze",
            _kick_behavior(_freeze),
            one_shot=True,  # a single kick (dissertation line 1440): once per entry
            doc="stop the ball dead (one kick on entry)",
        ),
        *(
            FunctionBehavior(name, _moving(_dash(power)), doc=f"dash {power:.0f} straight ahead")
            for name, power in GO.items()
        ),
        FunctionBehavior("stop", _moving(_brake), doc="brake to a stop"),
        FunctionBehavior(
            "pass",
            _kick_behavior(_scored_pass(subtended, lambda w: w.pass_end_speed)),
            doc="pass to the most open teammate by angle, yelling at him",
        ),
        FunctionBehavior(
            "get-open-field",
            _moving(get_open_field),
            doc="move away from teammates, within 10 m of the centre",
        ),
        FunctionBehavior("turn-to-ball", _moving(_face_ball), doc="turn to face the ball"),
    ],
    targets=[
        TargetSpec(BALL, "the ball"),
        TargetSpec(CLOSEST_KEEPER, "the nearer teammate"),
        TargetSpec(SECOND_KEEPER, "the farther teammate"),
        TargetSpec(CLOSEST_TAKER, "the nearer taker"),
        TargetSpec(SECOND_TAKER, "the farther taker"),
        TargetSpec(CENTRE, "the centre of the region"),
    ],
)
