"""Favors: Eq. 3.1 by hand, the kernel's bookkeeping of a favor, a brokered one and noise, and
the runs' seeding."""

from __future__ import annotations

import numpy as np
import pytest

import hitab.prior.favors as favors
from hitab.errors import HitabError
from hitab.prior._compiled import compiled
from hitab.prior.favors import FavorSetup, grants, simulate


def test_eq_3_1_by_hand() -> None:
    # alpha 1, beta 2, cost 2: having received 3, an agent grants while its cost so far plus
    # this favor's is at most 2 + 2 * 3 = 8.
    assert grants(1.0, 2.0, value_received=3.0, cost_granted=6.0, cost=2.0)
    assert not grants(1.0, 2.0, value_received=3.0, cost_granted=7.0, cost=2.0)
    # alpha -1: one favor per pair, whatever the other has done.
    assert grants(-1.0, 2.0, value_received=300.0, cost_granted=0.0, cost=2.0)
    assert not grants(-1.0, 2.0, value_received=300.0, cost_granted=2.0, cost=2.0)
    # beta below the cost: no first favor.
    assert not grants(1.0, 1.9, value_received=0.0, cost_granted=0.0, cost=2.0)


def _step(queue, value, cost, sizes, *, broker=None, uniforms=None, noise=0.0, agent=0):  # type: ignore[no-untyped-def]
    """One step of the kernel: one arrival of ``sizes`` tasks for ``agent``."""
    n = queue.shape[1]
    b = np.zeros(n, dtype=np.bool_) if broker is None else broker
    u = np.zeros((sizes, 3)) if uniforms is None else uniforms
    out = [np.zeros((1, 1), dtype=np.int64) for _ in range(4)]
    compiled(favors._favors_kernel)(
        queue,
        value,
        cost,
        np.zeros(1, dtype=np.int64),
        b,
        bool(b.any()),
        np.array([[1]], dtype=np.int64),
        np.array([agent], dtype=np.int64),
        np.array([sizes], dtype=np.int64),
        u,
        np.zeros(1, dtype=np.int64),
        np.zeros(1, dtype=np.int64),
        1,
        1.0,
        2.0,
        3.0,
        2.0,
        noise,
        False,
        *out,
    )
    return [int(x[0, 0]) for x in out]  # completed, queued, lost, favors


def test_a_favor_granted_under_eq_3_1_and_the_next_refused() -> None:
    # Two agents, queues of 1. Agent 1 has received 3 from agent 0 and granted it 6: it grants
    # one more (6 + 2 <= 2 + 2 * 3), then refuses (8 + 2 > 8).
    queue = np.array([[1, 0]], dtype=np.int64)
    value = np.zeros((1, 2, 2))
    cost = np.zeros((1, 2, 2))
    value[0, 1, 0], cost[0, 1, 0] = 3.0, 6.0
    done, waiting, lost, fav = _step(queue, value, cost, 1)
    assert (lost, fav) == (0, 1)
    assert cost[0, 1, 0] == 8.0
    assert value[0, 0, 1] == 3.0
    assert done == 2
    assert waiting == 0
    queue[0] = (1, 0)
    done, waiting, lost, fav = _step(queue, value, cost, 1)
    assert (lost, fav) == (1, 0)
    assert cost[0, 1, 0] == 8.0
    assert value[0, 0, 1] == 3.0


def test_noise_loses_the_value_not_the_cost() -> None:
    queue = np.array([[1, 0]], dtype=np.int64)
    value, cost = np.zeros((1, 2, 2)), np.zeros((1, 2, 2))
    _step(queue, value, cost, 1, uniforms=np.array([[0.0, 0.05, 0.0]]), noise=0.1)
    assert cost[0, 1, 0] == 2.0
    assert value[0, 0, 1] == 0.0


def test_a_brokered_favor() -> None:
    # Agent 0 is full and asks; agent 1, a broker, is full but would grant 0; agent 2 has room,
    # would not grant 0 (it has given 0 a lot already) but would grant the broker.
    queue = np.array([[1, 1, 0]], dtype=np.int64)
    value, cost = np.zeros((1, 3, 3)), np.zeros((1, 3, 3))
    cost[0, 2, 0] = 10.0
    broker = np.array([False, True, False])
    _, _, lost, fav = _step(queue, value, cost, 1, broker=broker)
    assert (lost, fav) == (0, 1)
    assert cost[0, 2, 1] == 2.0
    assert value[0, 1, 2] == 3.0
    assert cost[0, 1, 0] == 2.0
    assert value[0, 0, 1] == 3.0
    assert cost[0, 2, 0] == 10.0
    assert value[0, 0, 2] == 0.0


def test_runs_are_rows_seeded_apart() -> None:
    s = FavorSetup(agents=6, queue=3, steps=2000, batch=8.0, arrival_gap=8.0)
    three = simulate(s, 3, seed=5)
    two = simulate(s, 2, seed=5)
    assert np.array_equal(three.completed[:2], two.completed)
    assert np.array_equal(simulate(s, 3, seed=5).lost, three.lost)
    assert not np.array_equal(three.completed[0], three.completed[1])
    assert three.throughput.shape == (3, 20)
    assert (three.queue_length <= 3).all()


def test_compiled_and_interpreted_runs_agree(monkeypatch: pytest.MonkeyPatch) -> None:
    s = FavorSetup(
        agents=4,
        queue=2,
        steps=300,
        batch=5.0,
        arrival_gap=4.0,
        brokers=0.5,
        noise=0.2,
        assignment="random",
    )
    fast = simulate(s, 2, seed=1)
    monkeypatch.setattr(favors, "compiled", lambda fn: fn)
    slow = simulate(s, 2, seed=1)
    for a, b in zip(
        (fast.completed, fast.queued, fast.lost, fast.favors),
        (slow.completed, slow.queued, slow.lost, slow.favors),
        strict=True,
    ):
        assert np.array_equal(a, b)
    assert fast.favors.sum() > 0
    assert fast.lost.sum() > 0


def test_greedy_agents_grant_one_favor_per_pair() -> None:
    s = FavorSetup(agents=5, queue=2, alpha=-1.0, steps=5000, batch=20.0, arrival_gap=20.0)
    r = simulate(s, 2, seed=0)
    assert r.favors.sum(axis=1).max() <= 5 * 4  # one per ordered pair at most


@pytest.mark.parametrize(
    ("changes", "word"),
    [
        ({"agents": 1}, "at least 2 agents"),
        ({"queue": 0}, "queue"),
        ({"alpha": -2.0}, "alpha >= -1"),
        ({"noise": 1.5}, "noise"),
        ({"assignment": "sorted"}, "assignment"),
        ({"gap_of": "week"}, "gap_of"),
        ({"batch": 0.0}, "batch"),
        ({"beta": float("nan")}, "beta"),
    ],
)
def test_bad_setups_are_refused(changes: dict[str, object], word: str) -> None:
    with pytest.raises(HitabError, match=word):
        FavorSetup().replace(**changes)


def test_bad_run_arguments_are_refused() -> None:
    with pytest.raises(HitabError, match="runs"):
        simulate(FavorSetup(agents=2, steps=10), 0)
    with pytest.raises(HitabError, match="window"):
        simulate(FavorSetup(agents=2, steps=10), 1, window=3)
