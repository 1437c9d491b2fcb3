"""The CTO world: runs seeded as rows, the measure's bounds, compiled against interpreted."""

from __future__ import annotations

import numpy as np
import pytest

import hitab.prior.cto as cto
from hitab.errors import HitabError
from hitab.prior.cto import Planner, Setup, observed, simulate

TINY = Setup(observers=4, targets=6, field=40.0, steps=40, subset_size=2, iterations=30)


@pytest.mark.parametrize("planner", list(Planner))
def test_runs_are_rows_seeded_apart(planner: Planner) -> None:
    three = simulate(TINY, planner, 3, seed=2)
    assert np.array_equal(simulate(TINY, planner, 2, seed=2), three[:2])
    assert np.array_equal(simulate(TINY, planner, 3, seed=2), three)
    assert len(set(three.tolist())) > 1
    assert ((three >= 0) & (three <= TINY.targets)).all()


def test_a_range_covering_the_field_observes_every_target() -> None:
    wide = TINY.replace(sensor_range=60.0)  # more than the field's diagonal
    assert (simulate(wide, Planner.KMEANS, 2) == TINY.targets).all()


def test_observed_counts_each_target_once() -> None:
    obs = np.array([[[0.0, 0.0], [1.0, 0.0]]])
    tgt = np.array([[[0.5, 0.0], [3.0, 0.0], [1.0, 1.0]]])
    assert observed(obs, tgt, 1.5).tolist() == [2]  # (0.5, 0) is seen by both: counted once
    assert observed(obs, tgt, 2.0).tolist() == [3]  # (3, 0) at exactly the range counts


def test_compiled_and_interpreted_runs_agree(monkeypatch: pytest.MonkeyPatch) -> None:
    fast = [simulate(TINY, p, 2, seed=3) for p in Planner]
    monkeypatch.setattr(cto, "compiled", lambda fn: fn)
    slow = [simulate(TINY, p, 2, seed=3) for p in Planner]
    for a, b in zip(fast, slow, strict=True):
        assert np.array_equal(a, b)


def test_planners_get_independent_streams() -> None:
    w1, _ = cto.streams(0, Planner.KMEANS, 1)
    w2, _ = cto.streams(0, Planner.HILL, 1)
    assert not np.array_equal(w1[0].random(3), w2[0].random(3))


@pytest.mark.parametrize(
    ("changes", "word"),
    [
        ({"subset_size": 5}, "divide"),
        ({"observers": 0}, "observers"),
        ({"field": -1.0}, "field"),
        ({"box_shrink": 1.5}, "box_shrink"),
        ({"update_rate": 2.5}, "update_rate"),
        ({"sensor_range": float("inf")}, "sensor_range"),
    ],
)
def test_bad_setups_are_refused(changes: dict[str, object], word: str) -> None:
    with pytest.raises(HitabError, match=word):
        Setup().replace(**changes)


def test_bad_run_arguments_are_refused() -> None:
    with pytest.raises(HitabError, match="runs"):
        simulate(TINY, Planner.KMEANS, 0)
    with pytest.raises(HitabError, match="seed"):
        simulate(TINY, Planner.KMEANS, 1, seed=-1)
