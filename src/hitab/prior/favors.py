"""Favors under flexible reciprocal altruism (dissertation section 3.2, lines 520-593).

Agents on a factory floor each hold a queue of at most Q tasks and perform one task a step.
When tasks arrive for an agent whose queue is full, it asks the other agents, in random order,
for a favor: to put the task in their queue instead. Agent ``i`` grants agent ``j`` a favor when
Eq. 3.1 holds,

    beta + (1 + alpha) V[i, j] >= C[i, j] + cost,

with ``V[i, j]`` the value ``i`` has received from the favors ``j`` granted it and ``C[i, j]`` the
cost ``i`` has borne for the favors it granted ``j``. (The text names the value ``v_ij`` in its
definition and ``v_ji`` in Eq. 3.1, lines 534-540; both mean what ``j`` has done for ``i``.) The
grantor bears the task's cost (2) and the asker receives its value (3) (lines 551-553). If no
agent grants the favor, the task is lost.

Favor brokers (line 547): a broker that is asked, would grant, but has no room asks the others in
random order on the asker's behalf. The agent that takes the task records a favor granted to the
broker, the asker records one received from the broker, and the broker records both; the asker
and the agent that took the task change nothing between themselves.

Noise (lines 571, 579): with probability ``noise`` the agent a favor was done for does not record
its value (it believes the favor was not granted, while the grantor records its cost).

What the text leaves open, and :class:`FavorSetup` therefore chooses (each a field):

- arrivals: "Poisson with a mean of 100 timesteps" (line 553) is read by default as each agent's
  mean time between arrivals (``gap_of="agent"``). Arrivals are a Poisson process (a Poisson
  number a step); each brings a batch of tasks whose size is Poisson with mean ``batch`` and
  goes to the next agent in round-robin order, or to a uniformly random one. The batch size is
  not given; the default, 100, makes the load one task per agent and step, the least at which
  the queues can stay full, as Experiment 2 says they do (line 569). The other reading, 100
  steps between any two arrivals on the floor (``gap_of="floor"``), is the one under which 125
  agents have all received tasks by step 12,500 (line 579), but it loads each agent with
  ``batch / (100 agents)`` tasks a step;
- asking "another random agent, then another" (line 553) is asking without repetition, so the
  agent that takes the task is uniform over those that would; the simulation draws it directly;
- an agent's own tasks go to its own queue first; within a step, arrivals come first, then every
  agent with a task performs one.

Runs are rows: run ``r`` draws everything from ``default_rng(SeedSequence(seed, spawn_key=(r,)))``
(arrivals first, a chunk of steps at a time, then the uniforms of that chunk's tasks), so a run
does not depend on the others. The per-task loop is a kernel (:mod:`hitab.prior._compiled`):
each favor changes the queues and records the next one reads, so tasks cannot be batched.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.prior._compiled import compiled

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

ASSIGNMENTS = ("round-robin", "random")
"""How an arriving batch picks its agent (line 553; Experiment 3 compares them)."""

GAPS = ("agent", "floor")
"""Whose mean time between arrivals ``arrival_gap`` is: each agent's, or the whole floor's."""


@dataclass(frozen=True)
class FavorSetup:
    """One favors configuration (the defaults are Experiment 3's, line 573).

    Attributes:
        agents: how many agents.
        queue: Q, the most tasks an agent's queue holds.
        alpha: risk tolerance in Eq. 3.1 (-1: one favor per pair, ever).
        beta: initial altruism in Eq. 3.1.
        value: what a task is worth to its owner (3, line 553).
        cost: what performing a task costs (2, line 553).
        steps: the run's length.
        arrival_gap: the mean steps between arrivals (100, line 553).
        gap_of: ``"agent"`` (each agent's arrivals: the floor's rate is ``agents /
            arrival_gap``) or ``"floor"`` (all arrivals: the rate is ``1 / arrival_gap``).
        batch: the mean number of tasks an arrival brings (our choice; see the module).
        assignment: ``"round-robin"`` or ``"random"``.
        noise: the probability that a favor's value goes unrecorded.
        brokers: the share of agents that are favor brokers (the first ``round(brokers *
            agents)`` by index).
    """

    agents: int = 125
    queue: int = 10
    alpha: float = 1.0
    beta: float = 2.0
    value: float = 3.0
    cost: float = 2.0
    steps: int = 50_000
    arrival_gap: float = 100.0
    gap_of: str = "agent"
    batch: float = 100.0
    assignment: str = "round-robin"
    noise: float = 0.0
    brokers: float = 0.0

    def __post_init__(self) -> None:
        for name in ("agents", "queue", "steps"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise HitabError(f"favors setup: {name} must be a positive integer, got {v!r}")
        if self.agents < 2:
            raise HitabError(f"favors setup: favors need at least 2 agents, got {self.agents}")
        for name in ("alpha", "beta", "value", "cost", "arrival_gap", "batch", "noise", "brokers"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)):
                raise HitabError(f"favors setup: {name} must be a finite number, got {v!r}")
        if self.alpha < -1 or self.beta < 0 or self.value < 0 or self.cost < 0:
            raise HitabError(
                f"favors setup: need alpha >= -1 and beta, value, cost >= 0, got "
                f"{self.alpha}, {self.beta}, {self.value}, {self.cost}"
            )
        if self.arrival_gap <= 0 or self.batch <= 0:
            raise HitabError(
                f"favors setup: arrival_gap and batch must be positive, got "
                f"{self.arrival_gap} and {self.batch}"
            )
        if not (0 <= self.noise <= 1 and 0 <= self.brokers <= 1):
            raise HitabError(
                f"favors setup: noise and brokers are shares in [0, 1], got {self.noise} "
                f"and {self.brokers}"
            )
        if self.gap_of not in GAPS:
            raise HitabError(
                f"favors setup: gap_of must be one of {', '.join(GAPS)}, got {self.gap_of!r}"
            )
        if self.assignment not in ASSIGNMENTS:
            raise HitabError(
                f"favors setup: assignment must be one of {', '.join(ASSIGNMENTS)}, got "
                f"{self.assignment!r}"
            )

    def replace(self, **changes: object) -> FavorSetup:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    @property
    def rate(self) -> float:
        """Arrivals per step on the whole floor."""
        return (self.agents if self.gap_of == "agent" else 1) / self.arrival_gap

    @property
    def broker_count(self) -> int:
        """How many agents are brokers."""
        return round(self.brokers * self.agents)


def grants(
    alpha: float, beta: float, value_received: float, cost_granted: float, cost: float
) -> bool:
    """Eq. 3.1: whether an agent grants a favor of ``cost`` to an agent that has given it
    ``value_received`` and received ``cost_granted`` from it so far."""
    return beta + (1.0 + alpha) * value_received >= cost_granted + cost


@dataclass(frozen=True)
class FavorRuns:
    """What the runs of one configuration did, window by window (rows are runs).

    Attributes:
        setup: the configuration.
        window: steps per window.
        completed: tasks performed by all agents in each window, array of shape (runs,
            windows).
        queued: the sum over the window's steps of the tasks waiting in all queues after the
            step, array of shape (runs, windows).
        lost: tasks no agent took, array of shape (runs, windows).
        favors: favors granted (brokered ones included), array of shape (runs, windows).
    """

    setup: FavorSetup
    window: int
    completed: IntArray
    queued: IntArray
    lost: IntArray
    favors: IntArray

    @property
    def throughput(self) -> FloatArray:
        """Tasks completed per agent per window, array of shape (runs, windows)."""
        out: FloatArray = self.completed / self.setup.agents
        return out

    @property
    def queue_length(self) -> FloatArray:
        """The mean queue length per agent in each window, array of shape (runs, windows)."""
        out: FloatArray = self.queued / (self.setup.agents * self.window)
        return out


def _favors_kernel(
    queue: IntArray,
    value: FloatArray,
    cost: FloatArray,
    rr: IntArray,
    broker: NDArray[np.bool_],
    has_brokers: bool,
    ev_count: IntArray,
    ev_agent: IntArray,
    ev_size: IntArray,
    uniforms: FloatArray,
    ev_start: IntArray,
    task_start: IntArray,
    capacity: int,
    alpha: float,
    beta: float,
    task_value: float,
    task_cost: float,
    noise: float,
    round_robin: bool,
    completed: IntArray,
    queued: IntArray,
    lost: IntArray,
    favors: IntArray,
) -> None:
    """Advance every run over one chunk of steps.

    Args:
        queue: tasks in each agent's queue, array of shape (runs, agents), updated.
        value: V[i, j] of every run, array of shape (runs, agents, agents), updated.
        cost: C[i, j] of every run, array of shape (runs, agents, agents), updated.
        rr: each run's next round-robin agent, array of shape (runs,), updated.
        broker: which agents are brokers, array of shape (agents,).
        has_brokers: whether any agent is one.
        ev_count: arrivals at each step of the chunk, array of shape (runs, chunk).
        ev_agent: each arrival's agent when assignment is random (ignored for round robin),
            flat over runs: run ``r``'s arrivals start at ``ev_start[r]``.
        ev_size: tasks each arrival brings, flat like ``ev_agent``.
        uniforms: three uniform numbers per task (which agent takes it, noise, which agent a
            broker passes it to), array of shape (tasks, 3), flat over runs from
            ``task_start[r]``.
        ev_start: where each run's arrivals start in the flat arrays, shape (runs,).
        task_start: where each run's tasks start in ``uniforms``, shape (runs,).
        capacity: Q.
        alpha: Eq. 3.1's alpha.
        beta: Eq. 3.1's beta.
        task_value: a task's value to its owner.
        task_cost: a task's cost to whoever performs it.
        noise: the probability that a favor's value goes unrecorded.
        round_robin: round-robin assignment (else ``ev_agent``).
        completed: tasks performed, array of shape (runs, chunk), written.
        queued: tasks queued after each step, array of shape (runs, chunk), written.
        lost: tasks lost, array of shape (runs, chunk), written.
        favors: favors granted, array of shape (runs, chunk), written.
    """
    runs, n = queue.shape
    chunk = ev_count.shape[1]
    direct = np.empty(n, np.int64)
    via = np.empty(n, np.int64)
    takers = np.empty(n, np.int64)
    free = np.empty(n, np.int64)  # the agents with room, in a fixed order
    where = np.empty(n, np.int64)  # each agent's place in free, or -1
    scale = 1.0 + alpha
    for r in range(runs):
        e = ev_start[r]
        k = task_start[r]
        for t in range(chunk):
            n_free = 0
            for j in range(n):
                if queue[r, j] < capacity:
                    free[n_free] = j
                    where[j] = n_free
                    n_free += 1
                else:
                    where[j] = -1
            n_lost = 0
            n_fav = 0
            for _ in range(ev_count[r, t]):
                if round_robin:
                    a = rr[r]
                    rr[r] = (a + 1) % n
                else:
                    a = ev_agent[e]
                size = ev_size[e]
                e += 1
                for _ in range(size):
                    u0 = uniforms[k, 0]
                    u1 = uniforms[k, 1]
                    u2 = uniforms[k, 2]
                    k += 1
                    g = a
                    if queue[r, a] >= capacity:
                        # The agents with room that would grant a (Eq. 3.1) ...
                        n_direct = 0
                        for i in range(n_free):
                            j = free[i]
                            if beta + scale * value[r, j, a] >= cost[r, j, a] + task_cost:
                                direct[n_direct] = j
                                n_direct += 1
                        # ... and the full brokers that would, with someone to pass it to.
                        n_via = 0
                        if n_free > 0 and has_brokers:
                            for b in range(n):
                                if not (broker[b] and b != a and where[b] < 0):
                                    continue
                                if beta + scale * value[r, b, a] < cost[r, b, a] + task_cost:
                                    continue
                                for i in range(n_free):
                                    c = free[i]
                                    if beta + scale * value[r, c, b] >= cost[r, c, b] + task_cost:
                                        via[n_via] = b
                                        n_via += 1
                                        break
                        total = n_direct + n_via
                        if total == 0:
                            n_lost += 1
                            continue
                        n_fav += 1
                        pick = min(int(u0 * total), total - 1)
                        if pick < n_direct:
                            g = direct[pick]
                            cost[r, g, a] += task_cost
                            if u1 >= noise:
                                value[r, a, g] += task_value
                        else:
                            b = via[pick - n_direct]
                            n_take = 0
                            for i in range(n_free):
                                c = free[i]
                                if beta + scale * value[r, c, b] >= cost[r, c, b] + task_cost:
                                    takers[n_take] = c
                                    n_take += 1
                            g = takers[min(int(u2 * n_take), n_take - 1)]
                            cost[r, g, b] += task_cost
                            value[r, b, g] += task_value
                            cost[r, b, a] += task_cost
                            if u1 >= noise:
                                value[r, a, b] += task_value
                    queue[r, g] += 1
                    if queue[r, g] == capacity:  # g has no more room: out of free
                        i = where[g]
                        last = free[n_free - 1]
                        free[i] = last
                        where[last] = i
                        where[g] = -1
                        n_free -= 1
            done = 0
            waiting = 0
            for j in range(n):
                if queue[r, j] > 0:
                    queue[r, j] -= 1
                    done += 1
                waiting += queue[r, j]
            completed[r, t] = done
            queued[r, t] = waiting
            lost[r, t] = n_lost
            favors[r, t] = n_fav


_CHUNK = 1000
"""Steps drawn and simulated at a time (the draws of a run do not depend on it)."""


def simulate(
    setup: FavorSetup,
    runs: int,
    seed: int = 0,
    *,
    window: int = 100,
    progress: Callable[[int, int], None] | None = None,
) -> FavorRuns:
    """Run ``runs`` independent runs of one configuration.

    Args:
        setup: the configuration.
        runs: how many runs (rows).
        seed: the experiment's seed (run ``r`` uses ``SeedSequence(seed, spawn_key=(r,))``).
        window: steps per window of the counts; divides 1000 (a last, partial window of the
            run is dropped).
        progress: called with (steps done, steps) after every 1000 steps.

    Returns:
        the runs' counts, window by window.
    """
    if not isinstance(runs, int) or isinstance(runs, bool) or runs < 1:
        raise HitabError(f"favors: runs must be a positive integer, got {runs!r}")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise HitabError(f"favors: seed must be a non-negative integer, got {seed!r}")
    if not isinstance(window, int) or window < 1 or _CHUNK % window:
        raise HitabError(f"favors: window must divide {_CHUNK}, got {window!r}")
    n = setup.agents
    gens = [
        np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(r,))) for r in range(runs)
    ]
    queue = np.zeros((runs, n), dtype=np.int64)
    value = np.zeros((runs, n, n))
    cost = np.zeros((runs, n, n))
    rr = np.zeros(runs, dtype=np.int64)
    broker = np.zeros(n, dtype=np.bool_)
    broker[: setup.broker_count] = True
    windows = setup.steps // window
    sums = np.zeros((4, runs, windows), dtype=np.int64)
    kernel = compiled(_favors_kernel)
    for t0 in range(0, setup.steps, _CHUNK):
        t1 = min(t0 + _CHUNK, setup.steps)
        counts, agents, sizes, unis = [], [], [], []
        for g in gens:
            c = g.poisson(setup.rate, t1 - t0)
            e = int(c.sum())
            agents.append(g.integers(0, n, e))
            s = g.poisson(setup.batch, e)
            unis.append(g.random((int(s.sum()), 3)))
            counts.append(c)
            sizes.append(s)
        steps = np.zeros((4, runs, t1 - t0), dtype=np.int64)
        kernel(
            queue,
            value,
            cost,
            rr,
            broker,
            bool(broker.any()),
            np.stack(counts).astype(np.int64),
            np.concatenate(agents).astype(np.int64),
            np.concatenate(sizes).astype(np.int64),
            np.concatenate(unis),
            np.cumsum([0] + [len(s) for s in sizes[:-1]]).astype(np.int64),
            np.cumsum([0] + [len(u) for u in unis[:-1]]).astype(np.int64),
            setup.queue,
            float(setup.alpha),
            float(setup.beta),
            float(setup.value),
            float(setup.cost),
            float(setup.noise),
            setup.assignment == "round-robin",
            steps[0],
            steps[1],
            steps[2],
            steps[3],
        )
        full = (t1 - t0) // window
        w0 = t0 // window
        sums[:, :, w0 : w0 + full] = (
            steps[:, :, : full * window].reshape(4, runs, full, window).sum(-1)
        )
        if progress is not None:
            progress(t1, setup.steps)
    return FavorRuns(setup, window, sums[0], sums[1], sums[2], sums[3])


__all__ = ["ASSIGNMENTS", "FavorRuns", "FavorSetup", "grants", "simulate"]
