"""Running keepaway policies for a number of episodes and summarising them.

:func:`run_episodes` steps a runtime until every field has completed its share of episodes,
restarting the automata of the keepers whose field was reset (so every episode starts from
``start``), and keeps each field's first episodes only: taking the first ``n`` episodes to end
across many parallel fields would favour short ones. :func:`measure` does this for a baseline
by name, optionally split over worker processes (one world each, seeds spawned from the given
one), and :func:`summarise` gives means with Student-t 95 % intervals.
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np
from scipy import stats

from hitab.domains.keepaway.baselines import BASELINES
from hitab.domains.keepaway.world import KEEPERS, Episodes, Keepaway
from hitab.errors import HitabError
from hitab.model.features import FloatArray, IntArray
from hitab.runtime.base import Runtime
from hitab.runtime.policies import install_hand_coded
from hitab.runtime.vectorised import VectorisedRuntime


def run_episodes(world: Keepaway, runtime: Runtime, per_field: int) -> Episodes:
    """Step ``runtime`` until each of ``world``'s fields has ended ``per_field`` episodes.

    Args:
        world: the world the runtime runs (fresh or not: episodes already logged count).
        runtime: the keepers' runtime over ``world``.
        per_field: episodes each field must complete.

    Returns:
        the first ``per_field`` episodes of every field (``n_fields * per_field`` of them), in
        the order they ended.
    """
    if per_field < 1:
        raise HitabError(f"per_field must be at least 1, got {per_field}")
    done = np.bincount(world.episodes().field, minlength=world.n_fields)
    while done.min() < per_field:
        runtime.step()
        ended = world.restarted_agents()
        if ended.size:
            runtime.restart_agents(ended)
            done += np.bincount(np.unique(ended // KEEPERS), minlength=world.n_fields)
    return first_per_field(world.episodes(), per_field)


def first_per_field(episodes: Episodes, per_field: int) -> Episodes:
    """The first ``per_field`` episodes each field ended, keeping their order."""
    order = np.argsort(episodes.field, kind="stable")
    f = episodes.field[order]
    starts = np.searchsorted(f, f, side="left")
    rank = np.empty(len(f), dtype=np.intp)
    rank[order] = np.arange(len(f)) - starts
    keep = rank < per_field
    return Episodes(
        field=episodes.field[keep],
        seconds=episodes.seconds[keep],
        passes=episodes.passes[keep],
        taken=episodes.taken[keep],
        ended_at=episodes.ended_at[keep],
    )


def baseline_runtime(world: Keepaway, policy: str) -> VectorisedRuntime:
    """A runtime that runs the baseline ``policy`` (a key of
    :data:`~hitab.domains.keepaway.baselines.BASELINES`) for every keeper of ``world``."""
    make = BASELINES.get(policy)
    if make is None:
        raise HitabError(f"unknown keepaway baseline {policy!r}, expected one of {list(BASELINES)}")
    script = make()
    runtime = VectorisedRuntime(world, script.draft)
    install_hand_coded([runtime], [script])
    runtime.keep_transitions = False  # nobody reads them here
    return runtime


@dataclass(frozen=True)
class Summary:
    """Episodes of one policy: means with Student-t 95 % half-widths.

    Attributes:
        n: episodes.
        seconds: mean possession time (episode length), seconds.
        seconds_hw: its 95 % half-width.
        passes: mean completed passes per episode.
        passes_hw: its 95 % half-width.
        taken: the fraction of episodes the takers ended (the others left the region).
    """

    n: int
    seconds: float
    seconds_hw: float
    passes: float
    passes_hw: float
    taken: float


def _half_width(x: FloatArray | IntArray) -> float:
    n = len(x)
    if n < 2:
        return math.nan
    return float(stats.t.ppf(0.975, n - 1) * np.std(x, ddof=1) / math.sqrt(n))


def summarise(episodes: Episodes) -> Summary:
    """Means and 95 % intervals of ``episodes``."""
    if not len(episodes):
        raise HitabError("no episodes to summarise")
    return Summary(
        n=len(episodes),
        seconds=float(np.mean(episodes.seconds)),
        seconds_hw=_half_width(episodes.seconds),
        passes=float(np.mean(episodes.passes)),
        passes_hw=_half_width(episodes.passes),
        taken=float(np.mean(episodes.taken)),
    )


def _measure_one(policy: str, fields: int, per_field: int, speed: float, seed: int) -> Episodes:
    world = Keepaway(fields * KEEPERS, seed, taker_speed=speed)
    return run_episodes(world, baseline_runtime(world, policy), per_field)


def measure(
    policy: str,
    *,
    fields: int = 100,
    per_field: int = 2,
    taker_speed: float = 1.0,
    seed: int = 0,
    workers: int = 1,
) -> Episodes:
    """Run a baseline for ``fields * per_field`` episodes.

    Args:
        policy: ``"random"``, ``"hold"`` or ``"hand-coded"``.
        fields: fields played side by side (split evenly over the workers).
        per_field: episodes each field plays.
        taker_speed: the takers' speed factor.
        seed: seeds the worlds (worker ``i`` gets the ``i``-th seed spawned from it; one worker
            uses ``seed`` itself).
        workers: processes to run in.

    Returns:
        the episodes, worker by worker, each worker's in the order they ended.
    """
    if workers < 1 or fields < workers:
        raise HitabError(f"need 1 <= workers <= fields, got workers={workers}, fields={fields}")
    if workers == 1:
        return _measure_one(policy, fields, per_field, taker_speed, seed)
    seeds = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(workers)]
    shares = [fields // workers + (i < fields % workers) for i in range(workers)]
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        parts = list(
            pool.map(
                _measure_one,
                [policy] * workers,
                shares,
                [per_field] * workers,
                [taker_speed] * workers,
                seeds,
            )
        )
    offset = np.cumsum([0, *shares[:-1]])
    return Episodes(
        field=np.concatenate([e.field + o for e, o in zip(parts, offset, strict=True)]),
        seconds=np.concatenate([e.seconds for e in parts]),
        passes=np.concatenate([e.passes for e in parts]),
        taken=np.concatenate([e.taken for e in parts]),
        ended_at=np.concatenate([e.ended_at for e in parts]),
    )
