"""The soccer server's models for keepaway, vectorised: its constants, commands, kicks, turns,
dashes, movement with noise, and collisions between players.

Everything here follows rcssserver (the sources are cited per constant in
:class:`ServerParams` and per model in each function; ``docs/keepaway.md`` has the table). The
version followed is the server's current one (the constants of rcssserver 19, as in
``src/serverparam.cpp``): ball_speed_max 3.0 (since 12), player_speed_max 1.05 (since 13),
movement noise drawn in polar form (since 12), kick noise kick_rand 0.1 (since 12). Dashes use the
classic single-leg model (power in [-100, 100] along the body, no side dashes), which is the
model every keepaway client of the benchmark was written for; stamina is off (the keepaway
launch script sets stamina_inc_max 3500, so players never tire). What the players see (the
server's quantisation of seen distances and directions) is :mod:`hitab.domains.keepaway.senses`;
its parameters are here with the others.

Angles: bodies are in radians in [-pi, pi); commands carry the server's units (a turn's moment
and a kick's direction in degrees relative to the body, powers in [-100, 100]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.model.features import FloatArray
from hitab.runtime.jit import unavailable

NONE, DASH, TURN, KICK = 0, 1, 2, 3
"""Command kinds: one body command per player per cycle, as the server allows."""
EPS = 1.0e-10
"""The server's small distance (``src/utility.h``), added when overlapping players are parted."""
COLLISION_LOOPS = 10
"""``Stadium::collisions`` repeats the push-apart at most this many times."""

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class ServerParams:
    """The soccer server's parameters that keepaway depends on (rcssserver ``src/serverparam.cpp``
    unless stated). Tests pass zero noise to check updates by hand (:meth:`quiet`).

    Attributes:
        ball_size: BALL_SIZE, m.
        ball_decay: BALL_DECAY, the ball keeps this fraction of its speed each cycle.
        ball_rand: BALL_RAND, movement noise of the ball.
        ball_speed_max: BALL_SPEED_MAX, m per cycle (3.0 since 12.0, 2.7 before).
        ball_accel_max: BALL_ACCEL_MAX, m per cycle squared.
        player_size: PLAYER_SIZE, m.
        player_decay: PLAYER_DECAY.
        player_rand: PLAYER_RAND, movement and turn noise of players.
        player_speed_max: PLAYER_SPEED_MAX, m per cycle (1.05 since 13.0, 1.2 before).
        player_accel_max: PLAYER_ACCEL_MAX.
        dash_power_rate: DASHPOWERRATE.
        kick_power_rate: KICKPOWERRATE.
        kickable_margin: KICKABLE_MARGIN, m.
        kick_rand: KICK_RAND (0.1 since 12.0, 0 before).
        inertia_moment: IMPARAM, how much speed damps a turn.
        max_power: MAXPOWER (MINPOWER is its negative).
        max_moment: MAXMOMENT, degrees (MINMOMENT is its negative).
        region_length: KEEPAWAY_LENGTH, m (the region's x extent).
        region_width: KEEPAWAY_WIDTH, m.
        turnover_time: KeepawayRef::TURNOVER_TIME (``src/referee.cpp``), cycles.
        cycle_seconds: SIMULATOR_STEP_INTERVAL_MSEC / 1000.
        quantize_step: DIST_QSTEP, the step of the logarithm of seen distances to moving
            objects (``src/visualsenderplayer.cpp`` QuantizeObservation::calcDist; 0: exact).
        direction_step: degrees; seen directions (and body directions) are whole degrees
            (``src/visualsenderplayer.h`` Rad2IDegRound, protocol 7 on; 0: exact).
        dist_change_step: the step of a seen object's distance change as a fraction of its
            distance (``QuantizeObservation::calcVel``: Quantize(dist_chg / dist, 0.02); 0: exact).
        dir_change_step: degrees per cycle, the step of its direction change (``src/player.h``
            Player::dirQStep: 0.1 x the view width's noise term, 1.0; 0: exact).
    """

    ball_size: float = 0.085
    ball_decay: float = 0.94
    ball_rand: float = 0.05
    ball_speed_max: float = 3.0
    ball_accel_max: float = 2.7
    player_size: float = 0.3
    player_decay: float = 0.4
    player_rand: float = 0.1
    player_speed_max: float = 1.05
    player_accel_max: float = 1.0
    dash_power_rate: float = 0.006
    kick_power_rate: float = 0.027
    kickable_margin: float = 0.7
    kick_rand: float = 0.1
    inertia_moment: float = 5.0
    max_power: float = 100.0
    max_moment: float = 180.0
    region_length: float = 20.0
    region_width: float = 20.0
    turnover_time: int = 4
    cycle_seconds: float = 0.1
    quantize_step: float = 0.1
    direction_step: float = 1.0
    dist_change_step: float = 0.02
    dir_change_step: float = 0.1

    def __post_init__(self) -> None:
        noise = (
            "ball_rand",
            "player_rand",
            "kick_rand",
            "quantize_step",
            "direction_step",
            "dist_change_step",
            "dir_change_step",
        )
        for name in noise:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise HitabError(f"ServerParams.{name} must be a number >= 0, got {value!r}")

    @property
    def kickable_area(self) -> float:
        """``Player::kickableArea``: player size + ball size + kickable margin (1.085 m)."""
        return self.player_size + self.ball_size + self.kickable_margin

    @property
    def senses_exact(self) -> bool:
        """Whether players see the world exactly (every sensor step is 0)."""
        return not (
            self.quantize_step
            or self.direction_step
            or self.dist_change_step
            or self.dir_change_step
        )

    def quiet(self) -> ServerParams:
        """The same parameters without any noise, of actions or of sensors (for tests
        computed by hand, and the experiment's ablation)."""
        return replace(self.exact_senses(), ball_rand=0.0, player_rand=0.0, kick_rand=0.0)

    def exact_senses(self) -> ServerParams:
        """The same parameters with the sensors' quantisation removed (the actions' noise
        kept): players see the true state."""
        return replace(
            self, quantize_step=0.0, direction_step=0.0, dist_change_step=0.0, dir_change_step=0.0
        )


