"""Keepers' choices that read the whole field: where to get open, and whom to pass to.

- :func:`get_open`: the framework's ``getOpenForPassFromInRectangle`` (tjpalmer/keepaway
  ``player/BasicPlayer.cc``): of a 5 x 5 grid over the region less a 15 % border, the point with
  the least congestion (the sum of 1/distance to every other player) among those whose pass line
  from where the ball will be received has no taker in a cone of half-width 0.3 per metre; move
  there, or face the ball once within 1.5 m.
- :func:`get_open_field`: decomposition A's GetOpen (dissertation line 1397): away from the
  teammates along a potential field, kept within 10 m of the region's centre.
- :func:`openness` and :func:`subtended`: the hand-coded policy's pass scores and decomposition
  A's "most open" angle.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hitab.domains.keepaway.physics import BoolArray, direction, norm, wrap
from hitab.domains.keepaway.skills import (
    INTERCEPT_HORIZON,
    Commands,
    move_to_pos,
    turn_body_to_point,
)
from hitab.model.features import FloatArray, IntArray
from hitab.runtime.jit import unavailable

if TYPE_CHECKING:  # the world imports the skills; these helpers only read a world
    from hitab.domains.keepaway.world import Keepaway

GRID = 5
"""``leastCongestedPointForPassInRectangle``: 5 x 5 candidate points."""
BORDER = 0.15
"""The grid leaves a 15 % border on each side of the region."""
CONE = 0.3
"""A candidate is dropped if a taker is in the pass line's cone of half-width 0.3 per metre."""
BUFFER = 1.5
"""``getOpenForPassFromInRectangle``: within this distance of the point, face the ball instead."""
FIELD_RADIUS = 10.0
"""Decomposition A's GetOpen stays within this distance of the region's centre."""
FIELD_STEP = 3.0
"""How far ahead along the potential field decomposition A's GetOpen aims each cycle."""
DIST_WEIGHT = 4.0
"""``HandCodedAgent::handCoded``: a teammate's score is 4 x min taker distance + min angle."""


def grid_points(length: float, width: float) -> FloatArray:
    """The candidate points, in the framework's order (x outer, y inner): shape (25, 2)."""
    xs = np.linspace(-length / 2 * (1 - 2 * BORDER), length / 2 * (1 - 2 * BORDER), GRID)
    ys = np.linspace(-width / 2 * (1 - 2 * BORDER), width / 2 * (1 - 2 * BORDER), GRID)
    return np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)


def _in_cone(start: FloatArray, end: FloatArray, obj: FloatArray) -> BoolArray:
    """``getNrInSetInCone`` per (row, point, object): ``obj`` in the cone from start to end.

    Shapes: start (n, 1, 1, 2), end (1, P, 1, 2), obj (n, 1, k, 2); result (n, P, k).
    """
    seg = end - start
    length2 = np.maximum(seg[..., 0] ** 2 + seg[..., 1] ** 2, 1e-12)
    rel = obj - start
    t = (rel[..., 0] * seg[..., 0] + rel[..., 1] * seg[..., 1]) / length2
    on_line = start + t[..., None] * seg
    perp = norm(obj - on_line)
    along = norm(on_line - start)
    out: BoolArray = (perp < CONE * along) & (t >= 0) & (t <= 1) & (norm(rel) < np.sqrt(length2))
    return out


def open_point(players: FloatArray, own: IntArray, start: FloatArray, grid: FloatArray) -> IntArray:
    """GetOpen's grid point for each row, -1 if every point's pass line is blocked; compiled
    when Numba can be used (:func:`hitab.domains.keepaway.kernels.open_points`, the same
    arithmetic).

    Args:
        players: array of shape (n, 5, 2), where each row's agent sees the players.
        own: array of shape (n,), each row's own slot.
        start: array of shape (n, 2), where the pass would come from.
        grid: array of shape (P, 2), the candidate points (:func:`grid_points`).
    """
    if unavailable() is None:
        from hitab.domains.keepaway import kernels

        out = np.empty(len(players), dtype=np.intp)
        kernels.open_points(
            np.ascontiguousarray(players, dtype=np.float64),
            np.ascontiguousarray(own, dtype=np.intp),
            np.ascontiguousarray(start, dtype=np.float64),
            grid,
            CONE,
            out,
        )
        return out
    return open_point_numpy(players, own, start, grid)


