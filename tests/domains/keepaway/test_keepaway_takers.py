"""The takers: the closest holds a kickable ball, the other turns to it, otherwise intercept;
the speed factor slows them."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.keepaway import Keepaway, ServerParams
from hitab.domains.keepaway import physics as ph
from hitab.domains.keepaway.takers import taker_commands

QUIET = ServerParams().quiet()


def _field(speed: float = 1.0) -> Keepaway:
    w = Keepaway(3, 0, params=QUIET, taker_speed=speed)
    w.pos[0] = [(-8.0, -8.0), (8.0, -8.0), (8.0, 8.0), (-8.0, 8.0), (-9.0, 9.0)]
    w.vel[0] = 0.0
    w.ball_pos[0] = (0.0, 0.0)
    w.ball_vel[0] = 0.0
    return w


def test_the_closest_taker_holds_and_the_other_turns_to_the_ball() -> None:
    w = _field()
    w.pos[0, 3] = (0.6, 0.0)
    w.pos[0, 4] = (3.0, 3.0)
    cmd = taker_commands(w)
    assert cmd.kind.tolist() == [ph.KICK, ph.TURN]


def test_takers_intercept_a_free_ball() -> None:
    w = _field()
    start = np.hypot(*(w.pos[0, 3:] - w.ball_pos[0]).T)
    for _ in range(8):
        w.advance()
    now = np.hypot(*(w.pos[0, 3:] - w.ball_pos[0]).T)
    assert np.all(now < start - 5.0)


def test_speed_factor_slows_the_takers() -> None:
    """At 1/4 speed a taker covers about a quarter of the distance (its dash rate is scaled)."""
    moved = []
    for speed in (1.0, 0.25):
        w = _field(speed)
        w.ball_pos[0] = (-8.0, -6.0)  # far from the takers, straight below them
        w.body[0, 3:] = -np.pi / 2
        before = w.pos[0, 3].copy()
        for _ in range(10):
            w.advance()
        moved.append(float(np.hypot(*(w.pos[0, 3] - before))))
    assert moved[1] == pytest.approx(moved[0] / 4, rel=0.15)


def test_taker_speed_is_checked() -> None:
    with pytest.raises(ValueError, match="taker_speed must be in"):
        Keepaway(3, 0, taker_speed=0.0)
