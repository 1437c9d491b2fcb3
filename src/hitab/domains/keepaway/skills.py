"""The keepaway framework's player skills, vectorised over players (rows).

Each skill follows the function of the same name in the UT Austin keepaway framework
(tjpalmer/keepaway, ``player/BasicPlayer.cc`` and ``player/WorldModelPredict.cc`` /
``WorldModelHighLevel.cc``), computed for many players at once: every branch of the C++ is
evaluated for all rows and the rows pick theirs with ``np.where``. A skill reads a
:class:`Body` (the players' own state and their balls' as each sees it:
:mod:`hitab.domains.keepaway.senses`) and returns :class:`Commands`, one body command per row.
Simplifications are named where they are made; ``docs/keepaway.md`` lists them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hitab.domains.keepaway.physics import (
    DASH,
    KICK,
    NONE,
    TURN,
    BoolArray,
    ServerParams,
    direction,
    norm,
    polar,
    wrap,
    wrap_deg,
)
from hitab.model.features import FloatArray, IntArray

WHEN_TO_TURN = 7.0
"""``PlayerSettings::dPlayerWhenToTurnAngle``: degrees off target before a mover turns."""
WHEN_TO_KICK = 0.85
"""``PlayerSettings::dPlayerWhenToKick``: the kick power rate ratio that makes a shot worth it."""
INTERCEPT_HORIZON = 30
"""``PlayerSettings::iPlayerWhenToIntercept``: cycles of ball prediction an intercept considers."""
PASS_END_SPEED = 1.2
"""``PlayerSettings::dPassEndSpeed``: the speed a pass has when it reaches the receiver (the
framework's launch script reads no client configuration, so this default is what its keepers
use; ``player/player.conf``'s 1.7 is not loaded)."""
ZERO_SPEED = 0.0001
"""``getKickSpeedToTravel``: an end speed below this is taken as zero (the infinite series)."""
CLOSE_KICK_RATIO = 0.16
"""``kickBallCloseToBody``'s default: the ball goes this fraction of the margin from the body."""
CHUNKS = ((0, 6), (6, 14), (14, 1 << 30))
"""Horizons searched together by :func:`reach_cycles` (players found early stop there)."""
DIST_BACK = 2.5
"""``predictCommandToMoveToPos``' default: a point behind and farther than this needs a turn."""
HOLD_OPPONENT = 5.0
"""``holdBall``: an opponent this close to the ball makes the holder shield it at 45 degrees."""
GOAL_X = 52.5
"""The opponents' goal of each team lies at x = +/-52.5 (``holdBall`` turns toward it)."""


@dataclass(frozen=True)
class Body:
    """What the skills read about ``n`` players: their state and their field's ball.

    Attributes:
        pos: array of shape (n, 2), positions.
        vel: array of shape (n, 2), velocities.
        body: array of shape (n,), body angles (radians).
        rate: array of shape (n,), dash power rates (a slowed taker's is smaller).
        ball: array of shape (n, 2), the ball of each player's field (where he sees it).
        ball_vel: array of shape (n, 2) (as his world model has it).
        mirror: array of shape (n,), 0 for keepers and pi for takers: the framework works in
            each team's own frame, where the opponents' goal is at +x; a taker's frame is the
            keepers' turned by half a turn, which matters where the framework mixes frames.
    """

    pos: FloatArray
    vel: FloatArray
    body: FloatArray
    rate: FloatArray
    ball: FloatArray
    ball_vel: FloatArray
    mirror: FloatArray

    @property
    def n(self) -> int:
        """The number of players."""
        return len(self.body)

    def take(self, rows: IntArray) -> Body:
        """The players of ``rows`` only."""
        return Body(
            self.pos[rows],
            self.vel[rows],
            self.body[rows],
            self.rate[rows],
            self.ball[rows],
            self.ball_vel[rows],
            self.mirror[rows],
        )

    def unit(self) -> FloatArray:
        """Unit vectors along the bodies: shape (n, 2)."""
        return polar(np.ones(self.n), self.body)


@dataclass(frozen=True)
class Commands:
    """One body command per player: kind (:data:`~hitab.domains.keepaway.physics.NONE`, DASH,
    TURN, KICK) and its arguments (dash: power; turn: moment in degrees; kick: power and
    direction relative to the body in degrees).

    Attributes:
        kind: array of shape (n,).
        a: array of shape (n,), power or moment.
        b: array of shape (n,), a kick's direction (0 for the others).
    """

    kind: IntArray
    a: FloatArray
    b: FloatArray

    @classmethod
    def none(cls, n: int) -> Commands:
        """No command for ``n`` players."""
        return cls(np.full(n, NONE, dtype=np.intp), np.zeros(n), np.zeros(n))

    @classmethod
    def dash(cls, power: FloatArray) -> Commands:
        """Dashes with the given powers."""
        return cls(np.full(len(power), DASH, dtype=np.intp), power, np.zeros(len(power)))

    @classmethod
    def turn(cls, moment: FloatArray) -> Commands:
        """Turns by the given moments (degrees)."""
        return cls(np.full(len(moment), TURN, dtype=np.intp), moment, np.zeros(len(moment)))

    @classmethod
    def kick(cls, power: FloatArray, kick_dir: FloatArray) -> Commands:
        """Kicks with the given powers and directions (degrees, relative to the body)."""
        return cls(np.full(len(power), KICK, dtype=np.intp), power, kick_dir)

    def where(self, mask: BoolArray, other: Commands) -> Commands:
        """These commands where ``mask`` holds, ``other`` elsewhere."""
        return Commands(
            np.where(mask, self.kind, other.kind),
            np.where(mask, self.a, other.a),
            np.where(mask, self.b, other.b),
        )


def rolled(me: Body, cycles: FloatArray | float, p: ServerParams) -> FloatArray:
    """``predictAgentPos(cycles, 0)``: where the players drift in ``cycles`` without dashing."""
    d = p.player_decay
    c = np.asarray(cycles, dtype=np.float64)
    factor = (1.0 - d**c) / (1.0 - d)
    out: FloatArray = me.pos + me.vel * np.reshape(factor, (*np.shape(factor), 1))
    return out


def turn_moment(angle_deg: FloatArray, speed: FloatArray, p: ServerParams) -> FloatArray:
    """``getAngleForTurn``: the moment that turns by ``angle_deg`` at ``speed`` (clipped)."""
    return np.clip(angle_deg * (1.0 + p.inertia_moment * speed), -p.max_moment, p.max_moment)


def turn_body_to_point(me: Body, target: FloatArray, p: ServerParams, cycles: int = 1) -> Commands:
    """``turnBodyToPoint``: turn toward ``target`` seen from the position in ``cycles``."""
    ahead = rolled(me, cycles, p)
    ang = np.degrees(wrap(direction(target - ahead) - me.body))
    return Commands.turn(turn_moment(ang, norm(me.vel), p))


def power_for_dash(
    me: Body,
    rel: FloatArray,
    cycles: FloatArray | int,
    p: ServerParams,
    short: FloatArray | float = 0.0,
) -> FloatArray:
    """``getPowerForDash``: the power that covers the body-axis part of ``rel`` in ``cycles``.

    Args:
        me: the players.
        rel: array of shape (n, 2), the offsets to cover.
        cycles: cycles to cover them in (at least 1).
        p: the server's parameters.
        short: stop this far short along the body (0 in the framework; an intercept stops at
            the kickable distance, see :func:`intercept`).

    Returns:
        array of shape (n,), powers in [-100, 100].
    """
    u = me.unit()
    dist = rel[:, 0] * u[:, 0] + rel[:, 1] * u[:, 1] - short
    d = p.player_decay
    c = np.maximum(np.asarray(cycles, dtype=np.float64), 1.0)
    acc = np.minimum(dist * (1.0 - d) / (1.0 - d**c), p.player_speed_max)
    acc = acc - (me.vel[:, 0] * u[:, 0] + me.vel[:, 1] * u[:, 1])
    out: FloatArray = np.clip(acc / me.rate, -p.max_power, p.max_power)
    return out


def move_to_pos(me: Body, target: FloatArray, p: ServerParams) -> Commands:
    """``BasicPlayer::moveToPos(pos, 7)``: dash when the target is within 7 degrees of the body
    (seen from where the player comes to rest), else ``directTowards``: turn if one or two turns
    face it, or brake first (a dash to the current position) if more are needed."""
    d = p.player_decay
    rest = me.pos + me.vel / (1.0 - d)
    goal_dir = direction(target - rest)
    ang = np.degrees(wrap(goal_dir - me.body))
    dash = Commands.dash(power_for_dash(me, target - me.pos, 1, p))
    turns = np.zeros(me.n)
    body, speed = me.body.copy(), norm(me.vel)
    for _ in range(5):  # directTowards simulates up to five turns
        off = np.degrees(wrap(goal_dir - body))
        need = np.abs(off) > WHEN_TO_TURN
        turns += need
        body = np.where(
            need,
            body + np.radians(turn_moment(off, speed, p)) / (1 + p.inertia_moment * speed),
            body,
        )
        speed = speed * d
    turn = turn_body_to_point(me, target, p, cycles=2)
    brake = Commands.dash(power_for_dash(me, np.zeros_like(me.pos), 1, p))
    return dash.where(np.abs(ang) < WHEN_TO_TURN, turn.where(turns <= 2, brake))


def kick_power_rate(me: Body, p: ServerParams) -> FloatArray:
    """``getActualKickPowerRate``: the kick power rate reduced by the ball's angle and gap."""
    rel = me.ball - me.pos
    dir_diff = np.abs(np.degrees(wrap(direction(rel) - me.body)))
    gap = norm(rel) - p.player_size - p.ball_size
    out: FloatArray = p.kick_power_rate * (
        1.0 - 0.25 * dir_diff / 180.0 - 0.25 * gap / p.kickable_margin
    )
    return out


def _full_power_direction(me: Body, vel_des: FloatArray, rate: FloatArray) -> FloatArray:
    """The global kick direction (degrees) that puts the ball on ``vel_des``' line at full power,
    cancelling the ball's sideways speed (``accelerateBallToVelocity``' second case)."""
    th = direction(vel_des)
    side = -np.sin(th) * me.ball_vel[:, 0] + np.cos(th) * me.ball_vel[:, 1]
    ratio = np.clip(side / np.maximum(rate * 100.0, 1e-9), -1.0, 1.0)  # asin's domain
    out: FloatArray = np.degrees(th) - np.degrees(np.arcsin(ratio))
    return out


def accelerate_ball_to_velocity(me: Body, vel_des: FloatArray, p: ServerParams) -> Commands:
    """``accelerateBallToVelocity``: the kick that gives the ball ``vel_des`` if one kick can,
    else a full-power kick that sends it along ``vel_des``' direction."""
    rate = kick_power_rate(me, p)
    acc = vel_des - me.ball_vel
    acc_len = norm(acc)
    power = acc_len / np.maximum(rate, 1e-9)
    exact = (acc_len < p.ball_accel_max) & (power <= p.max_power)
    exact_dir = wrap_deg(np.degrees(direction(acc) - me.body))
    full_dir = wrap_deg(_full_power_direction(me, vel_des, rate) - np.degrees(me.body))
    return Commands.kick(np.where(exact, power, p.max_power), np.where(exact, exact_dir, full_dir))


def freeze_ball(me: Body, p: ServerParams) -> Commands:
    """``freezeBall``: kick against the ball's velocity to stop it; if the stopped ball would
    end up out of reach, kick it to a point 0.7 of the kickable distance from the body."""
    rate = kick_power_rate(me, p)
    speed = norm(me.ball_vel)
    power = np.minimum(speed / np.maximum(rate, 1e-9), p.max_power)
    ang = wrap_deg(np.degrees(direction(me.ball_vel)) + 180.0 - np.degrees(me.body))
    vel = me.ball_vel + polar(rate * power, me.body + np.radians(ang))
    s = norm(vel)
    vel = vel * np.where(s > p.ball_speed_max, p.ball_speed_max / np.maximum(s, 1e-9), 1.0)[:, None]
    ahead = me.pos + me.vel
    stays = norm(me.ball + vel - ahead) < 0.8 * p.kickable_area
    rel = me.ball - ahead
    reach = np.minimum(0.7 * p.kickable_area, norm(rel) - 0.1)
    into = ahead + polar(reach, direction(rel))
    return Commands.kick(power, ang).where(
        stays, accelerate_ball_to_velocity(me, into - me.ball, p)
    )


def kick_ball_close_to_body(
    me: Body, ang: FloatArray, p: ServerParams, ratio: float = CLOSE_KICK_RATIO
) -> Commands:
    """``kickBallCloseToBody``: put the ball at ``ang`` degrees from the body, ``ratio`` of the
    kickable margin from its edge, next cycle; freeze it instead if that needs more than full
    power and the ball moves (the framework's field-edge correction is not needed inside the
    keepaway region)."""
    ahead = me.pos + me.vel
    reach = p.player_size + p.ball_size + p.kickable_margin * ratio
    spot = ahead + polar(np.full(me.n, reach), me.body + np.radians(ang))
    shot = spot - me.ball - me.ball_vel
    power = norm(shot) / np.maximum(kick_power_rate(me, p), 1e-9)
    kick_dir = wrap_deg(np.degrees(direction(shot) - me.body))
    too_hard = power > p.max_power
    kick = Commands.kick(np.minimum(power, p.max_power), kick_dir)
    return freeze_ball(me, p).where(too_hard & (norm(me.ball_vel) > 0.1), kick)


def kick_speed_to_travel(dist: FloatArray, end_speed: float, p: ServerParams) -> FloatArray:
    """``getKickSpeedToTravel``: the speed that brings the ball ``dist`` with ``end_speed`` left.

    For an end speed of (nearly) zero the framework takes the infinite series: the ball covers
    v / (1 - ball_decay) in all, so the speed is ``dist x (1 - ball_decay)``, proportional to the
    distance, and the ball comes to rest at the target (``Geometry::getFirstInfGeomSeries``).
    Otherwise it counts the cycles of decay from the end speed back, rounded to a whole number,
    and returns ``end_speed / ball_decay ** cycles``.
    """
    if end_speed < ZERO_SPEED:
        out: FloatArray = np.asarray(dist, dtype=np.float64) * (1.0 - p.ball_decay)
        return out
    r = 1.0 / p.ball_decay
    temp = dist * (r - 1.0) / end_speed + 1.0
    steps = np.where(temp > 0, np.log(np.maximum(temp, 1e-300)) / math.log(r), -1.0)
    out = end_speed * r ** np.rint(steps)
    return out


def kick_to(
    me: Body, target: FloatArray, end_speed: float, opp_dist: FloatArray, p: ServerParams
) -> Commands:
    """``kickTo``: kick the ball to reach ``target`` with ``end_speed`` left.

    If the speed needed exceeds ball_speed_max: shoot anyway when a full-power kick accelerates
    the ball well, else freeze a well-placed ball, else move the ball in front of the body. If it
    can be reached: shoot if about full power suffices (130 % when an opponent is within 2 m of
    the ball), else move the ball in front of the body first. The framework's check that the ball
    would hit the kicker is left out: players and ball do not collide here.

    Args:
        me: the kickers.
        target: array of shape (n, 2).
        end_speed: the ball's speed on arrival.
        opp_dist: array of shape (n,), distance from the ball to the closest opponent.
        p: the server's parameters.
    """
    traj = target - me.ball
    heading = direction(traj)
    speed = kick_speed_to_travel(norm(traj), end_speed, p)
    size = p.ball_size + p.player_size
    hits = norm(me.pos + me.vel - (me.ball + polar(speed, heading))) < size
    unit = polar(np.ones(me.n), heading)
    rel = me.pos - me.ball
    # The ball's distance to the point of its line nearest the kicker.
    to_proj = np.abs(rel[:, 0] * unit[:, 0] + rel[:, 1] * unit[:, 1])
    speed = np.where(hits, np.where(speed < to_proj, to_proj - size, to_proj + size), speed)
    vel_des = polar(speed, heading)
    rate = kick_power_rate(me, p)
    shoot = accelerate_ball_to_velocity(me, vel_des, p)
    close = kick_ball_close_to_body(me, np.zeros(me.n), p)
    far = norm(vel_des) > p.ball_speed_max
    full = polar(rate * p.max_power, np.radians(_full_power_direction(me, vel_des, rate)))
    good_push = norm(me.ball_vel + full) > WHEN_TO_KICK * p.ball_accel_max
    well_placed = rate > WHEN_TO_KICK * p.kick_power_rate
    too_far = shoot.where(good_push, freeze_ball(me, p).where(well_placed, close))
    power = norm(vel_des - me.ball_vel) / np.maximum(rate, 1e-9)
    enough = (power <= 1.05 * p.max_power) | ((opp_dist < 2.0) & (power <= 1.30 * p.max_power))
    return too_far.where(far, shoot.where(enough, close))


def hold_ball(
    me: Body,
    ratio: float,
    opp: FloatArray,
    opp_body: FloatArray,
    opp_dist: FloatArray,
    p: ServerParams,
) -> Commands:
    """``holdBall(ratio)``: keep the ball close (``ratio`` of the margin from the body); with an
    opponent within 5 m of the ball, keep it 45 degrees away from the line to him on the side he
    is not heading to. A ball already in place (within 0.3 m) and staying so is left alone while
    the player turns toward the opponents' goal.

    The framework checks "in place" against a point ``ratio`` metres away in the direction of the
    kick angle taken as a global direction (in its own team's frame); this is kept as it is.

    Args:
        me: the holders.
        ratio: 0.7 for keepers, 0.3 for takers (the framework's arguments).
        opp: array of shape (n, 2), the opponent closest to the ball.
        opp_body: array of shape (n,), his body angle.
        opp_dist: array of shape (n,), his distance to the ball.
        p: the server's parameters.
    """
    away = direction(me.pos - opp)  # radians, the keepers' frame
    heading = np.where(wrap(opp_body - away) > 0, 1.0, -1.0)
    ang = np.where(
        opp_dist < HOLD_OPPONENT,
        np.degrees(wrap(away - heading * math.radians(45.0) - me.body)),
        0.0,
    )
    spot = me.pos + polar(np.full(me.n, ratio), np.radians(ang) + me.mirror)
    goal = np.stack([GOAL_X * np.cos(me.mirror), np.zeros(me.n)], axis=1)
    turn = turn_body_to_point(me, goal, p)
    stays = norm(me.pos + me.vel - (me.ball + me.ball_vel)) < 0.85 * p.kickable_area
    in_place = (norm(me.ball - spot) < 0.3) & stays
    return turn.where(in_place, kick_ball_close_to_body(me, ang, p, ratio))


def ball_path(ball: FloatArray, vel: FloatArray, p: ServerParams) -> FloatArray:
    """The ball's predicted positions over the next cycles (``predictPosAfterNrCycles``).

    Args:
        ball: array of shape (F, 2).
        vel: array of shape (F, 2).
        p: the server's parameters.

    Returns:
        array of shape (F, INTERCEPT_HORIZON + 1, 2): position after k cycles at index k.
    """
    k = np.arange(INTERCEPT_HORIZON + 1, dtype=np.float64)
    travelled = (1.0 - p.ball_decay**k) / (1.0 - p.ball_decay)
    out: FloatArray = ball[:, None, :] + vel[:, None, :] * travelled[None, :, None]
    return out


def _turn_ratio(dist: FloatArray) -> FloatArray:
    """``predictCommandTurnTowards``: how far off the body line (in kickable distances) a point
    may lie before a mover turns, by its distance (the C++ never reaches its 30 m case)."""
    return np.where(dist > 20.0, 3.0, np.where(dist > 10.0, 2.0, 0.9))


def _needs_turn(
    rel: FloatArray, c: FloatArray, s: FloatArray, dist: FloatArray, p: ServerParams
) -> BoolArray:
    """``predictCommandTurnTowards``' test: the target (at ``rel`` from where the mover will be)
    lies too far off the body line, or behind and farther than 2.5 m.

    Args:
        rel: array of shape (n, 2), the target from the mover's predicted position.
        c: array broadcasting to (n,), the cosine of the body angle.
        s: the sine of the body angle.
        dist: array of shape (n,), the target's distance from the mover now (sets the ratio).
        p: the server's parameters.
    """
    along = rel[:, 0] * c + rel[:, 1] * s
    across = c * rel[:, 1] - s * rel[:, 0]
    behind = (along < 0) & (along**2 + across**2 > DIST_BACK**2)
    out: BoolArray = (np.abs(across) > _turn_ratio(dist) * p.kickable_area) | behind
    return out


def _off_body(rel: FloatArray, body: FloatArray) -> FloatArray:
    """The angle of ``rel`` (shape (n, 2)) off the bodies (shape (n,)), radians in (-pi, pi]."""
    c, s = np.cos(body), np.sin(body)
    out: FloatArray = np.arctan2(c * rel[:, 1] - s * rel[:, 0], rel[:, 0] * c + rel[:, 1] * s)
    return out


def reach_cycles(me: Body, path: FloatArray, p: ServerParams) -> IntArray:
    """Cycles each player needs to have the ball within kicking distance, or horizon + 1.

    The framework's ``predictCommandToInterceptBall`` simulates, for each future ball position,
    the player's turns and dashes toward it; here the same is computed in closed form for all
    positions at once: turns while ``predictCommandTurnTowards`` asks for one (each by the
    moment the speed allows, at most four), then full-power dashes, whose distance after m
    cycles from body speed v0 is a (m - d (1 - d^m) / (1 - d)) / (1 - d) + v0 (1 - d^m) /
    (1 - d) (exact: a full dash's top speed a / (1 - d) = 1.0 m is below player_speed_max).
    Positions farther than any run could cover in time are skipped, and the horizon is
    searched in chunks, so that players who can reach the ball soon are not examined further.

    Args:
        me: the players (n rows).
        path: array of shape (n, K + 1, 2), each row's ball prediction (:func:`ball_path`).
        p: the server's parameters.

    Returns:
        array of shape (n,), the first k at which the ball is reachable (K + 1 if none).
    """
    n, k1 = path.shape[:2]
    first = np.full(n, k1, dtype=np.intp)
    todo = np.arange(n)
    for lo, hi in CHUNKS:
        hi = min(hi, k1)
        if not todo.size or lo >= hi:
            break
        ok = _reachable(me.take(todo), path[todo, lo:hi], lo, p)
        found = ok.any(axis=1)
        first[todo[found]] = lo + ok[found].argmax(axis=1)
        todo = todo[~found]
    return first


def _reachable(me: Body, path: FloatArray, k0: int, p: ServerParams) -> BoolArray:
    """Whether each player can have the ball within kicking distance after k cycles, for k from
    ``k0`` on (see :func:`reach_cycles`).

    Args:
        me: the players (n rows).
        path: array of shape (n, w, 2), the ball after k0, ..., k0 + w - 1 cycles.
        k0: the first horizon.
        p: the server's parameters.

    Returns:
        array of shape (n, w).
    """
    n, k1 = path.shape[:2]
    d = p.player_decay
    power = d ** np.arange(k0 + k1 + 1)  # d^j by table: cheaper than ** on every element
    rolled_by = (1.0 - power) / (1.0 - d)  # distance factor of j cycles of drift or dashing
    horizon = k0 + np.arange(k1)
    a = p.max_power * me.rate
    u = me.unit()
    v_along = me.vel[:, 0] * u[:, 0] + me.vel[:, 1] * u[:, 1]
    from_here = path - me.pos[:, None, :]
    dist = norm(from_here)  # (n, w)
    # No run covers more than a k / (1 - d), nor drifts more than |v| / (1 - d) (counted twice:
    # the drift moves both the dashes' start and the point they are measured from).
    bound = a[:, None] * horizon[None, :] / (1.0 - d) + 2.0 * norm(me.vel)[:, None] / (1.0 - d)
    rows, cols = np.nonzero(dist - p.kickable_area <= bound)
    ks = horizon[cols]
    drift = me.vel[rows] * rolled_by[np.minimum(ks, 4)][:, None]
    rel = from_here[rows, cols] - drift
    here = dist[rows, cols]
    body = me.body[rows].copy()
    speed = norm(me.vel)[rows]
    turns = np.zeros(len(rows), dtype=np.intp)
    active = np.arange(len(rows))
    c, s = u[rows, 0], u[rows, 1]
    for t in range(4):  # only the pairs still turning are recomputed
        if t:
            c, s = np.cos(body[active]), np.sin(body[active])
        need = _needs_turn(rel[active], c, s, here[active], p)
        active = active[need]
        if not active.size:
            break
        sp = speed[active] * d**t
        moment = turn_moment(np.degrees(_off_body(rel[active], body[active])), sp, p)
        body[active] += np.radians(moment) / (1.0 + p.inertia_moment * sp)
        turns[active] += 1
    # Body speed and start of the dashes: the player's own for pairs without turns; after j
    # turns the drifted position and the decayed velocity along the new body.
    v0 = v_along[rows]
    gap = here.copy()
    turned = np.flatnonzero(turns)
    if turned.size:
        j = turns[turned]
        vel = me.vel[rows[turned]]
        b = body[turned]
        v0 = v0.copy()
        v0[turned] = power[j] * (vel[:, 0] * np.cos(b) + vel[:, 1] * np.sin(b))
        gap[turned] = norm(from_here[rows[turned], cols[turned]] - vel * rolled_by[j][:, None])
    m = np.maximum(ks - turns, 0)
    covered = a[rows] * (m - d * rolled_by[m]) / (1.0 - d) + v0 * rolled_by[m]
    good = (covered >= gap - p.kickable_area) & (ks >= turns) & (ks > 0)
    ok = np.zeros((n, k1), dtype=bool)
    ok[rows[good], cols[good]] = True
    if k0 == 0:  # now: the ball within the kickable area already
        ok[:, 0] = dist[:, 0] < p.kickable_area
    return ok


def intercept(me: Body, path: FloatArray, reach: IntArray, p: ServerParams) -> Commands:
    """``intercept``: move toward the ball's position at the first cycle the player can reach it
    (``predictCommandToMoveToPos``: turn if ``predictCommandTurnTowards`` asks, else dash to be
    there in that many cycles); within two cycles, stop short at the close-intercept distance
    (player size + ball size + margin / 6, as ``interceptClose`` aims); already rolling to the
    point (within 0.5 m), turn to face the team's forward direction as the framework does.

    Args:
        me: the players (n rows).
        path: array of shape (n, K + 1, 2), their balls' predictions.
        reach: array of shape (n,), from :func:`reach_cycles`.
        p: the server's parameters.
    """
    k1 = path.shape[1]
    k = np.minimum(reach, k1 - 1)
    target = path[np.arange(me.n), k]
    cycles = np.maximum(k, 1)
    ahead = rolled(me, np.minimum(cycles, 4), p)
    rel = target - ahead
    u = me.unit()
    need = _needs_turn(rel, u[:, 0], u[:, 1], norm(target - me.pos), p)
    turn = Commands.turn(turn_moment(np.degrees(_off_body(rel, me.body)), norm(me.vel), p))
    close = np.where(reach < 3, p.player_size + p.ball_size + p.kickable_margin / 6.0, 0.0)
    dash = Commands.dash(power_for_dash(me, target - me.pos, cycles, p, short=close))
    there = norm(ahead - target) < 0.5
    forward = me.pos + polar(np.ones(me.n), me.mirror)
    return turn_body_to_point(me, forward, p).where(there, turn.where(need, dash))
