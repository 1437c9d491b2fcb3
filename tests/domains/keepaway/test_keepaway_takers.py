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


def test_a_taker_intercepts_at_the_first_reachable_point_of_the_path() -> None:
    """A taker at rest at (4, 0) facing the ball, which comes at 1 m/cycle from (-6, 0). The
    ball after k cycles: x_k = -6 + (1 - 0.94^k) / 0.06. Full dashes from rest (0.6 m/cycle^2,
    decay 0.4) cover k - (2/3)(1 - 0.4^k) in k cycles, no turn needed (the path lies on the body
    line). Reachable (covered >= gap - 1.085) first at k = 6: x_6 = -0.83117, gap 4.83117,
    covered 5.33606 (at k = 5: gap 5.56507, covered 4.34016, not). The taker dashes there at
    full power (power_for_dash asks more than the top speed)."""
    w = _field()
    w.set_scene(
        0,
        players={3: (4.0, 0.0), 4: (-9.0, 9.0)},
        bodies={3: np.pi},
        ball=(-6.0, 0.0),
        ball_vel=(1.0, 0.0),
    )
    x = [-6 + (1 - 0.94**k) / 0.06 for k in range(8)]
    covered = [k - (2 / 3) * (1 - 0.4**k) for k in range(8)]
    first = next(k for k in range(1, 8) if covered[k] >= (4 - x[k]) - 1.085)
    assert first == 6
    assert x[6] == pytest.approx(-0.83117, abs=1e-5)
    d = w.derived()
    assert d.reach[0, 3] == 6
    assert d.path[0, 3, 6] == pytest.approx([x[6], 0.0])
    cmd = taker_commands(w)
    assert (cmd.kind[0], cmd.a[0]) == (ph.DASH, pytest.approx(100.0))


def test_a_taker_runs_at_a_ball_a_keeper_holds() -> None:
    """A keeper with the ball within kickable distance, the ball swinging sideways: the taker's
    world model takes it as at rest, so his path is the ball where it is."""
    w = _field()
    w.set_scene(
        0,
        players={0: (0.0, 0.0), 3: (5.0, 3.0)},
        ball=(0.7, 0.0),
        ball_vel=(0.0, 0.5),
    )
    path = w.derived().path[0, 3]
    assert path == pytest.approx(np.tile([0.7, 0.0], (len(path), 1)))
