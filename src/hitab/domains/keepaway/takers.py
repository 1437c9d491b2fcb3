"""The takers: the keepaway framework's hand-coded opponents, run by the world itself.

``KeepawayPlayer::taker`` (tjpalmer/keepaway ``player/KeepawayPlayer.cc``) for two takers, each
acting on what he sees (:mod:`hitab.domains.keepaway.senses`):

1. the taker closest to the ball holds it (``holdBall(0.3)``) when it is within his kickable
   distance;
2. a taker whose fellow taker is the player closest to the ball, with the ball within that
   fellow's kickable distance, turns his body to the ball;
3. otherwise he intercepts the ball (``BasicPlayer::intercept``): he runs to the first point of
   the ball's predicted path he can reach (``WorldModel::predictCommandToInterceptBall``,
   :func:`hitab.domains.keepaway.skills.intercept`), the path predicted from the ball's
   position and velocity as his world model has them.

(The framework's third case, marking the most open keeper, applies only to a third taker.)

While a keeper has the ball within kickable distance, the takers' world model sets the ball's
velocity to zero (``WorldModel::calculateStateBall``: an opponent within kickable distance of
the ball, the observer not), so the predicted path is the ball where it is and the takers run
at it. The framework's preference for an interception point near the one chosen in the previous
cycle (``posOldIntercept``, used only for a ball faster than 0.6 m per cycle) is not modelled.

The speed factor of the dissertation's first experiment (takers at 1/4 speed, line 1420) scales
the takers' dash power rate, so their top speed scales by the same factor; the dissertation does
not say how the takers were slowed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hitab.domains.keepaway.skills import (
    Commands,
    hold_ball,
    intercept,
    turn_body_to_point,
)

if TYPE_CHECKING:  # the world calls this module; importing it back would be a cycle
    from hitab.domains.keepaway.world import Keepaway

TAKER_HOLD = 0.3
"""``holdBall(0.3)``: takers keep the ball closer than keepers (0.7)."""


def taker_commands(world: Keepaway) -> Commands:
    """Every taker's command this cycle, from what each sees.

    Returns:
        commands for the takers in field order: rows ``2 f`` and ``2 f + 1`` are field ``f``'s
        takers (slots 3 and 4).
    """
    d = world.derived()
    v = d.view
    n_fields = world.n_fields
    slot = np.array([3, 4])
    rows = (np.arange(n_fields)[:, None] * 5 + slot[None, :]).ravel()
    me = world.bodies(rows)
    p = world.params
    near = d.near[:, slot]  # (F, 2 takers, 5 players): as each taker sees them
    mine = np.argmin(near[:, :, 3:], axis=2) == np.arange(2)[None, :]  # closest of the takers
    holds = (d.kickable[:, slot] & mine).ravel()
    nearest = np.argmin(near, axis=2)  # the player closest to the ball
    fellow = slot[::-1][None, :]
    defer = ((nearest == fellow) & (near.min(axis=2) < p.kickable_area)).ravel()
    keeper = np.argmin(near[:, :, :3], axis=2)  # the opponent closest to the ball
    f = np.repeat(np.arange(n_fields), 2)
    t = np.tile(slot, n_fields)
    k = keeper.ravel()
    opp = v.pos[f, t, k]
    opp_body = v.body[f, t, k]
    opp_dist = near.reshape(-1, 5)[np.arange(2 * n_fields), k]
    hold = hold_ball(me, TAKER_HOLD, opp, opp_body, opp_dist, p)
    face = turn_body_to_point(me, me.ball + me.ball_vel, p)
    chase = intercept(me, d.path[:, slot].reshape(2 * n_fields, -1, 2), d.reach[:, slot].ravel(), p)
    return hold.where(holds, face.where(defer, chase))
