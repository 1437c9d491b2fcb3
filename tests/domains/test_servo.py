"""The ball-servoing world: camera geometry, noise, behaviors, starting positions, teachers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hitab.domains import check_world, get_world
from hitab.domains.servo.world import (
    BALL_DIAMETER,
    BODY_RADIUS,
    DROP_RATE,
    FOCAL,
    TURN,
    WALK,
    Pose,
    Servo,
    training_pose,
)
from hitab.errors import HitabError


def world(pose: Pose, n: int = 1, seed: int = 0) -> Servo:
    w = Servo(n, seed)
    for i in range(n):
        w.set_pose(i, pose)
    return w


def test_registered_and_conforming() -> None:
    assert get_world("servo") is Servo
    check_world(lambda n, s: Servo(n, s))


def test_ball_ahead_left_right_and_behind() -> None:
    ahead = world(Pose(100.0, 0.0, 0.0), n=200)
    seen = ahead.obs_visible
    assert 0.9 < seen.mean() <= 1.0  # a few detections are dropped
    assert abs(np.median(ahead.obs_x[seen]) - 160.0) < 2.0
    expected = (FOCAL * BALL_DIAMETER / 100.0) ** 2
    assert abs(np.median(ahead.obs_size[seen]) / expected - 1.0) < 0.05
    left = world(Pose(100.0, 0.0, math.radians(20)), n=50)
    right = world(Pose(100.0, 0.0, math.radians(-20)), n=50)
    assert (left.obs_x[left.obs_visible] < 100).all()
    assert (right.obs_x[right.obs_visible] > 220).all()
    behind = world(Pose(100.0, 0.0, math.radians(150)), n=50)
    assert not behind.obs_visible.any()
    assert (behind.obs_x == 160.0).all()
    assert (behind.obs_size == 0.0).all()


def test_size_grows_as_the_robot_gets_closer() -> None:
    sizes = [np.median(world(Pose(d, 1.0, 0.0), n=100).obs_size) for d in (200, 140, 60, 20, 12)]
    assert sizes == sorted(sizes)
    assert 120 < sizes[1] < 220  # about 170 px from 140 cm


def test_detections_drop_at_the_documented_rate() -> None:
    w = world(Pose(80.0, 0.0, 0.0), n=500)
    dropped = []
    for _ in range(20):
        w.advance()
        dropped.append(1.0 - w.obs_visible.mean())
    assert abs(float(np.mean(dropped)) - DROP_RATE) < 0.01


def step(w: Servo, behavior: str, idx: np.ndarray | None = None) -> None:
    rows = np.arange(w.n_agents) if idx is None else idx
    w.begin_step()
    w.vocabulary().behaviors[behavior].step(w, rows, ())
    w.advance()


def test_behaviors_move_the_robot() -> None:
    w = world(Pose(100.0, 0.5, 0.0), n=100)
    h0 = w.heading.copy()
    step(w, "turn-left")
    turned = np.mod(w.heading - h0 + np.pi, 2 * np.pi) - np.pi
    assert abs(turned.mean() - TURN) < math.radians(0.5)
    h0 = w.heading.copy()
    step(w, "turn-right")
    turned = np.mod(w.heading - h0 + np.pi, 2 * np.pi) - np.pi
    assert abs(turned.mean() + TURN) < math.radians(0.5)
    w = world(Pose(100.0, 0.5, 0.0), n=100)
    step(w, "walk-forward")
    assert abs((100.0 - w.distance()).mean() - WALK) < 0.2
    before = w.pos.copy()
    step(w, "stop")
    assert np.array_equal(before, w.pos)


def test_only_the_commanded_robots_move() -> None:
    w = world(Pose(100.0, 0.5, 0.0), n=4)
    before = w.pos.copy()
    step(w, "walk-forward", np.array([1, 3]))
    moved = np.any(w.pos != before, axis=1)
    assert moved.tolist() == [False, True, False, True]


def test_the_pillar_stops_the_robot() -> None:
    w = world(Pose(10.0, 0.0, 0.0))
    for _ in range(5):
        step(w, "walk-forward")
    assert w.distance()[0] == pytest.approx(BODY_RADIUS)
    assert w.touched[0]
    w.set_pose(0, Pose(50.0, 0.0, 0.0))
    assert not w.touched[0]


def test_starting_positions_of_figure_4_6() -> None:
    w = Servo(3, 0)
    assert np.allclose(w.distance(), 140.0)
    b = np.degrees(w.bearing())
    assert 15 < b[0] < 30  # the ball near the left edge of the image
    assert abs(b[1]) > 90  # facing away
    assert -30 < b[2] < -15  # near the right edge
    assert w.obs_x[0] < 80
    assert w.obs_x[2] > 240
    assert not w.obs_visible[1]


def test_training_poses_cover_left_right_and_unseen() -> None:
    rng = np.random.default_rng(0)
    for k in range(30):
        w = world(training_pose(rng, k))
        assert 60 <= w.distance()[0] <= 200
        b = float(np.degrees(w.bearing())[0])
        if k % 3 == 0:
            assert 0 < b < 30
        elif k % 3 == 1:
            assert -30 < b < 0
        else:
            assert abs(b) > 30


def test_place_moves_a_robot_keeping_its_heading() -> None:
    w = Servo(2, 0)
    h = float(w.heading[1])
    w.place("agent", 1, 10.0, -20.0)
    assert w.pos[1].tolist() == [10.0, -20.0]
    assert w.heading[1] == h
    with pytest.raises(HitabError, match="not balls"):
        w.place("ball", 0, 0.0, 0.0)
    with pytest.raises(HitabError, match="agent index"):
        w.place("agent", 2, 0.0, 0.0)


@pytest.mark.parametrize("name", ["servo", "servo-stateless"])
def test_the_scripted_demonstrators_solve_it(name: str) -> None:
    from hitab.experiments.servo import TASKS, evaluate_teacher

    res = evaluate_teacher(TASKS[name], trials=10)
    assert res.per_start() == [10, 10, 10]
