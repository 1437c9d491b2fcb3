"""Running keepaway policies for a number of episodes and summarising them.

:func:`run_episodes` steps a runtime until the first ``n`` episodes to start (across all
fields) have ended (the runtime restarts the automata of the keepers whose field was reset, so
every episode starts from ``start``); taking the first ``n`` episodes to *end* across many parallel
fields would favour short ones. :func:`measure` does this for a baseline by name, optionally
split over worker processes (one world each, seeds spawned from the given one), and
:func:`summarise` gives means with Student-t 95 % intervals.
"""

from __future__ import annotations

from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_all_start_methods, get_context
from typing import Any

import numpy as np

from hitab import stats
from hitab.domains.keepaway.baselines import BASELINES
from hitab.domains.keepaway.episodes import Episodes
from hitab.domains.keepaway.physics import ServerParams
from hitab.domains.keepaway.skills import PASS_END_SPEED
from hitab.domains.keepaway.teachers import Thresholds, scripts
from hitab.domains.keepaway.world import KEEPERS, ZERO_END_SPEED, Keepaway
from hitab.errors import HitabError
from hitab.learn.fitting import check_spec
from hitab.model.automaton import Catalog
from hitab.model.document import parse
from hitab.model.features import IntArray
from hitab.runtime.base import Runtime
from hitab.runtime.policies import install_hand_coded
from hitab.runtime.vectorised import VectorisedRuntime


def run_episodes(
    world: Keepaway, runtime: Runtime, n: int, max_seconds: float | None = None
) -> Episodes:
    """Step ``runtime`` until the first ``n`` episodes to start have all ended; return them.

    Episodes are ordered by when they started (then by field); whether an episode is among the
    first ``n`` depends only on the lengths of the episodes before it in its field, never on
    its own, so the sample is not biased toward short episodes (as the first ``n`` to *end*
    would be). The runtime restarts the automata of the keepers whose field was reset after
    every step (:meth:`Keepaway.episode_restarts`).

    Args:
        world: the world the runtime runs, fresh (no episode ended yet).
        runtime: the keepers' runtime over ``world``.
        n: the number of episodes.
        max_seconds: cut an episode that has lasted this long (marked ``cut``; its length
            is then a lower bound); None: never (an episode the takers never end would run
            for ever).

    Returns:
        the ``n`` episodes, in the order they ended.
    """
    if n < 1:
        raise HitabError(f"n must be at least 1, got {n}")
    if max_seconds is not None and not max_seconds > 0:
        raise HitabError(f"max_seconds must be positive, got {max_seconds}")
    cap = None if max_seconds is None else round(max_seconds / world.params.cycle_seconds)
    if len(world.episodes()):
        raise HitabError(
            f"run_episodes needs a fresh world, got one with {len(world.episodes())} episodes"
        )
    fields = np.arange(world.n_fields)
    while True:
        runtime.step()
        if cap is not None and (world.cycles >= cap).any():
            world.cut_episodes(np.flatnonzero(world.cycles >= cap))
            runtime.restart_episodes()
        if not world.restarted.any():
            continue
        done = world.episodes()
        if len(done) + world.n_fields < n:
            continue  # fewer than n episodes have started
        running = (world.t - world.cycles) * world.n_fields + fields  # start time, then field
        keys = _start_keys(done, world)
        kth = np.partition(np.concatenate([keys, running]), n - 1)[n - 1]
        if running.min() > kth:
            return done.select(keys <= kth)


def _start_keys(done: Episodes, world: Keepaway) -> IntArray:
    """Episodes' order of starting: start time x fields + field."""
    cycles = np.rint(done.seconds / world.params.cycle_seconds).astype(np.intp)
    out: IntArray = (done.ended_at - cycles) * world.n_fields + done.field
    return out


