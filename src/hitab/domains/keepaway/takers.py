"""The takers: the keepaway framework's hand-coded opponents, run by the world itself.

``KeepawayPlayer::taker`` (tjpalmer/keepaway ``player/KeepawayPlayer.cc``) for two takers, with
perfect 360-degree vision:

1. the taker closest to the ball holds it (``holdBall(0.3)``) when it is within his kickable
   distance;
2. a taker whose fellow taker is the player closest to the ball, with the ball within that
   fellow's kickable distance, turns his body to the ball;
3. otherwise he intercepts the ball.

(The framework's third case, marking the most open keeper, applies only to a third taker.)

One departure: while a keeper has the ball within kickable distance, a taker intercepts the
ball where it is rather than where its free path would take it. The framework predicts the
free path even then; with its ``holdBall`` swinging the ball from one side of the keeper to the
other, that prediction jumps from side to side each cycle, and our takers then turned back and
forth without closing in (Always Hold episodes lasted minutes instead of seconds). On the real
server the takers' noisy, delayed view of the ball's velocity presumably damps this; we did not
model vision, so we made the takers go for the ball, as the dissertation describes them
(line 1391: "go towards the ball as fast as possible").

The
speed factor of the dissertation's first experiment (takers at 1/4 speed, line 1420) scales the
takers' dash power rate, so their top speed scales by the same factor; the dissertation does not
say how the takers were slowed.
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
    """Every taker's command this cycle, from the world as it stands.

    Returns:
        commands for the takers in field order: rows ``2 f`` and ``2 f + 1`` are field ``f``'s
        takers (slots 3 and 4).
    """
    d = world.derived()
    n_fields = world.n_fields
    rows = (np.arange(n_fields)[:, None] * 5 + np.array([3, 4])[None, :]).ravel()
    me = world.bodies(rows)
    p = world.params
    dist = d.dist_ball[:, 3:]
    mine = np.argmin(dist, axis=1)  # the taker closest to the ball (the first on ties)
    holds = (d.kickable[:, 3:] & (np.arange(2)[None, :] == mine[:, None])).ravel()
    nearest = np.argmin(d.dist_ball, axis=1)
    fellow = np.where(np.arange(2)[None, :] == 0, 4, 3)  # the other taker's slot
    defer = (
        (nearest[:, None] == fellow) & (d.dist_ball.min(axis=1)[:, None] < p.kickable_area)
    ).ravel()
    keeper = np.argmin(d.dist_ball[:, :3], axis=1)  # the opponent closest to the ball
    f = np.repeat(np.arange(n_fields), 2)
    opp = world.pos[f, keeper[f]]
    opp_body = world.body[f, keeper[f]]
    opp_dist = d.dist_ball[f, keeper[f]]
    hold = hold_ball(me, TAKER_HOLD, opp, opp_body, opp_dist, p)
    face = turn_body_to_point(me, me.ball + me.ball_vel, p)
    chase = intercept(me, d.chase.reshape(2 * n_fields, -1, 2), d.reach[:, 3:].ravel(), p)
    return hold.where(holds, face.where(defer, chase))
