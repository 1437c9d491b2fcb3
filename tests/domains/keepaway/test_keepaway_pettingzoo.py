"""The keepaway ParallelEnv passes PettingZoo's API test and plays real episodes."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import parallel_api_test

from hitab.domains.keepaway.pettingzoo_env import HOLD, KeepawayParallelEnv


def test_parallel_api() -> None:
    parallel_api_test(KeepawayParallelEnv(), num_cycles=400)


def test_observations_and_an_episode() -> None:
    env = KeepawayParallelEnv()
    obs, _ = env.reset(seed=3)
    assert set(obs) == set(env.possible_agents)
    assert all(o.shape == (13,) and o.dtype == np.float32 for o in obs.values())
    total = 0.0
    for _ in range(2000):
        _, rew, term, _, _ = env.step({a: HOLD for a in env.agents})
        total += rew["keeper_0"]
        if not env.agents:
            break
    assert any(term.values())
    assert 0.3 < total < 60.0  # one episode of Always Hold, in seconds


def test_reset_with_a_seed_repeats() -> None:
    a, _ = KeepawayParallelEnv().reset(seed=5)
    b, _ = KeepawayParallelEnv().reset(seed=5)
    assert all(np.array_equal(a[k], b[k]) for k in a)
