"""The framework's baselines run as hand-coded automata; hand-coded beats Random and Always
Hold; episodes are measured without a bias toward short ones."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from hitab.domains.keepaway import Keepaway
from hitab.domains.keepaway.baselines import BASELINES, hand_coded_choice
from hitab.domains.keepaway.evaluation import (
    baseline_runtime,
    measure,
    run_episodes,
    summarise,
)


@pytest.fixture(scope="module")
def runs() -> dict[str, np.ndarray]:
    return {name: measure(name, episodes=200, fields=40, seed=7).seconds for name in BASELINES}


def test_each_baseline_runs(runs: dict[str, np.ndarray]) -> None:
    for name, seconds in runs.items():
        assert len(seconds) == 200, name
        assert np.all(seconds > 0), name


def test_hand_coded_beats_random_and_always_hold(runs: dict[str, np.ndarray]) -> None:
    """A seeded check, decisive at 200 episodes each (Welch's t-test, p < 1e-6)."""
    hand = runs["hand-coded"]
    for other in ("random", "hold"):
        t = stats.ttest_ind(hand, runs[other], equal_var=False, alternative="greater")
        assert t.pvalue < 1e-6, (other, hand.mean(), runs[other].mean())


def test_the_hand_coded_choice() -> None:
    """Hold when the nearest taker is beyond 5 m; else the first best of 90, s1, s2."""
    near = np.array([6.0, 4.0, 4.0, 4.0, 4.0])
    s1 = np.array([200.0, 80.0, 100.0, 100.0, 100.0])
    s2 = np.array([300.0, 85.0, 95.0, 100.0, 120.0])
    cases = hand_coded_choice(near, (s1, s2))
    pick = np.full(5, "", dtype=object)
    for cond, to in reversed(cases):
        pick[cond] = to
    assert pick.tolist() == ["hold", "hold", "pass-1", "pass-1", "pass-2"]


def test_passes_are_followed_through() -> None:
    """A keeper that started to pass keeps passing while the ball is kickable."""
    script = BASELINES["random"]()
    f = {
        "ball-is-kickable": np.array([1.0, 1.0, 0.0]),
        "fastest-to-ball": np.array([0.0, 0.0, 1.0]),
        "random-draw": np.array([0.1, 0.1, 0.1]),
    }
    chosen = script.decide("pass-2", f, 3)
    names = [script.draft.state_names[i] for i in chosen]
    assert names == ["pass-2", "pass-2", "intercept"]
    chosen = script.decide("hold", f, 3)
    assert [script.draft.state_names[i] for i in chosen] == ["hold", "hold", "intercept"]


def test_run_episodes_restarts_the_automata() -> None:
    w = Keepaway(30, 2)
    rt = baseline_runtime(w, "hand-coded")
    e = run_episodes(w, rt, 25)
    assert len(e) == 25
    ended = np.flatnonzero(w.restarted)
    stacks = rt.stacks()
    if ended.size:
        assert np.all(stacks[ended, 0] == 0)  # back in start after the reset
    s = summarise(e)
    assert s.n == 25
    assert s.seconds > 0
    assert s.seconds_hw > 0


def test_the_first_episodes_to_start_are_taken() -> None:
    """Every returned episode started no later than any episode left out."""
    w = Keepaway(15, 4)
    e = run_episodes(w, baseline_runtime(w, "random"), 12)
    starts = e.ended_at - np.rint(e.seconds / 0.1).astype(int)
    everything = w.episodes()
    all_starts = everything.ended_at - np.rint(everything.seconds / 0.1).astype(int)
    left_out = np.setdiff1d(np.arange(len(everything)), np.flatnonzero(np.isin(all_starts, starts)))
    running = w.t - w.cycles
    assert starts.max() <= min(all_starts[left_out].min(initial=10**9), running.min())


def test_measure_splits_over_workers() -> None:
    e = measure("hold", episodes=30, fields=6, workers=2, seed=3)
    assert len(e) == 30
    assert set(e.field.tolist()) <= set(range(6))
    with pytest.raises(ValueError, match="unknown keepaway baseline"):
        measure("dribble", episodes=3, fields=1)
