"""The soccer server's updates, checked against hand-computed values (noise off)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hitab.domains.keepaway import Keepaway, ServerParams
from hitab.domains.keepaway import physics as ph

QUIET = ServerParams().quiet()


def _world() -> Keepaway:
    """One field, noise off, the takers parked far from everything (they start to move, but
    nowhere near the ball or the keepers within the few cycles these tests run)."""
    w = Keepaway(3, 0, params=QUIET)
    w.pos[0, 3:] = [(-9.5, 9.5), (-9.0, 9.5)]
    w.pos[0, :3] = [(0.0, 0.0), (5.0, -5.0), (5.0, 5.0)]
    w.ball_pos[0] = (-4.0, -8.0)
    w.body[0, :3] = 0.0
    return w


def test_one_dash() -> None:
    """dash 100 at rest: a = 100 * 0.006 = 0.6; u = 0.6, p += 0.6, v = 0.4 * 0.6 = 0.24; the next
    cycle without a command moves 0.24 more and leaves 0.096."""
    w = _world()
    w.cmd[0, 0], w.cmd_a[0, 0] = ph.DASH, 100.0
    w.advance()
    assert w.pos[0, 0] == pytest.approx([0.6, 0.0])
    assert w.vel[0, 0] == pytest.approx([0.24, 0.0])
    w.advance()
    assert w.pos[0, 0] == pytest.approx([0.84, 0.0])
    assert w.vel[0, 0] == pytest.approx([0.096, 0.0])


def test_dash_is_clipped_to_player_speed_max() -> None:
    """A player already at 0.8 along its body dashing 100: 0.8 + 0.6 = 1.4 is clipped to 1.05."""
    w = _world()
    w.vel[0, 0] = (0.8, 0.0)
    w.cmd[0, 0], w.cmd_a[0, 0] = ph.DASH, 100.0
    w.advance()
    assert w.pos[0, 0] == pytest.approx([1.05, 0.0])
    assert w.vel[0, 0] == pytest.approx([0.42, 0.0])


def test_one_kick_at_an_angle() -> None:
    """Ball at (0.5, 0.5) from a player facing +x: distance 0.70711, gap 0.32211, direction 45
    degrees off the body. Effective power 100 * 0.027 * (1 - 0.25 * 45/180 - 0.25 * 0.32211 /
    0.7) = 2.22065, along body + 30 degrees; the ball moves by it and keeps 0.94 of it."""
    w = _world()
    w.ball_pos[0] = (0.5, 0.5)
    w.cmd[0, 0], w.cmd_a[0, 0], w.cmd_b[0, 0] = ph.KICK, 100.0, 30.0
    w.advance()
    gap = math.hypot(0.5, 0.5) - 0.3 - 0.085
    ep = 100 * 0.027 * (1 - 0.25 * 45 / 180 - 0.25 * gap / 0.7)
    assert ep == pytest.approx(2.22065, abs=1e-5)
    push = ep * np.array([math.cos(math.radians(30)), math.sin(math.radians(30))])
    assert w.ball_pos[0] == pytest.approx(np.array([0.5, 0.5]) + push)
    assert w.ball_vel[0] == pytest.approx(0.94 * push)
    assert w.last_kicker[0] == 0


def test_kick_out_of_reach_fails() -> None:
    w = _world()
    w.ball_pos[0] = (1.2, 0.0)  # beyond the kickable area of 1.085 m
    w.cmd[0, 0], w.cmd_a[0, 0] = ph.KICK, 100.0
    w.advance()
    assert w.ball_pos[0] == pytest.approx([1.2, 0.0])
    assert w.last_kicker[0] == -1


def test_ball_decay_over_ten_cycles() -> None:
    """No kicks: after 10 cycles from speed 2 the ball has moved 2 (1 - 0.94^10) / 0.06 and
    keeps 2 * 0.94^10."""
    w = _world()
    w.ball_pos[0] = (-8.0, 0.0)
    w.ball_vel[0] = (2.0, 0.0)
    for _ in range(10):
        w.advance()
    assert w.ball_pos[0] == pytest.approx([-8.0 + 2 * (1 - 0.94**10) / 0.06, 0.0])
    assert w.ball_vel[0] == pytest.approx([2 * 0.94**10, 0.0])


def test_turn_with_inertia() -> None:
    """turn 90 at speed 0.2 turns 90 / (1 + 5 * 0.2) = 45 degrees."""
    w = _world()
    w.vel[0, 0] = (0.2, 0.0)
    w.cmd[0, 0], w.cmd_a[0, 0] = ph.TURN, 90.0
    w.advance()
    assert w.body[0, 0] == pytest.approx(math.radians(45.0))


def test_collision_pushes_apart_and_reverses() -> None:
    """Two keepers closing at 0.3 each end 0.2 apart (closer than 0.6): both move to 0.3 + EPS
    from their midpoint 0.4, and their decayed velocities (0.12) are multiplied by -0.1."""
    w = _world()
    w.pos[0, 0], w.pos[0, 1] = (0.0, 0.0), (0.8, 0.0)
    w.vel[0, 0], w.vel[0, 1] = (0.3, 0.0), (-0.3, 0.0)
    w.advance()
    assert w.pos[0, 0] == pytest.approx([0.1, 0.0])
    assert w.pos[0, 1] == pytest.approx([0.7, 0.0])
    assert w.vel[0, 0] == pytest.approx([-0.012, 0.0])
    assert w.vel[0, 1] == pytest.approx([0.012, 0.0])


def test_players_do_not_collide_with_the_ball() -> None:
    w = _world()
    w.ball_pos[0] = (0.1, 0.0)  # inside the player
    w.advance()
    assert w.ball_pos[0] == pytest.approx([0.1, 0.0])


def test_noise_follows_the_polar_model() -> None:
    """Movement noise has length at most rand * |u| (uniform direction)."""
    rng = np.random.default_rng(0)
    vel = np.tile([[1.0, 0.0]], (2000, 1))
    noise = ph.movement_noise(vel, 0.1, rng.random(2000), rng.random(2000))
    size = np.hypot(noise[:, 0], noise[:, 1])
    assert size.max() <= 0.1 + 1e-12
    assert size.mean() == pytest.approx(0.05, abs=0.005)
    assert abs(noise[:, 0].mean()) < 0.005


def test_kick_power_rate_matches_the_server() -> None:
    """The framework's actual kick power rate is the server's formula (one unit of power)."""
    from hitab.domains.keepaway.skills import Body, kick_power_rate

    me = Body(
        pos=np.zeros((1, 2)),
        vel=np.zeros((1, 2)),
        body=np.zeros(1),
        rate=np.full(1, 0.006),
        ball=np.array([[0.0, 0.6]]),
        ball_vel=np.zeros((1, 2)),
        mirror=np.zeros(1),
    )
    gap = 0.6 - 0.385
    assert kick_power_rate(me, QUIET)[0] == pytest.approx(
        0.027 * (1 - 0.25 * 90 / 180 - 0.25 * gap / 0.7)
    )


def test_one_noisy_kicks_spread_is_the_servers_formula() -> None:
    """A full-power kick of a ball at rest 0.5 m straight ahead: gap 0.115, dir_diff 0, so
    pos_rate = 0.5 + 0.25 * 0.115 / 0.7 = 0.54107 and speed_rate = 0.5, and the noise's length
    is U(0, kick_rand * (pos_rate + speed_rate)) = U(0, 0.104107) in a uniform direction
    (``Player::kick``). Measured over 20 seeds x 200 fields with every other noise off."""
    from scipy import stats

    params = ServerParams(**{**QUIET.__dict__, "kick_rand": 0.1})
    gap = 0.5 - 0.3 - 0.085
    nominal = 100 * 0.027 * (1 - 0.25 * gap / 0.7)
    max_rand = 0.1 * (0.5 + 0.25 * gap / 0.7 + 0.5)
    assert max_rand == pytest.approx(0.104107, abs=1e-6)
    noise = []
    for seed in range(20):
        w = Keepaway(3 * 200, seed, params=params)
        for f in range(w.n_fields):
            w.set_scene(f, players={0: (0.0, 0.0)}, bodies={0: 0.0}, ball=(0.5, 0.0))
        w.cmd[:, 0], w.cmd_a[:, 0] = ph.KICK, 100.0
        w.advance()
        noise.append(w.ball_pos - np.array([0.5 + nominal, 0.0]))
    e = np.concatenate(noise)
    size = np.hypot(e[:, 0], e[:, 1])
    assert size.max() <= max_rand + 1e-12
    assert size.max() > 0.99 * max_rand
    assert stats.kstest(size / max_rand, "uniform").pvalue > 0.001
    angle = (np.arctan2(e[:, 1], e[:, 0]) + math.pi) / (2 * math.pi)
    assert stats.kstest(angle, "uniform").pvalue > 0.001


def test_the_ball_collides_with_a_player_when_asked() -> None:
    """A ball at rest 0.2 m from a player at rest, ball collisions on: both move apart from
    their midpoint (0.1, 0) to (0.3 + 0.085) / 2 + EPS on either side, the ball to 0.2925 and
    the player to -0.0925 (``Stadium::collisions``); off, the ball stays where it is."""
    for on, ball_x in ((True, 0.1 + 0.1925), (False, 0.2)):
        w = Keepaway(3, 0, params=QUIET, ball_collisions=on)
        w.set_scene(
            0,
            players={0: (0.0, 0.0), 1: (5.0, -5.0), 2: (5.0, 5.0), 3: (-9.5, 9.5), 4: (-9, 9.5)},
            ball=(0.2, 0.0),
        )
        w.advance()
        assert w.ball_pos[0] == pytest.approx([ball_x, 0.0])
        assert w.pos[0, 0] == pytest.approx([0.1 - 0.1925 if on else 0.0, 0.0])


def test_world_options_are_checked() -> None:
    with pytest.raises(ValueError, match="pass_end_speed must be in"):
        Keepaway(3, 0, pass_end_speed=-1.0)
    with pytest.raises(ValueError, match="ball_collisions must be a bool"):
        Keepaway(3, 0, ball_collisions=1)  # type: ignore[arg-type]