def open_point_numpy(
    players: FloatArray, own: IntArray, start: FloatArray, grid: FloatArray
) -> IntArray:
    """:func:`open_point` in numpy."""
    n = np.arange(len(players))
    gap = norm(players[:, None, :, :] - grid[None, :, None, :])  # (n, P, 5)
    share = np.where(gap > 0, 1.0 / np.maximum(gap, 1e-12), 0.0)
    congestion = share.sum(axis=2) - share[n, :, own]
    takers = players[:, None, 3:, :]
    cone = _in_cone(start[:, None, None, :], grid[None, :, None, :], takers)
    blocked: BoolArray = np.any(cone, axis=2)
    congestion = np.where(blocked, np.inf, congestion)
    best = np.argmin(congestion, axis=1)
    out: IntArray = np.where(np.isfinite(congestion[n, best]), best, -1)
    return out


def get_open(world: Keepaway, idx: IntArray) -> Commands:
    """The framework's GetOpen for agents ``idx`` (see the module docstring), from what each
    agent sees.

    The pass is expected from where the ball will be when the fastest keeper reaches it
    (``keeperSupport``: the ball's predicted position after that keeper's intercept cycles).
    """
    f, s = world.field_and_slot(idx)
    d = world.derived()
    me = world.keepers(idx)
    p = world.params
    when = np.minimum(d.seen_reach[f, s, d.fastest[f, s]], INTERCEPT_HORIZON)
    start = d.path[f, s, when]  # (n, 2)
    grid = grid_points(p.region_length, p.region_width)
    players = world.seen(idx)  # (n, 5, 2)
    best = open_point(players, s, start, grid)
    target = np.where((best >= 0)[:, None], grid[np.maximum(best, 0)], 0.0)  # none: the centre
    face = turn_body_to_point(me, me.ball, p)
    return face.where(norm(me.pos - target) < BUFFER, move_to_pos(me, target, p))


def get_open_field(world: Keepaway, idx: IntArray) -> Commands:
    """Decomposition A's GetOpen for agents ``idx``: aim :data:`FIELD_STEP` metres along the
    teammates' repulsion (each pushes by 1 / distance), the aim kept within
    :data:`FIELD_RADIUS` of the centre; face the ball once the aim is within 1.5 m."""
    f, s = world.field_and_slot(idx)
    me = world.keepers(idx)
    d = world.derived()
    mates = _mates(world, idx, d.mates[f, s])  # (n, 2, 2)
    away = me.pos[:, None, :] - mates
    dist2 = np.maximum(away[..., 0] ** 2 + away[..., 1] ** 2, 1e-6)
    force = (away / dist2[..., None]).sum(axis=1)
    size = norm(force)
    aim = me.pos + np.where(
        (size > 1e-9)[:, None], force / np.maximum(size, 1e-9)[:, None] * FIELD_STEP, 0.0
    )
    r = norm(aim)
    aim = aim * np.minimum(1.0, FIELD_RADIUS / np.maximum(r, 1e-9))[:, None]
    face = turn_body_to_point(me, me.ball, world.params)
    return face.where(norm(aim - me.pos) < BUFFER, move_to_pos(me, aim, world.params))


def _mates(world: Keepaway, idx: IntArray, slots: IntArray) -> FloatArray:
    """Where agents ``idx`` see the players of ``slots`` (shape (n, k)): shape (n, k, 2)."""
    out: FloatArray = np.take_along_axis(world.seen(idx), slots[:, :, None], axis=1)
    return out


