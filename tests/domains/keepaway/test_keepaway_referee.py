"""The keepaway referee: ball out, ball taken (the 4-cycle counter), the reset, the log."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.keepaway import Keepaway, ServerParams
from hitab.domains.keepaway import physics as ph

QUIET = ServerParams().quiet()


def _spread(w: Keepaway) -> None:
    """Keepers and takers far from each other and from the ball at (0, 0), at rest."""
    w.pos[0] = [(-8.0, -8.0), (8.0, -8.0), (8.0, 8.0), (-8.0, 8.0), (-9.0, 9.0)]
    w.vel[0] = 0.0
    w.ball_pos[0] = (0.0, 0.0)
    w.ball_vel[0] = 0.0


def test_ball_out_of_the_region_ends_the_episode() -> None:
    w = Keepaway(3, 0, params=QUIET)
    _spread(w)
    w.ball_pos[0] = (9.9, 0.0)
    w.ball_vel[0] = (0.5, 0.0)
    w.advance()
    e = w.episodes()
    assert len(e) == 1
    assert not e.taken[0]
    assert e.seconds[0] == pytest.approx(0.1)
    assert w.episode_restarts().tolist() == [0, 1, 2]
    assert w.ball_pos[0].tolist() == [-6.0, -6.0]
    w.advance()
    assert w.episode_restarts().tolist() == []


def test_out_is_judged_on_the_boundary() -> None:
    """``|x| >= 10`` is out (the referee keeps the ball in while ``|x| < L / 2``)."""
    w = Keepaway(3, 0, params=QUIET)
    _spread(w)
    w.ball_pos[0] = (0.0, -10.0)
    w.advance()
    assert len(w.episodes()) == 1
    assert w.episode_restarts().tolist() == [0, 1, 2]


def test_taken_after_four_cycles_of_a_taker_on_the_ball() -> None:
    """A taker within the kickable distance counts a cycle; at 4 the next check ends it."""
    w = Keepaway(3, 0, params=QUIET)
    _spread(w)
    w.pos[0, 3] = (0.5, 0.0)  # a taker next to the ball: he holds it
    counts = []
    for _ in range(4):
        w.advance()
        counts.append(int(w.take_time[0]))
        assert len(w.episodes()) == 0
    assert counts == [1, 2, 3, 4]
    w.advance()
    e = w.episodes()
    assert len(e) == 1
    assert e.taken[0]
    assert e.seconds[0] == pytest.approx(0.5)
    assert w.take_time[0] == 0


@pytest.mark.parametrize(
    ("keeper_near", "taker_near", "after"),
    [
        (True, False, 0),  # a keeper alone on the ball resets the counter
        (True, True, 3),  # a keeper beside a taker does not
        (False, False, 2),  # nobody near keeps it
    ],
)
def test_the_counter(keeper_near: bool, taker_near: bool, after: int) -> None:
    w = Keepaway(3, 0, params=QUIET)
    _spread(w)
    w.take_time[0] = 2
    if keeper_near:
        w.pos[0, 0] = (0.5, 0.0)
    if taker_near:
        w.pos[0, 3] = (-0.5, 0.0)
    w.advance()
    assert w.take_time[0] == after


def test_reset_places_as_the_referee_does() -> None:
    w = Keepaway(3 * 400, 5)
    pos, ball = w.pos, w.ball_pos
    assert np.all(ball == [-6.0, -6.0])
    assert np.all(w.ball_vel == 0)
    assert np.all(w.vel == 0)
    corners = np.array([[-1, -1], [1, -1], [1, 1]])
    seen = set()
    for f in range(w.n_fields):
        slots = []
        for k in range(3):
            sign = np.sign(pos[f, k])
            off = 10.0 - np.abs(pos[f, k])
            assert np.all((off >= 0) & (off <= 3))
            slots.append(tuple(sign.astype(int)))
        assert sorted(slots) == sorted(map(tuple, corners.tolist()))  # three distinct corners
        seen.add(tuple(slots))
        for t in (3, 4):
            assert -10 <= pos[f, t, 0] <= -7
            assert 7 <= pos[f, t, 1] <= 10
    assert len(seen) == 3  # the assignment is rotated at random: all three rotations occur


def test_episode_log_and_passes() -> None:
    """A ball last kicked by keeper 0 that comes within keeper 1's reach is a pass."""
    w = Keepaway(3, 0, params=QUIET)
    _spread(w)
    w.last_kicker[0] = 0
    w.pos[0, 1] = (0.6, 0.0)
    w.advance()
    assert w.passes[0] == 1
    w.advance()
    assert w.passes[0] == 1  # the same reception counts once
    w.ball_pos[0] = (0.0, -10.5)
    w.advance()
    e = w.episodes()
    assert e.passes.tolist() == [1]
    assert e.seconds.tolist() == pytest.approx([0.3])
    assert w.passes[0] == 0


def test_yell_reaches_the_receiver_and_clears_on_reception() -> None:
    w = Keepaway(3, 0, params=QUIET)
    _spread(w)
    w.pos[0, 0] = (-0.5, 0.0)
    w.body[0, 0] = 0.0
    w.cmd[0, 0], w.cmd_a[0, 0] = ph.KICK, 50.0
    w.yell_to[0, 0] = 2
    w.advance()
    assert w.yelled_at[0].tolist() == [False, False, True]
    w.pos[0, 2] = w.ball_pos[0] + (0.3, 0.0)
    w.advance()
    assert not w.yelled_at[0, 2]


def test_fields_are_independent() -> None:
    """Ending one field's episode leaves the others as they are."""
    w = Keepaway(6, 0, params=QUIET)
    w.ball_pos[0] = (0.0, 10.0)
    w.advance()
    assert w.episode_restarts().tolist() == [0, 1, 2]
    assert w.episodes().field.tolist() == [0]
    assert w.cycles.tolist() == [0, 1]