@dataclass(frozen=True)
class Keepers:
    """What every keeper of a measurement runs, in a form worker processes can receive.

    Exactly one of:

    Attributes:
        baseline: a baseline by name (a key of
            :data:`~hitab.domains.keepaway.baselines.BASELINES`).
        document: a trained top level with every automaton it runs (a ``hitab.automaton/1``
            document, JSON-able).
        rules: a decomposition (``"A"`` or ``"B"``, or another key of
            :data:`~hitab.domains.keepaway.teachers.RULES`) run as its demonstrator's rules,
            hand-coded (what the trained automata were taught).
        thresholds: the rules' thresholds (default: the demonstrator's).
    """

    baseline: str | None = None
    document: Mapping[str, Any] | None = None
    rules: str | None = None
    thresholds: Thresholds | None = None

    def __post_init__(self) -> None:
        given = [x is not None for x in (self.baseline, self.document, self.rules)]
        if sum(given) != 1:
            raise HitabError("Keepers needs exactly one of baseline, document and rules")

    def runtime(self, world: Keepaway) -> VectorisedRuntime:
        """A runtime running these keepers over ``world``."""
        if self.baseline is not None:
            return baseline_runtime(world, self.baseline)
        if self.document is not None:
            main, catalog = parse(dict(self.document), Keepaway.VOCABULARY, check_spec=check_spec)
            runtime = VectorisedRuntime(world, main, catalog)
        else:
            rules = scripts(str(self.rules), self.thresholds)
            catalog = Catalog(Keepaway.VOCABULARY, [s.draft for s in rules[:-1]])
            runtime = VectorisedRuntime(world, rules[-1].draft, catalog)
            install_hand_coded([runtime], rules)
        runtime.keep_transitions = False  # nobody reads them here
        return runtime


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
        taken: the fraction of episodes the takers ended (the others left the region or
            were cut).
        cut: the fraction cut at a length cap (:func:`run_episodes`).
    """

    n: int
    seconds: float
    seconds_hw: float
    passes: float
    passes_hw: float
    taken: float
    cut: float = 0.0


def summarise(episodes: Episodes) -> Summary:
    """Means and 95 % intervals of ``episodes`` (:func:`hitab.stats.mean_ci`, as every report)."""
    if not len(episodes):
        raise HitabError("no episodes to summarise")
    seconds, seconds_hw = stats.mean_ci(episodes.seconds)
    passes, passes_hw = stats.mean_ci(episodes.passes)
    return Summary(
        n=len(episodes),
        seconds=seconds,
        seconds_hw=seconds_hw,
        passes=passes,
        passes_hw=passes_hw,
        taken=float(np.mean(episodes.taken)),
        cut=float(np.mean(episodes.cut)),
    )


NOISE = ("all", "actions", "none")
"""How much of the server's noise a world has: all of it (the default), only the actions'
(players see the true state: :meth:`ServerParams.exact_senses`), none (:meth:`ServerParams.
quiet`)."""


@dataclass(frozen=True)
class Settings:
    """How test worlds are set up, besides their seed, fields and takers' speed: the
    :class:`Keepaway` options (their defaults are the headline's; the others are ablations).

    Attributes:
        pass_end_speed: decomposition A's ``pass`` (0: the framework's zero-end-speed kick).
        pass_and_yell_end_speed: decomposition B's ``pass-and-yell`` (the framework's 1.2).
        noise: one of :data:`NOISE`.
        ball_collisions: the server's ball-player collisions.
        held_ball_at_rest: the framework's world model's rule for a ball an opponent holds.
    """

    pass_end_speed: float = ZERO_END_SPEED
    pass_and_yell_end_speed: float = PASS_END_SPEED
    noise: str = "all"
    ball_collisions: bool = False
    held_ball_at_rest: bool = True

    def __post_init__(self) -> None:
        if self.noise not in NOISE:
            raise HitabError(f"noise must be one of {NOISE}, got {self.noise!r}")

    def params(self) -> ServerParams:
        """The server's parameters these settings give."""
        p = ServerParams()
        return {"all": p, "actions": p.exact_senses(), "none": p.quiet()}[self.noise]

    def world(self, n_agents: int, seed: int, taker_speed: float) -> Keepaway:
        """A world with these settings."""
        return Keepaway(
            n_agents,
            seed,
            taker_speed=taker_speed,
            params=self.params(),
            pass_end_speed=self.pass_end_speed,
            pass_and_yell_end_speed=self.pass_and_yell_end_speed,
            ball_collisions=self.ball_collisions,
            held_ball_at_rest=self.held_ball_at_rest,
        )

    def label(self) -> str:
        """What differs from the defaults, in words ("" for none)."""
        default = Settings()
        words = []
        if self.pass_end_speed != default.pass_end_speed:
            words.append(f"A's pass ending at {self.pass_end_speed:g} m/cycle")
        if self.pass_and_yell_end_speed != default.pass_and_yell_end_speed:
            words.append(f"B's pass ending at {self.pass_and_yell_end_speed:g} m/cycle")
        if self.noise != default.noise:
            words.append({"actions": "no sensor noise", "none": "no noise"}[self.noise])
        if self.ball_collisions:
            words.append("ball collisions")
        if not self.held_ball_at_rest:
            words.append("a held ball's path predicted")
        return ", ".join(words)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (:meth:`from_dict` reads it back)."""
        return {
            "pass_end_speed": self.pass_end_speed,
            "pass_and_yell_end_speed": self.pass_and_yell_end_speed,
            "noise": self.noise,
            "ball_collisions": self.ball_collisions,
            "held_ball_at_rest": self.held_ball_at_rest,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Settings:
        """Read :meth:`to_dict`'s form."""
        try:
            return cls(**dict(d))
        except TypeError as e:
            raise HitabError(f"not keepaway settings: {e}") from None


