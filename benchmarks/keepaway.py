"""Keepaway speed: episodes of the framework's hand-coded keepers, on two cores.

Workload: ``--episodes`` (10,000) episodes of 3 v 2 keepaway with the hand-coded policy (the
framework's, as a hand-coded HiTAB automaton run by the vectorised runtime), takers at
``--taker-speed`` (full speed), played on ``--fields`` (1,000) fields side by side, split over
``--workers`` (2) processes. The episodes are the first to start (``run_episodes``), so the time
includes waiting for the longest of them to end.

Times: each worker's process CPU time (what an idle two-core machine would take is the larger
of the two, printed as ``cpu_s_max``; the target is 10,000 episodes in under 120 s) and the
wall-clock time of the whole run (on a shared machine this is longer). Rates: episodes per
second and agent-steps per second (keepers x cycles; the takers are the world's own), by both.

Usage: ``python benchmarks/keepaway.py [--episodes 10000] [--fields 1000] [--workers 2]``.
The last line printed is a JSON object with the figures.
"""

from __future__ import annotations

import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np

import _cli
from hitab.domains.keepaway import Episodes, Keepaway
from hitab.domains.keepaway.evaluation import baseline_runtime, run_episodes, summarise


@dataclass(frozen=True)
class Share:
    """One worker's run: its episodes, cycles stepped, agents and CPU seconds."""

    episodes: Episodes
    steps: int
    agents: int
    cpu: float


def work(policy: str, fields: int, n: int, speed: float, seed: int) -> Share:
    """Run ``n`` episodes on ``fields`` fields; timed by this process's CPU clock."""
    c0 = time.process_time()
    world = Keepaway(3 * fields, seed, taker_speed=speed)
    episodes = run_episodes(world, baseline_runtime(world, policy), n)
    return Share(episodes, world.t, world.n_agents, time.process_time() - c0)


def split(total: int, parts: int) -> list[int]:
    """``total`` in ``parts`` near-equal shares."""
    return [total // parts + (i < total % parts) for i in range(parts)]


def main() -> None:
    ap = _cli.parser(__doc__)
    ap.add_argument("--episodes", type=_cli.positive, default=10_000)
    ap.add_argument("--fields", type=_cli.positive, default=1000)
    ap.add_argument("--workers", type=_cli.positive, default=2)
    ap.add_argument("--taker-speed", type=float, default=1.0)
    ap.add_argument("--policy", default="hand-coded")
    ap.add_argument("--seed", type=_cli.non_negative, default=0)
    args = ap.parse_args()
    w = args.workers
    seeds = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(args.seed).spawn(w)]
    jobs = (
        [args.policy] * w,
        split(args.fields, w),
        split(args.episodes, w),
        [args.taker_speed] * w,
        seeds,
    )
    t0 = time.perf_counter()
    if w == 1:
        shares = [work(*(j[0] for j in jobs))]
    else:
        with ProcessPoolExecutor(w, mp_context=get_context("fork")) as pool:
            shares = list(pool.map(work, *jobs))
    wall = time.perf_counter() - t0
    episodes = Episodes.concatenate([s.episodes for s in shares], [0] * len(shares))
    summary = summarise(episodes)
    agent_steps = sum(s.steps * s.agents for s in shares)
    cpu = [s.cpu for s in shares]
    figures = {
        "policy": args.policy,
        "taker_speed": args.taker_speed,
        "episodes": len(episodes),
        "fields": args.fields,
        "workers": w,
        "cycles_per_worker": [s.steps for s in shares],
        "cpu_s_per_worker": [round(c, 1) for c in cpu],
        "cpu_s_max": round(max(cpu), 1),
        "wall_s": round(wall, 1),
        "episodes_per_s": round(len(episodes) / max(cpu), 1),
        "agent_steps_per_s": round(agent_steps / max(cpu)),
        "episodes_per_s_wall": round(len(episodes) / wall, 1),
        "agent_steps_per_s_wall": round(agent_steps / wall),
        "mean_possession_s": round(summary.seconds, 3),
        "possession_hw95_s": round(summary.seconds_hw, 3),
        "mean_passes": round(summary.passes, 3),
        "passes_hw95": round(summary.passes_hw, 3),
        "taken_fraction": round(summary.taken, 3),
    }
    print(
        f"{len(episodes):,} episodes of {args.policy} in {max(cpu):.1f} s of CPU per worker "
        f"(target < 120 s on two cores; wall clock {wall:.1f} s): "
        f"{figures['episodes_per_s']} episodes/s, {figures['agent_steps_per_s']:,} agent-steps/s"
    )
    print(
        f"possession {summary.seconds:.2f} +/- {summary.seconds_hw:.2f} s, "
        f"passes {summary.passes:.2f} +/- {summary.passes_hw:.2f} per episode"
    )
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
