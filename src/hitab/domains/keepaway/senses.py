"""What each player sees, and what he computes from it: the soccer server's visual sensor and
the keepaway framework's world model, vectorised over fields and observers.

**The sensor** (rcssserver ``src/visualsenderplayer.cpp``, ``QuantizeObservation``, the model
every client before protocol 18 gets, where the focus point is the observer himself). With the
keepaway launch script's 360-degree view (``keepaway.sh``: ``visible_angle=360``) every player
sees every other and the ball; what he sees of an object at true distance ``d`` and direction
``a`` off his view direction is:

- its distance ``Quantize(exp(Quantize(log(d + EPS), quantize_step)), 0.1)`` (quantize_step
  0.1: a step of about 10 % of the distance, rounded to 0.1 m);
- its direction in whole degrees (``Rad2IDegRound``), and for a player his body direction in
  whole degrees too (``serializePlayer``);
- its distance change ``d' x Quantize(dist_chg / d, 0.02)`` and direction change
  ``Quantize(dir_chg, 0.1)`` degrees per cycle, from the object's velocity relative to the
  observer's (``calcVel``), where ``d'`` is the seen distance.

**The world model** (tjpalmer/keepaway ``player/WorldModelUpdate.cc``): an object's global
position is the observer's position plus the seen distance along his view direction plus the
seen direction (``calculateStateBall``, ``calculateStatePlayer``); its velocity comes from the
change information (``calculateVelocityDynamicObject``: dist_chg along the line of sight,
dir_chg x distance across it, plus the observer's own velocity). For the ball, that velocity is
averaged with the one predicted from the previous cycle (the previous estimate times the ball's
decay) when they differ by at most 2 ball_rand |v| in each coordinate; it is set to zero when an
opponent has the ball within his kickable distance and the observer does not (so while a keeper
holds the ball, the takers see it at rest and run at it: this is what keeps them from chasing
the ball's swing round the holder); and it is capped at ball_speed_max when it exceeds
(1 + ball_rand) ball_speed_max.

Simplifications (``docs/keepaway.md`` lists them): every player sees every cycle (the server
sends a see message every 150 ms in the normal view mode, ``send_step``, so in two cycles of
three, and the world model predicts in between); the view direction is the body direction (the
framework turns the neck to the ball; a direction is rounded to whole degrees relative to the
neck either way); a player's own position, velocity and body direction are exact (the framework
localises itself from the flags, which are seen with quantize_step_l 0.01, and from sense_body);
seen players always carry velocity and body information (the server drops it with a probability
that grows from 0 at 20 m, unum_far_length, to 1 at 40 m, which only the far corners of the
region reach); the ball's velocity is not averaged in a cycle after a kick in the field (the
framework's kicker predicts his own kick's effect and averages with that).

With every sensor step 0 (:meth:`ServerParams.exact_senses`), players see the true state (the
world model's rules for the ball's velocity still apply: they are the framework's, not noise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hitab.domains.keepaway.physics import (
    EPS,
    BoolArray,
    ServerParams,
    direction,
    norm,
    polar,
    wrap,
)
from hitab.domains.keepaway.skills import Body, ball_path, reach_cycles
from hitab.model.features import FloatArray, IntArray
from hitab.runtime.jit import unavailable

KEEPERS, PLAYERS = 3, 5
"""Players per field: slots 0-2 are the keepers, 3-4 the takers."""
SEEN_DIST_STEP = 0.1
"""``calcDistImpl``: a seen distance is finally rounded to 0.1 m."""


@dataclass(frozen=True)
class View:
    """What every player of every field sees (one cycle).

    Attributes:
        pos: array of shape (F, 5, 5, 2): ``pos[f, o, j]`` is where observer ``o`` sees player
            ``j`` (his own position when ``j == o``).
        vel: array of shape (F, 5, 5, 2), the velocities he sees.
        body: array of shape (F, 5, 5), the body directions he sees (radians).
        ball: array of shape (F, 5, 2), where each observer sees the ball.
        ball_vel: array of shape (F, 5, 2), the ball's velocity as his world model has it.
        ball_dist: array of shape (F, 5), the ball's seen distance.
    """

    pos: FloatArray
    vel: FloatArray
    body: FloatArray
    ball: FloatArray
    ball_vel: FloatArray
    ball_dist: FloatArray


def quantize(v: FloatArray, q: float) -> FloatArray:
    """``Quantize`` (``src/utility.h``): ``v`` rounded to a multiple of ``q`` (``v`` if
    ``q`` is below EPS)."""
    if q < EPS:
        return v
    out: FloatArray = np.rint(v / q) * q
    return out


def seen_distance(d: FloatArray, p: ServerParams) -> FloatArray:
    """The distance a player sees an object at true distance ``d`` (see the module docstring)."""
    if p.quantize_step < EPS:
        return d
    return quantize(np.exp(quantize(np.log(d + EPS), p.quantize_step)), SEEN_DIST_STEP)


def look(
    pos: FloatArray,
    vel: FloatArray,
    body: FloatArray,
    ball: FloatArray,
    ball_vel: FloatArray,
    p: ServerParams,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """The seen positions, velocities (from change information) and body directions of the
    players and the ball, for every observer: the sensor and the world model's reading, before
    the rules for the ball's velocity (:func:`view`).

    Args:
        pos: array of shape (F, 5, 2), the players' true positions.
        vel: array of shape (F, 5, 2).
        body: array of shape (F, 5).
        ball: array of shape (F, 2).
        ball_vel: array of shape (F, 2).
        p: the server's parameters.

    Returns:
        positions (F, 5, 6, 2) (objects 0-4 the players, 5 the ball), velocities (F, 5, 6, 2),
        body directions (F, 5, 5), the seen distances (F, 5, 6), and the true positions and
        velocities of the six objects (F, 6, 2) each.
    """
    n = pos.shape[0]
    objects = np.concatenate([pos, ball[:, None, :]], axis=1)  # (F, 6, 2)
    speeds = np.concatenate([vel, ball_vel[:, None, :]], axis=1)
    if p.senses_exact:
        seen = np.broadcast_to(objects[:, None], (n, PLAYERS, PLAYERS + 1, 2))
        seen_vel = np.broadcast_to(speeds[:, None], seen.shape)
        seen_body = np.broadcast_to(body[:, None, :], (n, PLAYERS, PLAYERS))
        dist = norm(objects[:, None, :, :] - pos[:, :, None, :])
        return seen, seen_vel, seen_body, dist, objects, speeds
    me = pos[:, :, None, :]  # (F, 5, 1, 2)
    view_dir = body[:, :, None]  # the neck is taken along the body
    rel = objects[:, None, :, :] - me  # (F, 5, 6, 2)
    d = norm(rel)
    qd = seen_distance(d, p)
    off = np.degrees(wrap(direction(rel) - view_dir))
    q_off = np.radians(quantize(off, p.direction_step))
    seen_dir = view_dir + q_off
    seen = me + polar(qd, seen_dir)
    # Change information (calcVel) and the framework's velocity from it.
    away = d > 0
    safe = np.where(away, d, 1.0)
    e = rel / safe[..., None]
    v_rel = speeds[:, None, :, :] - vel[:, :, None, :]
    dist_chg = v_rel[..., 0] * e[..., 0] + v_rel[..., 1] * e[..., 1]
    dir_chg = np.degrees((v_rel[..., 1] * e[..., 0] - v_rel[..., 0] * e[..., 1]) / safe)
    dir_chg = quantize(dir_chg, p.dir_change_step)
    dist_chg = qd * quantize(dist_chg / safe, p.dist_change_step)
    dist_chg = np.where(away, dist_chg, 0.0)
    dir_chg = np.where(away, dir_chg, 0.0)
    across = np.radians(dir_chg) * qd
    c, s = np.cos(seen_dir), np.sin(seen_dir)
    seen_vel = vel[:, :, None, :] + np.stack(
        [dist_chg * c - across * s, dist_chg * s + across * c], axis=-1
    )
    seen_body = view_dir + np.radians(
        quantize(np.degrees(wrap(body[:, None, :] - view_dir)), p.direction_step)
    )
    # An observer knows his own state exactly.
    own = np.arange(PLAYERS)
    seen[:, own, own] = pos
    seen_vel[:, own, own] = vel
    seen_body[:, own, own] = body
    qd[:, own, own] = 0.0
    return seen, seen_vel, wrap(seen_body), qd, objects, speeds


def view(
    pos: FloatArray,
    vel: FloatArray,
    body: FloatArray,
    ball: FloatArray,
    ball_vel: FloatArray,
    prior: FloatArray | None,
    p: ServerParams,
    held_at_rest: bool = True,
) -> View:
    """Every player's view of his field (see the module docstring).

    Args:
        pos, vel, body, ball, ball_vel: the true state (shapes as in :func:`look`).
        prior: array of shape (F, 5, 2), each observer's estimate of the ball's velocity in
            the previous cycle, decayed by one cycle (his prediction for now), with NaN where
            there is none to average with (a reset, a kick, the first cycle).
        p: the server's parameters.
        held_at_rest: the world model's rule that a ball an opponent has within kickable
            distance is at rest (False only for the experiment's ablation).
    """
    seen, seen_vel, seen_body, dist, _, _ = look(pos, vel, body, ball, ball_vel, p)
    players = np.ascontiguousarray(seen[:, :, :PLAYERS])
    ball_seen = seen[:, :, PLAYERS]
    est = np.array(seen_vel[:, :, PLAYERS])
    if prior is not None and not p.senses_exact:
        # Averaged with the prediction when no big change (kick, collision) is seen.
        limit = 2.0 * p.ball_rand * norm(prior)
        close = np.all(np.abs(est - prior) <= limit[..., None], axis=-1)
        est = np.where(close[..., None], (est + prior) / 2.0, est)
    # An opponent with the ball within his kickable distance (and not me): the ball is at rest.
    ball_gap = norm(players - ball_seen[:, :, None, :])  # (F, 5, 5)
    team = np.arange(PLAYERS) < KEEPERS
    opponent = team[:, None] != team[None, :]  # (observer, player)
    area = p.kickable_area
    held = (np.where(opponent[None], ball_gap, np.inf) < area).any(axis=2)
    mine = dist[:, :, PLAYERS]
    if held_at_rest:
        est = np.where((held & (mine > area))[..., None], 0.0, est)
    speed = norm(est)
    too_fast = speed > (1.0 + p.ball_rand) * p.ball_speed_max
    est = np.where(
        too_fast[..., None], est * (p.ball_speed_max / np.maximum(speed, EPS))[..., None], est
    )
    return View(
        pos=players,
        vel=np.ascontiguousarray(seen_vel[:, :, :PLAYERS]),
        body=np.ascontiguousarray(seen_body),
        ball=np.ascontiguousarray(ball_seen),
        ball_vel=est,
        ball_dist=np.ascontiguousarray(mine),
    )


def reach_of(me: Body, path: FloatArray, p: ServerParams) -> IntArray:
    """:func:`~hitab.domains.keepaway.skills.reach_cycles`, compiled when Numba can be used
    (:func:`hitab.domains.keepaway.kernels.reach`: the same cycles, row by row)."""
    if unavailable() is not None:
        return reach_cycles(me, path, p)
    from hitab.domains.keepaway import kernels

    out = np.empty(me.n, dtype=np.intp)
    kernels.reach(
        np.ascontiguousarray(me.pos),
        np.ascontiguousarray(me.vel),
        np.ascontiguousarray(me.body),
        np.ascontiguousarray(me.rate),
        np.ascontiguousarray(path),
        p.player_decay,
        p.kickable_area,
        p.max_power,
        p.inertia_moment,
        p.max_moment,
        out,
    )
    return out


@dataclass(frozen=True)
class Derived:
    """What players and features compute from one cycle's view, once (arrays per field).

    Attributes:
        view: what every player sees (:class:`View`).
        dist_ball: array of shape (F, 5), each player's seen distance to the ball.
        kickable: array of shape (F, 5), the ball within the player's kickable distance as he
            sees it (``WorldModel::isBallKickable``: strictly closer than 1.085 m).
        near: array of shape (F, 5, 5): ``near[f, o, j]``, player ``j``'s distance to the ball
            as observer ``o`` sees them.
        path: array of shape (F, 5, K + 1, 2), the ball's predicted positions as each player's
            world model has it.
        reach: array of shape (F, 5), cycles each player needs to reach the ball along his
            path.
        seen_reach: array of shape (F, 3, 3): ``seen_reach[f, o, j]``, cycles keeper ``o``
            expects keeper ``j`` to need (``j``'s seen state along ``o``'s path).
        fastest: array of shape (F, 3), for each keeper the keeper slot he expects to reach
            the ball first (first on ties).
        mates: array of shape (F, 3, 2), for each keeper the other keepers' slots, nearest
            first (as he sees them).
        takers: array of shape (F, 3, 2), for each keeper the takers' slots (3, 4), nearest
            first.
    """

    view: View
    dist_ball: FloatArray
    kickable: BoolArray
    near: FloatArray
    path: FloatArray
    reach: IntArray
    seen_reach: IntArray
    fastest: IntArray
    mates: IntArray
    takers: IntArray


def derive(v: View, rate: FloatArray, mirror: FloatArray, p: ServerParams) -> Derived:
    """The derived quantities of one cycle from its view.

    Args:
        v: the view.
        rate: array of shape (5,), the players' dash power rates by slot.
        mirror: array of shape (5,), 0 for keepers and pi for takers (:class:`Body`).
        p: the server's parameters.
    """
    f = v.pos.shape[0]
    slots = np.arange(PLAYERS)
    path = ball_path(v.ball.reshape(-1, 2), v.ball_vel.reshape(-1, 2), p).reshape(f, PLAYERS, -1, 2)
    k1 = path.shape[2]
    # Rows: each player himself (5 per field), then each keeper's view of his two teammates.
    o_idx = np.concatenate([slots, np.repeat(np.arange(KEEPERS), KEEPERS - 1)])
    others = np.array([[1, 2], [0, 2], [0, 1]])
    j_idx = np.concatenate([slots, others.ravel()])
    r = len(o_idx)
    me = Body(
        pos=v.pos[:, o_idx, j_idx].reshape(-1, 2),
        vel=v.vel[:, o_idx, j_idx].reshape(-1, 2),
        body=v.body[:, o_idx, j_idx].reshape(-1),
        rate=np.tile(rate[j_idx], f),
        ball=v.ball[:, o_idx].reshape(-1, 2),
        ball_vel=v.ball_vel[:, o_idx].reshape(-1, 2),
        mirror=np.tile(mirror[j_idx], f),
    )
    cycles = reach_of(me, path[:, o_idx].reshape(f * r, k1, 2), p).reshape(f, r)
    reach = cycles[:, :PLAYERS]
    seen_reach = np.empty((f, KEEPERS, KEEPERS), dtype=np.intp)
    seen_reach[:, slots[:KEEPERS], slots[:KEEPERS]] = reach[:, :KEEPERS]
    rest = cycles[:, PLAYERS:].reshape(f, KEEPERS, KEEPERS - 1)
    for q in range(KEEPERS - 1):
        seen_reach[:, np.arange(KEEPERS), others[:, q]] = rest[:, :, q]
    near = norm(v.pos - v.ball[:, :, None, :])
    dist_ball = v.ball_dist
    kp = v.pos[:, :KEEPERS]  # (F, 3 observers, 5, 2)
    me_pos = kp[:, np.arange(KEEPERS), np.arange(KEEPERS)]  # (F, 3, 2)
    gap = norm(kp - me_pos[:, :, None, :])  # (F, 3, 5)
    mate_gap = np.take_along_axis(gap[:, :, :KEEPERS], others[None], axis=2)
    order = np.argsort(mate_gap, axis=2, kind="stable")
    mates = np.take_along_axis(np.broadcast_to(others, (f, KEEPERS, 2)), order, axis=2)
    takers = np.argsort(gap[:, :, KEEPERS:], axis=2, kind="stable") + KEEPERS
    return Derived(
        view=v,
        dist_ball=dist_ball,
        kickable=dist_ball < p.kickable_area,
        near=near,
        path=path,
        reach=reach,
        seen_reach=seen_reach,
        fastest=np.argmin(seen_reach, axis=2).astype(np.intp),
        mates=mates.astype(np.intp),
        takers=takers.astype(np.intp),
    )


__all__ = ["Derived", "View", "derive", "look", "quantize", "reach_of", "seen_distance", "view"]
