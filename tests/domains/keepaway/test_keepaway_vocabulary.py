"""The keepers' features and basic behaviors: conformance, meanings, the behavior contract."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hitab.domains import check_world, get_world
from hitab.domains.keepaway import Keepaway, ServerParams
from hitab.domains.keepaway import physics as ph

QUIET = ServerParams().quiet()


def test_conformance_with_whole_and_partial_fields() -> None:
    assert get_world("keepaway") is Keepaway
    check_world(lambda n, seed: Keepaway(n, seed), n_agents=9)
    check_world(lambda n, seed: Keepaway(n, seed, taker_speed=0.25), n_agents=4)


def _field() -> Keepaway:
    w = Keepaway(3, 0, params=QUIET)
    w.pos[0] = [(0.0, 0.0), (5.0, 0.0), (0.0, -8.0), (3.0, 0.0), (-6.0, 6.0)]
    w.body[0] = 0.0
    w.ball_pos[0] = (0.5, 0.0)
    w.ball_vel[0] = 0.0
    w._version += 1  # the state was written by hand
    return w


def test_feature_meanings() -> None:
    w = _field()
    assert w.feature("distance-to(ball)").tolist() == pytest.approx([0.5, 4.5, math.hypot(0.5, 8)])
    assert w.feature("distance-to(closest-keeper)")[0] == pytest.approx(5.0)
    assert w.feature("distance-to(second-keeper)")[0] == pytest.approx(8.0)
    assert w.feature("distance-to(closest-taker)")[0] == pytest.approx(3.0)
    assert w.feature("direction-to(closest-keeper)")[2] == pytest.approx(math.pi / 2)
    assert w.feature("direction-to(second-keeper)")[2] == pytest.approx(math.atan2(8.0, 5.0))
    assert w.feature("ball-is-kickable").tolist() == [1.0, 0.0, 0.0]
    assert w.feature("closest-to-ball").tolist() == [1.0, 0.0, 0.0]
    assert w.feature("a-teammate-is-closer-to-ball").tolist() == [0.0, 1.0, 1.0]
    assert w.feature("defender-close").tolist() == [1.0, 1.0, 0.0]
    assert w.feature("possess-ball").tolist() == [1.0, 0.0, 0.0]
    assert w.feature("fastest-to-ball").tolist() == [1.0, 0.0, 0.0]
    # From keeper 0: teammate 1 is 2 m from taker 3, at an angle of 0 degrees to it.
    assert w.feature("min-taker-distance(closest-keeper)")[0] == pytest.approx(2.0)
    assert w.feature("min-taker-angle(closest-keeper)")[0] == pytest.approx(0.0)
    assert w.feature("min-taker-angle(second-keeper)")[0] == pytest.approx(90.0)


def test_teammates_and_do_nothing_keepers() -> None:
    w = Keepaway(4, 0)
    assert w.n_fields == 2
    mates = w.teammates(np.arange(4))
    assert set(mates[0].tolist()) == {1, 2}
    assert mates[3].tolist() == [-1, -1]  # field 1's other keepers are not agents
    still = w.pos[1, 1:3].copy()
    for _ in range(5):
        w.begin_step()
        w.advance()
        if w.restarted[3]:
            break
    else:
        assert np.allclose(w.pos[1, 1:3], still, atol=0.5)  # only noise and collisions


@pytest.mark.parametrize("name", sorted(Keepaway.VOCABULARY.behaviors))
def test_behaviors_write_only_their_rows(name: str) -> None:
    w = Keepaway(9, 3)
    for _ in range(3):
        w.begin_step()
        w.advance()
    w.begin_step()
    b = Keepaway.VOCABULARY.behaviors[name]
    args = ("closest-keeper",) * len(b.params)
    before = (w.cmd.copy(), w.cmd_a.copy(), w.yell_to.copy())
    idx = np.array([1, 5, 6])
    b.step(w, idx, args)
    changed = (w.cmd != before[0]) | (w.cmd_a != before[1])
    changed[:, :3] |= w.yell_to != before[2]
    rows = set(zip(*np.nonzero(changed), strict=True))
    allowed = {(int(i) // 3, int(i) % 3) for i in idx}
    assert rows <= allowed


def test_pass_and_yell_picks_the_open_teammate_and_yells() -> None:
    w = _field()
    w.begin_step()
    Keepaway.VOCABULARY.behaviors["pass-and-yell"].step(w, np.array([0]), ())
    assert w.cmd[0, 0] == ph.KICK
    assert w.yell_to[0, 0] == 2  # teammate 1 is behind taker 3 on the pass line
    w.advance()
    assert w.yelled_at[0].tolist() == [False, False, True]
    assert w.feature("i-was-yelled-at").tolist() == [0.0, 0.0, 1.0]


def test_a_pass_reaches_the_teammate() -> None:
    """pass-ball(closest-keeper) from rest arrives near the teammate with about 1.2 m/cycle."""
    w = Keepaway(3, 0, params=QUIET)
    w.pos[0] = [(0.0, 0.0), (10.0, 0.0), (0.0, -8.0), (-9.0, 9.0), (-9.5, 9.5)]
    w.body[0] = 0.0
    w.ball_pos[0] = (0.6, 0.0)
    w.ball_vel[0] = 0.0
    w._version += 1
    kick = Keepaway.VOCABULARY.behaviors["pass-ball"]
    while w.feature("ball-is-kickable")[0]:
        kick.step(w, np.array([0]), ("closest-keeper",))
        w.advance()
    for _ in range(30):
        if w.passes[0]:
            break
        w.advance()
    assert w.passes[0] == 1
    assert 0.8 < np.hypot(*w.ball_vel[0]) / 0.94 < 1.6


def test_dashes_of_decomposition_a() -> None:
    w = _field()
    go = Keepaway.VOCABULARY.behaviors
    for name, power in (("go-fast", 100), ("go-medium", 90), ("go-slow", 75)):
        go[name].step(w, np.array([2]), ())
        assert (w.cmd[0, 2], w.cmd_a[0, 2]) == (ph.DASH, power)


def test_kicks_without_the_ball_do_nothing() -> None:
    w = _field()
    for name in ("hold-ball", "freeze", "pass", "pass-and-yell"):
        Keepaway.VOCABULARY.behaviors[name].step(w, np.array([2]), ())
        assert w.cmd[0, 2] == ph.NONE


def test_a_zero_end_speed_pass_stops_at_its_target() -> None:
    """``kickTo`` with end speed 0 (decomposition A's pass): the kick speed is d (1 - 0.94) =
    0.06 d, so the ball covers 0.06 d / 0.06 = d in all. A ball at rest 0.5 m ahead of a kicker
    facing it, passed 10 m along the body: one kick (the speed, 0.6, is within one full-power
    kick) and 200 cycles later the ball lies within 1 cm of the target (0.94^200 d is 4e-5 m),
    noise off. The framework's other branch (end speed 1.2) leaves it rolling far past."""
    from hitab.domains.keepaway import physics as ph
    from hitab.domains.keepaway.skills import Body, kick_speed_to_travel, kick_to

    p = ServerParams().quiet()
    assert kick_speed_to_travel(np.array([10.0]), 0.0, p) == pytest.approx([0.6])
    for end_speed, stops in ((0.0, True), (1.2, False)):
        ball, ball_vel = np.array([[0.5, 0.0]]), np.zeros((1, 2))
        me = Body(
            np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(1), np.full(1, 0.006), ball, ball_vel,
            np.zeros(1),
        )  # fmt: skip
        target = np.array([[10.5, 0.0]])
        cmd = kick_to(me, target, end_speed, np.full(1, 20.0), p)
        assert cmd.kind[0] == ph.KICK
        accel, ok = ph.kick_accel(
            me.pos, me.body, ball, ball_vel, cmd.a, cmd.b, np.zeros(1), np.zeros(1), p
        )
        assert ok[0]
        for k in range(200):
            ball, ball_vel = ph.move(
                ball, ball_vel, accel if k == 0 else np.zeros((1, 2)),
                decay=p.ball_decay, rand=0.0, speed_max=p.ball_speed_max,
                accel_max=p.ball_accel_max, u_r=np.zeros(1), u_th=np.zeros(1),
            )  # fmt: skip
        if stops:
            assert np.hypot(*(ball[0] - target[0])) < 0.01
        else:
            assert ball[0, 0] > target[0, 0] + 10.0