def wrap(angle: FloatArray) -> FloatArray:
    """Angles in radians brought into [-pi, pi)."""
    out: FloatArray = np.mod(angle + math.pi, 2 * math.pi) - math.pi
    return out


def wrap_deg(angle: FloatArray) -> FloatArray:
    """Angles in degrees brought into [-180, 180)."""
    out: FloatArray = np.mod(angle + 180.0, 360.0) - 180.0
    return out


def norm(v: FloatArray) -> FloatArray:
    """Lengths of the vectors in the last axis: shape ``v.shape[:-1]``."""
    out: FloatArray = np.sqrt(v[..., 0] ** 2 + v[..., 1] ** 2)
    return out


def direction(v: FloatArray) -> FloatArray:
    """Directions of the vectors in the last axis, radians in (-pi, pi]."""
    out: FloatArray = np.arctan2(v[..., 1], v[..., 0])
    return out


def polar(length: FloatArray, angle: FloatArray) -> FloatArray:
    """Vectors of the given lengths and directions (radians): shape ``length.shape + (2,)``."""
    return np.stack([length * np.cos(angle), length * np.sin(angle)], axis=-1)


def movement_noise(vel: FloatArray, rand: float, u_r: FloatArray, u_th: FloatArray) -> FloatArray:
    """``MPObject::noise``: a vector of length U(0, rand |vel|) in a uniform direction.

    Args:
        vel: array of shape (..., 2), the velocity after this cycle's acceleration.
        rand: the object's noise parameter (ball_rand or player_rand).
        u_r: array of shape (...,), uniforms in [0, 1) for the length.
        u_th: array of shape (...,), uniforms in [0, 1) for the direction.
    """
    return polar(u_r * rand * norm(vel), (2.0 * u_th - 1.0) * math.pi)


def turn(
    body: FloatArray, speed: FloatArray, moment: FloatArray, u: FloatArray, p: ServerParams
) -> FloatArray:
    """``Player::turn``: the body turns by (1 + U(-rand, rand)) moment / (1 + inertia * speed).

    Args:
        body: array of shape (n,), body angles (radians).
        speed: array of shape (n,), the players' speeds when the command is executed.
        moment: array of shape (n,), the commanded moments in degrees (clipped to +/-180).
        u: array of shape (n,), uniforms in [0, 1) for the noise.
        p: the server's parameters.

    Returns:
        array of shape (n,), the new body angles.
    """
    m = np.radians(np.clip(moment, -p.max_moment, p.max_moment))
    noise = 1.0 + (2.0 * u - 1.0) * p.player_rand
    return wrap(body + noise * m / (1.0 + p.inertia_moment * speed))


