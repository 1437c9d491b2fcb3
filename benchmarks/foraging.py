"""Box-foraging speed: the four-level hierarchy (625 agents, 156 controllers) with full logic.

Workload: the third experiment's setup (dissertation section 7.4): a 225 x 225 field with 25
size-5, five size-25 and one size-125 box, 625 agents under the ``5x5x5x5`` hierarchy, every
level running its automaton (the hand-coded foraging: the scripts' rules as transition
functions, over the same compiled programs the trained behaviors run in). Timed in one process,
one after the other, from the same start:

- hitab's vectorised runtime;
- hitab's reference interpreter (one agent at a time), on the same hierarchy;
- a Mesa 3 model of the same hand-coded foraging (``benchmarks/mesa_foraging.py``).

Each is first run for ``--warmup`` steps (1,000: the first hundreds of steps, with every agent
wandering, are cheaper than the rest, when groups gather and pull), then timed over the next
``--steps`` (4,000), in windows of ``--window`` steps whose rates are printed too: the cost per
step changes as the agents' activities do, and the Mesa model's much more than hitab's. The
reference interpreter is timed over the first ``--ref-steps`` (200) of those steps only (it is
about 30 times slower), and its ratio is taken over the same steps, which the vectorised runtime
runs identically (200 steps rather than fewer: the vectorised runtime does them in a fraction of
a second, where a hiccup of the shared machine shows).

Times are the process's CPU time (``time.process_time``), so that other work on a shared machine
does not count against either side; wall-clock rates and ratios are printed too (``*_wall`` in
the JSON).

Agent-steps count every agent of the hierarchy, controllers included (781 per step). With
``--trained FILE`` (a ``behaviors.json`` written by ``hitab experiment foraging``) the trained
automata's vectorised rate is reported too.

Scaling (``--scales 1,4,16``): the same setup tiled ``k`` times (``625 k`` agents under ``k``
four-level hierarchies, a field ``sqrt(k)`` times as wide, ``k`` times the boxes, so density and
logic are unchanged), timed with the vectorised runtime and with Mesa. The targets are for
``k = 1``; the scaling rows show how each cost grows with the number of agents.

Usage: ``python benchmarks/foraging.py [--steps 4000] [--ref-steps 200] [--trained FILE]``.
The last line printed is a JSON object with the figures.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.experiments.foraging import SETUPS
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from mesa_foraging import ForagingModel

BRANCHING = (5, 5, 5, 5)
SETUP = SETUPS["exp3"]


def tiled(k: int) -> tuple[int, tuple[float, float], tuple[int, ...]]:
    """Agents, field size and boxes of the third setup tiled ``k`` times."""
    side = math.sqrt(k)
    return SETUP.agents * k, (SETUP.size[0] * side, SETUP.size[1] * side), SETUP.boxes * k


@dataclass
class Timed:
    """Agent-steps per second per window, by process CPU time and by wall-clock time."""

    cpu: list[float] = field(default_factory=list)
    wall: list[float] = field(default_factory=list)


def _windows(step: Callable[[int], None], n: int, sizes: list[int]) -> Timed:
    """Rates of ``n`` agents over consecutive windows of ``sizes`` steps."""
    out = Timed()
    for size in sizes:
        c0, w0 = time.process_time(), time.perf_counter()
        step(size)
        c1, w1 = time.process_time(), time.perf_counter()
        out.cpu.append(n * size / max(c1 - c0, 1e-9))
        out.wall.append(n * size / (w1 - w0))
    return out


def _overall(rates: list[float], sizes: list[int]) -> float:
    """The rate over all the windows together (total agent-steps over total time)."""
    return sum(sizes) / sum(s / r for s, r in zip(sizes, rates, strict=True))


def hitab_rates(
    behaviors: ForagingBehaviors,
    runtime: type[Runtime],
    sizes: list[int],
    warmup: int,
    seed: int,
    k: int = 1,
) -> tuple[Timed, int]:
    """Rates of a hitab hierarchy per window, and the agents counted."""
    agents, size, boxes = tiled(k)
    world = Foraging(agents, seed, size=size, boxes=boxes)
    h = build_hierarchy(world, behaviors, BRANCHING, runtime=runtime)
    n = world.n_agents + sum(layer.n_agents for layer in h.layers)
    h.run(warmup)
    return _windows(h.run, n, sizes), n


def mesa_rates(sizes: list[int], warmup: int, seed: int, k: int = 1) -> Timed:
    """Rates of the Mesa model (781 agents per tile) per window."""
    agents, size, boxes = tiled(k)
    model = ForagingModel(agents, size=size, boxes=boxes, seed=seed)
    n = len(model.foragers) + sum(len(level) for level in model.levels)

    def run(steps: int) -> None:
        for _ in range(steps):
            model.step()

    run(warmup)
    return _windows(run, n, sizes)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4000, help="timed steps after the warm-up")
    ap.add_argument("--window", type=int, default=500, help="steps per reported window")
    ap.add_argument("--ref-steps", type=int, default=200, help="reference steps (window start)")
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--trained", type=Path, default=None)
    ap.add_argument("--scales", default="1,4,16", help="tilings for the scaling rows ('' for none)")
    args = ap.parse_args()
    scales = [int(x) for x in args.scales.split(",") if x.strip()]
    if args.ref_steps >= args.steps:
        ap.error("--ref-steps must be smaller than --steps")

    def sizes(total: int) -> list[int]:
        out = [args.window] * (total // args.window)
        return out + ([total % args.window] if total % args.window else [])

    hand = hand_coded_behaviors()
    # The reference interpreter follows exactly the vectorised trajectory (the runtime tests
    # check it), so both are timed over the same first --ref-steps steps of the window.
    vec_sizes = [args.ref_steps, *sizes(args.steps - args.ref_steps)]
    vec_t, n = hitab_rates(hand, VectorisedRuntime, vec_sizes, args.warmup, args.seed)
    ref_t, _ = hitab_rates(hand, ReferenceInterpreter, [args.ref_steps], args.warmup, args.seed)
    mesa_sizes = sizes(args.steps)
    mesa_t = mesa_rates(mesa_sizes, args.warmup, args.seed)
    vec_w, (ref,), mesa_w = vec_t.cpu, ref_t.cpu, mesa_t.cpu
    vec, mesa = _overall(vec_w, vec_sizes), _overall(mesa_w, mesa_sizes)
    vec_wall, mesa_wall = _overall(vec_t.wall, vec_sizes), _overall(mesa_t.wall, mesa_sizes)
    t0, t1 = args.warmup, args.warmup + args.steps
    figures: dict[str, object] = {
        "setup": "5x5x5x5, 625 agents + 156 controllers, hand-coded, 225 x 225, 31 boxes",
        "clock": "process CPU time (wall-clock figures under *_wall)",
        "agents_counted": n,
        "timed_steps": [t0, t1],
        "vectorised_agent_steps_per_s": round(vec),
        "reference_agent_steps_per_s": round(ref),
        "mesa_agent_steps_per_s": round(mesa),
        "ratio_over_reference": round(vec_w[0] / ref, 1),
        "ratio_over_mesa": round(vec / mesa, 1),
        "vectorised_windows": [round(r) for r in vec_w[1:]],
        "mesa_windows": [round(r) for r in mesa_w],
        "vectorised_agent_steps_per_s_wall": round(vec_wall),
        "ratio_over_reference_wall": round(vec_t.wall[0] / ref_t.wall[0], 1),
        "ratio_over_mesa_wall": round(vec_wall / mesa_wall, 1),
    }
    if args.trained is not None:
        trained = ForagingBehaviors.from_dict(json.loads(args.trained.read_text()))
        tw, _ = hitab_rates(trained, VectorisedRuntime, sizes(args.steps), args.warmup, args.seed)
        figures["trained_vectorised_agent_steps_per_s"] = round(_overall(tw.cpu, sizes(args.steps)))
    print(f"steps {t0:,} to {t1:,} after a {args.warmup:,}-step warm-up, by process CPU time:")
    print(f"vectorised {vec:,.0f} agent-steps/s (target >= 1,000,000; wall clock {vec_wall:,.0f})")
    print(
        f"reference  {ref:,.0f} agent-steps/s over steps {t0:,}-{t0 + args.ref_steps:,}, "
        f"where the vectorised runtime did {vec_w[0]:,.0f}: ratio {vec_w[0] / ref:.1f} "
        "(target >= 30)"
    )
    print(f"mesa 3     {mesa:,.0f} agent-steps/s: ratio {vec / mesa:.1f} (target >= 10)")
    rows = []
    for k in scales:
        if k == 1:
            v, m, agents = vec, mesa, n
        else:
            few = sizes(max(args.steps // k, args.window))
            vw, agents = hitab_rates(hand, VectorisedRuntime, few, args.warmup, args.seed, k)
            v = _overall(vw.cpu, few)
            m = _overall(mesa_rates(few, args.warmup, args.seed, k).cpu, few)
        rows.append({"tiles": k, "agents": agents, "vectorised": round(v), "mesa": round(m)})
        print(
            f"x{k:<3} {agents:>6} agents: vectorised {v:>10,.0f}, mesa {m:>9,.0f} "
            f"agent-steps/s, ratio {v / m:.1f}"
        )
    if rows:
        figures["scaling"] = rows
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
