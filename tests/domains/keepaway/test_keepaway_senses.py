"""What players see: the server's quantisation of distances, directions and their changes, the
framework's world model reading them, and the compiled reach prediction against the numpy one
(hand-computed cases)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from hitab.domains.keepaway import Keepaway, ServerParams
from hitab.domains.keepaway.evaluation import baseline_runtime
from hitab.domains.keepaway.senses import reach_of, seen_distance, view
from hitab.domains.keepaway.skills import Body, reach_cycles
from hitab.errors import HitabError

SEEING = replace(ServerParams(), ball_rand=0.0, player_rand=0.0, kick_rand=0.0)
"""No noise of actions, the sensors' quantisation with the server's defaults."""


def _still(params: ServerParams = SEEING) -> Keepaway:
    """One field: keeper 0 at the origin facing +x, everything at rest, far apart."""
    w = Keepaway(3, 0, params=params)
    w.set_scene(
        0,
        players={0: (0.0, 0.0), 1: (8.0, 8.0), 2: (-8.0, 8.0), 3: (-9.0, -9.0), 4: (9.0, -9.0)},
        bodies={0: 0.0},
        ball=(5.0, 0.0),
    )
    return w


def test_a_seen_distance_is_the_servers_quantisation() -> None:
    """7.3 m: log 7.3 = 1.98787, rounded to a step of 0.1 is 2.0, exp(2.0) = 7.389, rounded to
    0.1 m is 7.4; 1.085 m: log = 0.0816 -> 0.1 -> 1.1052 -> 1.1; 5 m: 1.6094 -> 1.6 -> 4.953 ->
    5.0."""
    d = np.array([7.3, 1.085, 5.0])
    assert seen_distance(d, SEEING) == pytest.approx([7.4, 1.1, 5.0])
    assert seen_distance(d, SEEING.exact_senses()) is d


def test_a_teammate_is_seen_at_the_quantised_distance_and_whole_degrees() -> None:
    """A teammate 7.3 m away at 30.4 degrees off the body is seen at 7.4 m, 30 degrees."""
    w = _still()
    a = math.radians(30.4)
    w.set_scene(0, players={1: (7.3 * math.cos(a), 7.3 * math.sin(a))})
    seen = w.view().pos[0, 0, 1]
    want = 7.4 * np.array([math.cos(math.radians(30.0)), math.sin(math.radians(30.0))])
    assert seen == pytest.approx(want, abs=1e-9)
    assert w.view().pos[0, 1, 1] == pytest.approx(w.pos[0, 1])  # himself: exactly


def test_the_balls_velocity_comes_from_the_change_information() -> None:
    """The ball 5 m ahead moving (0.3, 0.2), the observer still: dist_chg 0.3, its ratio to the
    distance 0.06 (a multiple of 0.02), times the seen distance 5.0: 0.3; dir_chg = 0.2 / 5 rad
    = 2.2918 degrees per cycle, rounded to 0.1: 2.3, across the line of sight 2.3 degrees x
    5.0 m = 0.20071."""
    w = _still()
    w.set_scene(0, ball=(5.0, 0.0), ball_vel=(0.3, 0.2))
    v = w.view().ball_vel[0, 0]
    assert v == pytest.approx([0.3, math.radians(2.3) * 5.0], abs=1e-9)
    assert w.view().ball[0, 0] == pytest.approx([5.0, 0.0])


def test_a_ball_an_opponent_holds_is_seen_at_rest() -> None:
    """A taker with the ball within his kickable distance: every keeper farther than that from
    it takes it as at rest (``calculateStateBall``), the taker himself sees it move; with the
    rule off (the ablation) the keeper sees it move too."""
    for held_at_rest in (True, False):
        w = Keepaway(3, 0, params=SEEING.exact_senses(), held_ball_at_rest=held_at_rest)
        w.set_scene(
            0,
            players={0: (0.0, 0.0), 1: (8.0, 8.0), 2: (-8.0, 8.0), 3: (5.5, 0.0), 4: (9, -9)},
            ball=(5.0, 0.0),
            ball_vel=(0.0, 0.4),
        )
        v = w.view().ball_vel[0]
        assert v[3] == pytest.approx([0.0, 0.4])
        assert v[0] == pytest.approx([0.0, 0.0] if held_at_rest else [0.0, 0.4])


def test_the_balls_velocity_is_averaged_with_the_prediction() -> None:
    """The ball 5 m ahead at 2.0 m/cycle: seen at 5.0 m, 2.0 / 5 = 0.4 (a multiple of 0.02),
    the estimate 2.0. A cycle later it is 7 m ahead at 1.88: seen at 6.7 m (log 7 = 1.9459 ->
    1.9 -> 6.686 -> 6.7), 1.88 / 7 = 0.2686 -> 0.26, so the change information says 0.26 x
    6.7 = 1.742; the prediction is 2.0 x 0.94 = 1.88, within 2 x 0.05 x 1.88 = 0.188 of it, so
    the world model takes their mean, 1.811."""
    w = _still()
    w.set_scene(0, ball=(5.0, 0.0), ball_vel=(2.0, 0.0))
    assert w.view().ball_vel[0, 0] == pytest.approx([2.0, 0.0])
    prior = np.full((1, 5, 2), np.nan)
    prior[0, 0] = w.view().ball_vel[0, 0] * 0.94
    params = replace(SEEING, ball_rand=0.05)  # the averaging's margin is 2 ball_rand |v|
    v = view(w.pos, w.vel, w.body, np.array([[7.0, 0.0]]), np.array([[1.88, 0.0]]), prior, params)
    assert v.ball_vel[0, 0] == pytest.approx([(1.742 + 1.88) / 2, 0.0])
    assert v.ball_vel[0, 1] == pytest.approx(seen_alone(w, params)[0, 1])  # no prior: as seen


def seen_alone(w: Keepaway, params: ServerParams) -> np.ndarray:
    """The same ball seen without any prediction to average with."""
    ball, vel = np.array([[7.0, 0.0]]), np.array([[1.88, 0.0]])
    return view(w.pos, w.vel, w.body, ball, vel, None, params).ball_vel


def test_sensor_steps_are_checked() -> None:
    with pytest.raises(HitabError, match="quantize_step must be a number >= 0"):
        ServerParams(quantize_step=-0.1)


def test_the_compiled_reach_gives_the_numpy_cycles() -> None:
    """Every player's reach along his own path during hand-coded play, with velocities and
    bodies perturbed so that turns are exercised: the compiled form (when Numba is here)
    equals the numpy form row for row."""
    w = Keepaway(3 * 40, 3, taker_speed=0.25)
    rt = baseline_runtime(w, "hand-coded")
    rng = np.random.default_rng(0)
    for _ in range(40):
        rt.step()
        d = w.derived()
        me = Body(
            pos=w.pos.reshape(-1, 2),
            vel=w.vel.reshape(-1, 2) + rng.normal(0.0, 0.3, (w.n_fields * 5, 2)),
            body=w.body.reshape(-1) + rng.normal(0.0, 1.0, w.n_fields * 5),
            rate=w._rate,
            ball=d.view.ball.reshape(-1, 2),
            ball_vel=d.view.ball_vel.reshape(-1, 2),
            mirror=w._mirror,
        )
        path = d.path.reshape(w.n_fields * 5, -1, 2)
        assert np.array_equal(reach_of(me, path, w.params), reach_cycles(me, path, w.params))


def test_the_compiled_collisions_and_open_points_equal_the_numpy_ones() -> None:
    """Random overlapping crowds (some objects on top of each other) and random open-point
    choices: the compiled forms give the numpy forms' bits."""
    from hitab.domains.keepaway import physics as ph
    from hitab.domains.keepaway.support import grid_points, open_point, open_point_numpy

    rng = np.random.default_rng(1)
    sizes = np.array([0.3] * 5 + [0.085])
    for _ in range(20):
        pos = rng.uniform(-1.5, 1.5, (300, 6, 2))
        pos[::7, 1] = pos[::7, 0]
        vel = rng.normal(0.0, 0.3, (300, 6, 2))
        u = rng.random((300, 15))
        for got, want in zip(
            ph.collide(pos, vel, sizes, u), ph.collide_numpy(pos, vel, sizes, u), strict=True
        ):
            assert np.array_equal(got, want)
    grid = grid_points(20.0, 20.0)
    for _ in range(20):
        players = rng.uniform(-10.0, 10.0, (400, 5, 2))
        players[::5, 0] = grid[rng.integers(0, 25, 80)]
        own, start = rng.integers(0, 3, 400), rng.uniform(-10.0, 10.0, (400, 2))
        assert np.array_equal(
            open_point(players, own, start, grid), open_point_numpy(players, own, start, grid)
        )