def dash_accel(
    body: FloatArray, power: FloatArray, rate: FloatArray, p: ServerParams
) -> FloatArray:
    """The classic dash: an acceleration of power * dash_power_rate * effort along the body.

    Effort is 1 (stamina is off). A negative power accelerates backwards.

    Args:
        body: array of shape (n,), body angles.
        power: array of shape (n,), commanded powers (clipped to [-100, 100]).
        rate: array of shape (n,), each player's dash power rate (a slowed taker's is smaller).
        p: the server's parameters.

    Returns:
        array of shape (n, 2).
    """
    return polar(np.clip(power, -p.max_power, p.max_power) * rate, body)


def kick_accel(
    kicker: FloatArray,
    body: FloatArray,
    ball: FloatArray,
    ball_vel: FloatArray,
    power: FloatArray,
    kick_dir: FloatArray,
    u_r: FloatArray,
    u_th: FloatArray,
    p: ServerParams,
) -> tuple[FloatArray, BoolArray]:
    """``Player::kick``: the acceleration each kick gives the ball, and whether it happened.

    The effective power is power * kick_power_rate * (1 - 0.25 dir_diff / 180 - 0.25 dist /
    kickable_margin), where dir_diff is the ball's angle from the body (degrees) and dist the gap
    between the player's and the ball's edges. The kick noise (since 12.0) has length
    U(0, kick_rand * power / 100 * (pos_rate + speed_rate)) in a uniform direction, with
    pos_rate = 0.5 + 0.25 (dir_diff / 180 + dist / kickable_margin) and speed_rate = 0.5 + 0.5
    |ball velocity| / (ball_speed_max * ball_decay). A kick fails when the ball is farther than
    the kickable area.

    Args:
        kicker: array of shape (n, 2), the kickers' positions.
        body: array of shape (n,), their body angles.
        ball: array of shape (n, 2), the ball's position in each kicker's field.
        ball_vel: array of shape (n, 2), its velocity.
        power: array of shape (n,), commanded powers (clipped to [-100, 100]).
        kick_dir: array of shape (n,), directions relative to the body, degrees.
        u_r: array of shape (n,), uniforms for the noise's length.
        u_th: array of shape (n,), uniforms for its direction.
        p: the server's parameters.

    Returns:
        the accelerations, array of shape (n, 2) (zero for failed kicks), and whether each kick
        happened, array of shape (n,).
    """
    rel = ball - kicker
    d = norm(rel)
    ok = d <= p.kickable_area
    power = np.clip(power, -p.max_power, p.max_power)
    dir_diff = np.abs(wrap(direction(rel) - body)) / math.pi  # fraction of 180 degrees
    gap = d - p.player_size - p.ball_size
    eff = power * p.kick_power_rate * (1.0 - 0.25 * dir_diff - 0.25 * gap / p.kickable_margin)
    accel = polar(eff, body + np.radians(np.clip(kick_dir, -p.max_moment, p.max_moment)))
    if p.kick_rand > 0:
        pos_rate = 0.5 + 0.25 * (dir_diff + gap / p.kickable_margin)
        speed_rate = 0.5 + 0.5 * norm(ball_vel) / (p.ball_speed_max * p.ball_decay)
        max_rand = p.kick_rand * np.abs(power) / p.max_power * (pos_rate + speed_rate)
        accel = accel + polar(u_r * max_rand, (2.0 * u_th - 1.0) * math.pi)
    return np.where(ok[:, None], accel, 0.0), ok


