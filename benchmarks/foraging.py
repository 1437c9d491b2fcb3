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
wandering, are cheaper than the rest, when groups gather and pull), then timed.

Agent-steps count every agent of the hierarchy, controllers included (781 per step). With
``--trained FILE`` (a ``behaviors.json`` written by ``hitab experiment foraging``) the trained
automata's vectorised rate is reported too.

Scaling (``--scales 1,4,16``): the same setup tiled ``k`` times (``625 k`` agents under ``k``
four-level hierarchies, a field ``sqrt(k)`` times as wide, ``k`` times the boxes, so density and
logic are unchanged), timed with the vectorised runtime and with Mesa. The targets are for
``k = 1``; the scaling rows show how each cost grows with the number of agents.

Usage: ``python benchmarks/foraging.py [--steps 500] [--ref-steps 20] [--mesa-steps 300]``.
The last line printed is a JSON object with the figures.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from hitab.experiments.foraging import SETUPS
from hitab.experiments.foraging_training import (
    ForagingBehaviors,
    build_hierarchy,
    hand_coded_behaviors,
)
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.worlds.foraging import Foraging
from mesa_foraging import ForagingModel

BRANCHING = (5, 5, 5, 5)
SETUP = SETUPS["exp3"]


def tiled(k: int) -> tuple[int, tuple[float, float], tuple[int, ...]]:
    """Agents, field size and boxes of the third setup tiled ``k`` times."""
    side = math.sqrt(k)
    return SETUP.agents * k, (SETUP.size[0] * side, SETUP.size[1] * side), SETUP.boxes * k


def hitab_rate(
    behaviors: ForagingBehaviors,
    runtime: type[Runtime],
    steps: int,
    warmup: int,
    seed: int,
    k: int = 1,
) -> tuple[float, int]:
    """Agent-steps per second of a hitab hierarchy, and the number of agents counted."""
    agents, size, boxes = tiled(k)
    world = Foraging(agents, seed, size=size, boxes=boxes)
    h = build_hierarchy(world, behaviors, BRANCHING, runtime=runtime)
    n = world.n_agents + sum(layer.n_agents for layer in h.layers)
    h.run(warmup)
    t0 = time.perf_counter()
    h.run(steps)
    return n * steps / (time.perf_counter() - t0), n


def mesa_rate(steps: int, warmup: int, seed: int, k: int = 1) -> float:
    """Agent-steps per second of the Mesa model (781 agents per tile)."""
    agents, size, boxes = tiled(k)
    model = ForagingModel(agents, size=size, boxes=boxes, seed=seed)
    n = len(model.foragers) + sum(len(level) for level in model.levels)
    for _ in range(warmup):
        model.step()
    t0 = time.perf_counter()
    for _ in range(steps):
        model.step()
    return n * steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--ref-steps", type=int, default=20)
    ap.add_argument("--mesa-steps", type=int, default=300)
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--trained", type=Path, default=None)
    ap.add_argument("--scales", default="1,4,16", help="tilings for the scaling rows ('' for none)")
    args = ap.parse_args()
    scales = [int(x) for x in args.scales.split(",") if x.strip()]

    hand = hand_coded_behaviors()
    vec, n = hitab_rate(hand, VectorisedRuntime, args.steps, args.warmup, args.seed)
    ref, _ = hitab_rate(hand, ReferenceInterpreter, args.ref_steps, args.warmup, args.seed)
    mesa = mesa_rate(args.mesa_steps, args.warmup, args.seed)
    figures: dict[str, object] = {
        "setup": "5x5x5x5, 625 agents + 156 controllers, hand-coded, 225 x 225, 31 boxes",
        "agents_counted": n,
        "vectorised_agent_steps_per_s": round(vec),
        "reference_agent_steps_per_s": round(ref),
        "mesa_agent_steps_per_s": round(mesa),
        "ratio_over_reference": round(vec / ref, 1),
        "ratio_over_mesa": round(vec / mesa, 1),
    }
    if args.trained is not None:
        trained = ForagingBehaviors.from_dict(json.loads(args.trained.read_text()))
        rate, _ = hitab_rate(trained, VectorisedRuntime, args.steps, args.warmup, args.seed)
        figures["trained_vectorised_agent_steps_per_s"] = round(rate)
    print(f"vectorised {vec:,.0f} agent-steps/s (target >= 1,000,000)")
    print(f"reference  {ref:,.0f} agent-steps/s: ratio {vec / ref:.1f} (target >= 30)")
    print(f"mesa 3     {mesa:,.0f} agent-steps/s: ratio {vec / mesa:.1f} (target >= 10)")
    rows = []
    for k in scales:
        if k == 1:
            v, m, agents = vec, mesa, n
        else:
            v, agents = hitab_rate(hand, VectorisedRuntime, args.steps, args.warmup, args.seed, k)
            m = mesa_rate(max(args.mesa_steps // k, 20), args.warmup, args.seed, k)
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
