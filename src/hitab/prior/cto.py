"""Cooperative target observation with tunable decentralisation (dissertation section 3.1,
lines 342-518).

N observers try to keep as many of M targets as possible within their observation range R, in
a bounded, obstacle-free square field. Targets wander: each heads for a point drawn in a box a
quarter of the field's width and height around it (clipped to the field), and draws a new one
on arrival or after 100 steps (line 360). Every ``update_rate`` steps the observers plan new
destinations with one of three planners, run separately on each subset of observers (line 366):
K-means, hill-climbing, or K-means followed by hill-climbing (:mod:`hitab.prior.planners`).
Between plans an observer heads for its destination and waits there. The measure is the mean
over the steps of the number of targets within R of at least one observer (line 424).

What the dissertation does not state, and :class:`Setup` therefore chooses (its defaults; the
experiment's report states them and measures the tables' sensitivity to them): the numbers of
observers and targets, the field's size, the run length, the observers' speed (1 a step; the
target speeds 0.1-0.9 are read as fractions of it, line 352 says observers are faster), the
K-means step size and stopping rule, where the mutation box is centred, and that the observers
are split into subsets by index (line 350: "independent of location", static).

Runs are rows of the arrays. Run ``r`` of a planner draws everything from two
:class:`numpy.random.Generator` streams of ``SeedSequence(seed, spawn_key=(planner, r))``: one
for the world (initial positions and the targets' destinations), one for the planner (the
hill-climber's mutations). A run therefore does not depend on the other rows, and the planners'
runs are independent samples, as the Welch tests of the tables assume.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.prior._compiled import compiled
from hitab.prior.planners import count_observed, hill_climb, kmeans

FloatArray = NDArray[np.float64]


class Planner(enum.Enum):
    """How the observers choose their destinations (lines 366-418)."""

    KMEANS = "kmeans"
    """K-means with subsets: each observer goes to its cluster centre."""
    HILL = "hill-climbing"
    """Hill-climbing with subsets from the observers' positions, then greedy assignment."""
    COMBINED = "combined"
    """K-means, then hill-climbing from K-means' destinations (lines 362-364)."""


_CODE = {Planner.KMEANS: 0, Planner.HILL: 1, Planner.COMBINED: 2}


@dataclass(frozen=True)
class Setup:
    """One CTO configuration. The first four fields and the rest after ``update_rate`` are
    choices where the dissertation is silent (see the module docstring); the defaults of
    ``sensor_range``, ``target_speed`` and ``update_rate`` are line 432's.

    Attributes:
        observers: N.
        targets: M (more than N, line 352).
        field: the square field's side.
        steps: the length of a run.
        sensor_range: R.
        target_speed: distance a target moves per step.
        update_rate: steps between plans (alpha, line 362).
        subset_size: observers per subset (12 in Tables 3.1-3.3, line 448); divides N.
        observer_speed: distance an observer moves per step.
        target_horizon: steps before a target draws a new destination (100, line 360).
        target_box: the side of a target's destination box, as a fraction of the field (1/4).
        iterations: hill-climbing iterations per subset and plan (1000, line 368).
        box_start: the mutation box's first side, as a fraction of the field (1/2, line 372).
        box_shrink: its side is multiplied by this each iteration (1 % smaller, line 374).
        box_min: its smallest side, as a fraction of the field (1/10, line 374).
        box_on_candidate: centre the box on the mutated observer's candidate destination
            (True) or on the observer itself (False).
        kmeans_step: the K-means step size alpha (line 412).
        kmeans_tolerance: K-means stops when no centre moves this far in an iteration.
        kmeans_iterations: the most K-means iterations of one plan.
    """

    observers: int = 24
    targets: int = 48
    field: float = 150.0
    steps: int = 1500
    sensor_range: float = 15.0
    target_speed: float = 0.5
    update_rate: int = 10
    subset_size: int = 12
    observer_speed: float = 1.0
    target_horizon: int = 100
    target_box: float = 0.25
    iterations: int = 1000
    box_start: float = 0.5
    box_shrink: float = 0.99
    box_min: float = 0.1
    box_on_candidate: bool = True
    kmeans_step: float = 0.25
    kmeans_tolerance: float = 1e-3
    kmeans_iterations: int = 1000

    def __post_init__(self) -> None:
        counts = {
            "observers": self.observers,
            "targets": self.targets,
            "steps": self.steps,
            "update_rate": self.update_rate,
            "subset_size": self.subset_size,
            "target_horizon": self.target_horizon,
            "kmeans_iterations": self.kmeans_iterations,
        }
        for name, value in counts.items():
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise HitabError(f"CTO setup: {name} must be a positive integer, got {value!r}")
        if self.iterations < 0:
            raise HitabError(f"CTO setup: iterations must be >= 0, got {self.iterations}")
        if self.observers % self.subset_size:
            raise HitabError(
                f"CTO setup: subset_size must divide observers, got {self.subset_size} "
                f"and {self.observers}"
            )
        positive = {
            "field": self.field,
            "sensor_range": self.sensor_range,
            "target_speed": self.target_speed,
            "observer_speed": self.observer_speed,
            "target_box": self.target_box,
            "box_start": self.box_start,
            "box_min": self.box_min,
            "kmeans_step": self.kmeans_step,
            "kmeans_tolerance": self.kmeans_tolerance,
        }
        for name, x in positive.items():
            if not (isinstance(x, int | float) and math.isfinite(x) and x > 0):
                raise HitabError(f"CTO setup: {name} must be a positive number, got {x!r}")
        if not 0 < self.box_shrink <= 1 or self.kmeans_step > 1:
            raise HitabError(
                f"CTO setup: box_shrink must be in (0, 1] and kmeans_step at most 1, got "
                f"{self.box_shrink} and {self.kmeans_step}"
            )

    def replace(self, **changes: object) -> Setup:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    @property
    def members(self) -> NDArray[np.int64]:
        """The observers of each subset, by index: array of shape (subsets, subset_size)."""
        return np.arange(self.observers, dtype=np.int64).reshape(-1, self.subset_size)