def move(
    pos: FloatArray,
    vel: FloatArray,
    accel: FloatArray,
    *,
    decay: float,
    rand: float,
    speed_max: float,
    accel_max: float,
    u_r: FloatArray,
    u_th: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """``MPObject::_inc``: one cycle of movement of balls or players.

    An acceleration is clipped to ``accel_max``, added to the velocity, and the result clipped
    to ``speed_max`` (the server clips only when there is an acceleration); then the noise is
    added (its size from that velocity), the object moves by the velocity, and the velocity
    decays. Wind is off and goal posts are far from the keepaway region, so neither is modelled.

    Args:
        pos: array of shape (n, 2).
        vel: array of shape (n, 2).
        accel: array of shape (n, 2), this cycle's summed accelerations.
        decay: ball_decay or player_decay.
        rand: ball_rand or player_rand.
        speed_max: ball_speed_max or player_speed_max.
        accel_max: ball_accel_max or player_accel_max.
        u_r: array of shape (n,), uniforms for the noise's length.
        u_th: array of shape (n,), uniforms for its direction.

    Returns:
        the new positions and velocities, arrays of shape (n, 2).
    """
    a = norm(accel)
    pushed = a > 0
    accel = accel * np.where(a > accel_max, accel_max / np.maximum(a, 1e-300), 1.0)[:, None]
    u = vel + accel
    s = norm(u)
    u = u * np.where(pushed & (s > speed_max), speed_max / np.maximum(s, 1e-300), 1.0)[:, None]
    if rand > 0:
        u = u + movement_noise(u, rand, u_r, u_th)
    return pos + u, u * decay


def _pairs(k: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    i, j = np.triu_indices(k, 1)
    return i.astype(np.intp), j.astype(np.intp)


def collide(
    pos: FloatArray, vel: FloatArray, sizes: FloatArray, u: FloatArray
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """``Stadium::collisions``: overlapping objects (players, and the ball when it is among
    them) are pushed apart, repeatedly.

    For each overlapping pair (closer than the sum of their radii), both move to the points at
    (size_a + size_b) / 2 + EPS from their midpoint along the line through them (a random line
    when they coincide: ``calcCollisionPos``; the ball and a player are parted the same way in
    play-on, ``calcBallCollisionPos``); an object in several overlaps moves to the mean of its
    points (``MPObject::moveToCollisionPos``). This repeats until nothing overlaps, at most 10
    times; then every object that collided has its velocity multiplied by -0.1
    (``MPObject::updateCollisionVel``). Compiled when Numba can be used
    (:func:`hitab.domains.keepaway.kernels.collide`: the same sums in the same order).

    Args:
        pos: array of shape (F, k, 2), the objects of each field.
        vel: array of shape (F, k, 2).
        sizes: array of shape (k,), their radii.
        u: array of shape (F, k * (k - 1) / 2), uniforms for the pair lines of coinciding
            objects.

    Returns:
        the new positions and velocities, and which objects collided (shape (F, k)).
    """
    pos, vel = np.array(pos, dtype=np.float64), np.array(vel, dtype=np.float64)
    if unavailable() is None:
        from hitab.domains.keepaway import kernels

        hit = kernels.collide(
            pos, vel, np.asarray(sizes, dtype=np.float64), u, EPS, COLLISION_LOOPS
        )
        return pos, vel, hit
    return collide_numpy(pos, vel, sizes, u)


def collide_numpy(
    pos: FloatArray, vel: FloatArray, sizes: FloatArray, u: FloatArray
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """:func:`collide` in numpy (the fields vectorised, the pairs in order)."""
    n_fields, k = pos.shape[:2]
    i, j = _pairs(k)
    reach = (sizes[i] + sizes[j]) ** 2  # (P,)
    part = (sizes[i] + sizes[j]) / 2.0 + EPS
    collided = np.zeros((n_fields, k), dtype=bool)
    pos = pos.copy()
    fields = np.arange(n_fields)
    for _ in range(COLLISION_LOOPS):
        here = pos[fields]
        gap = here[:, i] - here[:, j]  # (m, P, 2)
        hit = gap[..., 0] ** 2 + gap[..., 1] ** 2 < reach
        some = hit.any(axis=1)
        if not some.any():
            break
        # Only the fields with an overlap are pushed apart (and looked at again).
        fields, here, gap, hit = fields[some], here[some], gap[some], hit[some]
        mid = (here[:, i] + here[:, j]) / 2.0
        r = np.sqrt(gap[..., 0] * gap[..., 0] + gap[..., 1] * gap[..., 1])
        angle = (2.0 * u[fields] - 1.0) * math.pi
        random_line = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        unit = np.where((r < EPS)[..., None], random_line, gap / np.maximum(r, EPS)[..., None])
        offset = unit * part[None, :, None]
        total = np.zeros((len(fields), k, 2))
        count = np.zeros((len(fields), k))
        for q in range(len(i)):  # in the pairs' order, as the compiled form sums them
            h = hit[:, q]
            total[h, i[q]] += mid[h, q] + offset[h, q]
            total[h, j[q]] += mid[h, q] - offset[h, q]
            count[h, i[q]] += 1.0
            count[h, j[q]] += 1.0
        moved = count > 0
        pos[fields] = np.where(moved[..., None], total / np.maximum(count, 1.0)[..., None], here)
        collided[fields] |= moved
    vel = np.where(collided[..., None], vel * -0.1, vel)
    return pos, vel, collided