def _measure_one(
    keepers: Keepers,
    fields: int,
    n: int,
    speed: float,
    seed: int,
    settings: Settings,
    max_seconds: float | None,
) -> Episodes:
    world = settings.world(fields * KEEPERS, seed, speed)
    return run_episodes(world, keepers.runtime(world), n, max_seconds)


def measure(
    policy: str | Keepers,
    *,
    episodes: int = 200,
    fields: int = 100,
    taker_speed: float = 1.0,
    seed: int = 0,
    workers: int = 1,
    settings: Settings | None = None,
    max_seconds: float | None = None,
) -> Episodes:
    """Run keepers for ``episodes`` episodes (:func:`run_episodes`).

    Args:
        policy: what the keepers run; a string names a baseline (``"random"``, ``"hold"`` or
            ``"hand-coded"``).
        episodes: how many (split evenly over the workers).
        fields: fields played side by side (split evenly over the workers).
        taker_speed: the takers' speed factor.
        seed: seeds the worlds (worker ``i`` gets the ``i``-th seed spawned from it; one worker
            uses ``seed`` itself).
        workers: processes to run in.
        settings: the worlds' settings (default: the headline's, :class:`Settings`).
        max_seconds: cut episodes that last this long (:func:`run_episodes`); None: never.

    Returns:
        the episodes, worker by worker, each worker's in the order they ended (fields are
        numbered across workers).
    """
    settings = settings if settings is not None else Settings()
    if workers < 1 or fields < workers or episodes < workers:
        raise HitabError(
            f"need 1 <= workers <= fields and workers <= episodes, got workers={workers}, "
            f"fields={fields}, episodes={episodes}"
        )
    keepers = policy if isinstance(policy, Keepers) else Keepers(baseline=policy)
    if keepers.baseline is not None and keepers.baseline not in BASELINES:
        raise HitabError(
            f"unknown keepaway baseline {keepers.baseline!r}, expected one of {list(BASELINES)}"
        )
    if workers == 1:
        return _measure_one(keepers, fields, episodes, taker_speed, seed, settings, max_seconds)
    seeds = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(workers)]

    def split(total: int) -> list[int]:
        return [total // workers + (i < total % workers) for i in range(workers)]

    shares = split(fields)
    # Fork where there is one: spawning would re-run the caller's main module in each worker.
    method = "fork" if "fork" in get_all_start_methods() else "spawn"
    with ProcessPoolExecutor(workers, mp_context=get_context(method)) as pool:
        parts = list(
            pool.map(
                _measure_one,
                [keepers] * workers,
                shares,
                split(episodes),
                [taker_speed] * workers,
                seeds,
                [settings] * workers,
                [max_seconds] * workers,
            )
        )
    return Episodes.concatenate(parts, [int(o) for o in np.cumsum([0, *shares[:-1]])])