def min_taker_distance(world: Keepaway, idx: IntArray, at: FloatArray) -> FloatArray:
    """For agents ``idx``: the distance from ``at`` (shape (n, 2)) to the nearer taker, as the
    agents see the takers."""
    out: FloatArray = norm(world.seen(idx)[:, 3:] - at[:, None, :]).min(axis=1)
    return out


def min_taker_angle(world: Keepaway, idx: IntArray, at: FloatArray) -> FloatArray:
    """For agents ``idx``: the smallest angle at the agent between ``at`` and a taker, degrees
    (``getAngleBetweenPoints``, the framework's nearest_Opp_ang)."""
    f, s = world.field_and_slot(idx)
    me = world.pos[f, s]
    to = direction(at - me)[:, None]
    takers = direction(world.seen(idx)[:, 3:] - me[:, None, :])
    out: FloatArray = np.degrees(np.abs(wrap(takers - to))).min(axis=1)
    return out


def openness(world: Keepaway, idx: IntArray, at: FloatArray) -> FloatArray:
    """The hand-coded policy's score of a pass to ``at``: 4 x min taker distance + min taker
    angle in degrees (``HandCodedAgent::handCoded``)."""
    return DIST_WEIGHT * min_taker_distance(world, idx, at) + min_taker_angle(world, idx, at)


def subtended(world: Keepaway, idx: IntArray, at: FloatArray) -> FloatArray:
    """Decomposition A's openness of a pass to ``at``: the angle at the passer between ``at``
    and the taker closest to the passer, degrees."""
    f, s = world.field_and_slot(idx)
    me = world.pos[f, s]
    closest = _mates(world, idx, world.derived().takers[f, s, :1])[:, 0]
    out: FloatArray = np.degrees(np.abs(wrap(direction(closest - me) - direction(at - me))))
    return out


def pick_receiver(world: Keepaway, idx: IntArray, score: FloatArray) -> IntArray:
    """The teammate slot with the higher score (the nearer on ties).

    Args:
        world: the world.
        idx: the passers.
        score: array of shape (n, 2), the scores of the nearer and the farther teammate.
    """
    f, s = world.field_and_slot(idx)
    mates = world.derived().mates[f, s]
    out: IntArray = np.where(score[:, 1] > score[:, 0], mates[:, 1], mates[:, 0])
    return out


def state_variables(world: Keepaway, idx: IntArray) -> FloatArray:
    """The framework's 13 state variables of 3 v 2 keepaway from each agent's viewpoint.

    ``WorldModel::keeperStateVars`` (``player/WorldModelKeepaway.cc``) with K1 the agent
    itself (the framework's K1 is the keeper closest to the ball, who is the agent whenever
    it decides), K2 and K3 its teammates by distance, T1 and T2 the takers by distance to it,
    C the region's centre: dist(K1, C); dist(K1, K2), dist(K1, K3); dist(K1, T1),
    dist(K1, T2); dist(K2, C), dist(K3, C); dist(T1, C), dist(T2, C); for K2 and K3 the distance
    to the nearer taker; for K2 and K3 the smallest angle at K1 to a taker, degrees.

    Returns:
        array of shape (len(idx), 13).
    """
    f, s = world.field_and_slot(idx)
    d = world.derived()
    me = world.pos[f, s]
    mates = _mates(world, idx, d.mates[f, s])  # (n, 2, 2)
    takers = _mates(world, idx, d.takers[f, s])
    cols = [
        norm(me)[:, None],
        norm(mates - me[:, None]),
        norm(takers - me[:, None]),
        norm(mates),
        norm(takers),
        np.stack([min_taker_distance(world, idx, mates[:, k]) for k in range(2)], axis=1),
        np.stack([min_taker_angle(world, idx, mates[:, k]) for k in range(2)], axis=1),
    ]
    return np.concatenate(cols, axis=1)