def streams(seed: int, planner: Planner, runs: int) -> tuple[list[np.random.Generator], ...]:
    """The world and planner generators of runs ``0 .. runs - 1`` (see the module docstring)."""
    world, plan = [], []
    for r in range(runs):
        w, p = np.random.SeedSequence(seed, spawn_key=(_CODE[planner], r)).spawn(2)
        world.append(np.random.default_rng(w))
        plan.append(np.random.default_rng(p))
    return world, plan


def plan(
    setup: Setup,
    planner: Planner,
    obs: FloatArray,
    tgt: FloatArray,
    generators: list[np.random.Generator],
) -> FloatArray:
    """New destinations of every observer of every run.

    Args:
        setup: the configuration.
        planner: which planner.
        obs: the observers' positions, array of shape (runs, N, 2).
        tgt: the targets' positions, array of shape (runs, M, 2).
        generators: each run's planner generator (hill-climbing draws from them).

    Returns:
        array of shape (runs, N, 2).
    """
    members = setup.members
    obs = np.ascontiguousarray(obs, dtype=np.float64)
    tgt = np.ascontiguousarray(tgt, dtype=np.float64)
    start = obs.copy()
    if planner is not Planner.HILL:
        compiled(kmeans)(
            obs,
            tgt,
            members,
            float(setup.kmeans_step),
            float(setup.kmeans_tolerance),
            setup.kmeans_iterations,
            start,
        )
        if planner is Planner.KMEANS:
            return start
    shape = (members.shape[0], setup.iterations, 3)
    draws = np.stack([g.random(shape) for g in generators])
    out = obs.copy()
    compiled(hill_climb)(
        obs,
        tgt,
        start,
        members,
        draws,
        float(setup.sensor_range),
        float(setup.field),
        float(setup.box_start),
        float(setup.box_shrink),
        float(setup.box_min),
        bool(setup.box_on_candidate),
        out,
    )
    return out


def _towards(pos: FloatArray, dest: FloatArray, speed: float) -> FloatArray:
    delta = dest - pos
    dist = np.sqrt((delta**2).sum(-1, keepdims=True))
    arrive = dist <= speed
    with np.errstate(invalid="ignore", divide="ignore"):
        moved = pos + delta * (speed / dist)
    return np.where(arrive, dest, moved)


def observed(obs: FloatArray, tgt: FloatArray, sensor_range: float) -> NDArray[np.int64]:
    """Targets within ``sensor_range`` of at least one observer, per run (each counted once).

    Args:
        obs: array of shape (runs, N, 2).
        tgt: array of shape (runs, M, 2).

    Returns:
        array of shape (runs,).
    """
    out = np.zeros(obs.shape[0], dtype=np.int64)
    compiled(count_observed)(
        np.ascontiguousarray(obs, dtype=np.float64),
        np.ascontiguousarray(tgt, dtype=np.float64),
        float(sensor_range),
        out,
    )
    return out


_CHUNK = 100
"""Steps of target draws taken from a run's world generator at once (the stream is the same
whatever the chunk, so the update rate does not change the targets' draws)."""


def simulate(setup: Setup, planner: Planner, runs: int, seed: int = 0) -> FloatArray:
    """Run ``runs`` independent runs of one planner; the mean targets observed of each.

    Args:
        setup: the configuration.
        planner: how the observers plan.
        runs: how many runs (rows).
        seed: the experiment's seed (run ``r`` is seeded as the module docstring says).

    Returns:
        array of shape (runs,): each run's mean over its steps of the targets observed.
    """
    if not isinstance(runs, int) or runs < 1:
        raise HitabError(f"CTO: runs must be a positive integer, got {runs!r}")
    if not isinstance(seed, int) or seed < 0:
        raise HitabError(f"CTO: seed must be a non-negative integer, got {seed!r}")
    world, planners = streams(seed, planner, runs)
    size = setup.field
    n, m = setup.observers, setup.targets
    obs = np.stack([g.random((n, 2)) for g in world]) * size
    tgt = np.stack([g.random((m, 2)) for g in world]) * size
    tdest = tgt.copy()
    age = np.full((runs, m), setup.target_horizon, dtype=np.int64)
    odest = obs.copy()
    half = setup.target_box * size / 2
    total = np.zeros(runs)
    draws = np.empty((runs, 0, m, 2))
    for t in range(setup.steps):
        if t % _CHUNK == 0:
            k = min(_CHUNK, setup.steps - t)
            draws = np.stack([g.random((k, m, 2)) for g in world])
        if t % setup.update_rate == 0:
            odest = plan(setup, planner, obs, tgt, planners)
        need = (age >= setup.target_horizon) | (tdest == tgt).all(axis=-1)
        if need.any():
            lo = np.maximum(tgt - half, 0.0)
            hi = np.minimum(tgt + half, size)
            fresh = lo + draws[:, t % _CHUNK] * (hi - lo)
            tdest = np.where(need[..., None], fresh, tdest)
            age = np.where(need, 0, age)
        tgt = _towards(tgt, tdest, setup.target_speed)
        age += 1
        obs = _towards(obs, odest, setup.observer_speed)
        total += observed(obs, tgt, setup.sensor_range)
    return total / setup.steps


__all__ = ["Planner", "Setup", "observed", "plan", "simulate", "streams"]
