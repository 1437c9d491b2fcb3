"""Box-foraging speed: the four-level hierarchy (625 agents, 156 controllers) with full logic.

Workload: the third experiment's setup (dissertation section 7.4): a 225 x 225 field with 25
size-5, five size-25 and one size-125 box, 625 agents under the ``5x5x5x5`` hierarchy, every
level running its automaton (the hand-coded foraging: the scripts' rules as transition
functions, over the same compiled programs the trained behaviors run in). Timed in one process,
one after the other, from the same start:

- hitab's vectorised runtime on each backend that can run here: ``numba`` (compiled) and
  ``numpy``;
- hitab's reference interpreter (one agent at a time), on the same hierarchy;
- a Mesa 3 model of the same hand-coded foraging (``benchmarks/mesa_foraging.py``).

Each is first run for ``--warmup`` steps (1,000: the first hundreds of steps, with every agent
wandering, are cheaper than the rest, when groups gather and pull), then timed over the next
``--steps`` (4,000), in windows of ``--window`` steps whose rates are printed too: the cost per
step changes as the agents' activities do, and the Mesa model's much more than hitab's. The
reference interpreter is timed over the first ``--ref-steps`` (200) of those steps only (it is
far slower), and its ratios are taken over the same steps, which every backend runs
identically.

Times are the process's CPU time (``time.process_time``), so that other work on a shared machine
does not count against either side; wall-clock rates and ratios are printed too (``*_wall`` in
the JSON).

Agent-steps count every agent of the hierarchy, controllers included (781 per step). With
``--trained FILE`` (a ``behaviors.json`` written by ``hitab experiment foraging``) the trained
automata's rate per backend is reported too.

Also measured:

- scaling (``--scales 1,4,16``): the same setup tiled ``k`` times (``625 k`` agents under ``k``
  four-level hierarchies, a field ``sqrt(k)`` times as wide, ``k`` times the boxes, so density
  and logic are unchanged), timed on each backend and with Mesa;
- the compile time of the compiled backend (``compile_cold_s``: a new process with an empty
  cache directory builds the hand-coded hierarchy and runs its first step, so every kernel is
  compiled; ``compile_warm_s``: the same again, loading them from that cache);
- ``exp1_run_s``: a run of the first experiment's hand-coded ten controllers of five (60
  agents), 100,000 steps, as ``hitab experiment foraging`` runs it (``--exp1-steps``): the
  median wall-clock time of ``--exp1-runs`` (3) runs, each of which is in ``exp1_runs_s``
  (this machine's speed drifts by a factor of two from minute to minute);
- ``value_check_cost``: the numpy backend's rate without the run-time domain checks of feature
  values over its rate with them, minus one (the compiled backend's checks are a few
  comparisons per value inside the kernel).

Usage: ``python benchmarks/foraging.py [--steps 4000] [--ref-steps 200] [--trained FILE]``.
The last line printed is a JSON object with the figures.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cli

# The compiled kernels are ready before anything is timed (not loaded while numpy steps).
os.environ.setdefault("HITAB_COMPILE", "wait")

from hitab.domains.foraging.design import LEGACY
from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.experiments.foraging import SETUPS
from hitab.experiments.foraging.runs import RunTask, run_task
from hitab.runtime import ReferenceInterpreter, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.runtime.codegen import flatten
from hitab.runtime.program import GroundFeature
from mesa_foraging import ForagingModel

BRANCHING = (5, 5, 5, 5)
# The Mesa model mirrors the 225 x 225 field and the legacy controllers' design (gather=join,
# help=lacking), so the timed hitab team is that one: the same work on both sides.
SETUP = SETUPS["exp3"].on_field("exp3-square")
RuntimeFactory = Callable[..., Any]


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
    runtime: RuntimeFactory,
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


_COMPILE = """
import time
t0 = time.perf_counter()
from hitab.domains.foraging.design import LEGACY
from hitab.domains.foraging.teams import build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
world = Foraging(625, 1, size=(225.0, 225.0), boxes=(5,) * 25 + (25,) * 5 + (125,))
h = build_hierarchy(world, hand_coded_behaviors(LEGACY), (5, 5, 5, 5))
h.step()
assert all(rt.compiled for rt in h.runtimes)
print(time.perf_counter() - t0)
"""


def compile_times() -> tuple[float, float]:
    """Seconds for a new process to import hitab, build the hand-coded hierarchy and run its
    first step: with an empty cache (everything compiled) and again (loaded from the cache)."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "HITAB_CACHE_DIR": cache, "NUMBA_CACHE_DIR": f"{cache}/numba"}
        env["HITAB_COMPILE"] = "wait"
        env.pop("HITAB_BACKEND", None)
        out = []
        for _ in range(2):
            done = subprocess.run(
                [sys.executable, "-c", _COMPILE], env=env, capture_output=True, text=True
            )
            if done.returncode:
                raise RuntimeError(f"the compile-time run failed: {done.stderr[-2000:]}")
            out.append(float(done.stdout.split()[-1]))
        return out[0], out[1]


def exp1_run(steps: int) -> tuple[float, float]:
    """Wall and CPU seconds of one hand-coded exp1 run of ten controllers of five."""
    task = RunTask("exp1", "10 controllers x 5, hand-coded", 0, 0, steps, max(1, steps // 100))
    run_task(RunTask(task.setup, task.treatment, 0, 0, 10, 1))  # kernels loaded first
    c0 = time.process_time()
    result = run_task(task)
    return result.seconds, time.process_time() - c0


def value_check_cost(hand: ForagingBehaviors, sizes: list[int], warmup: int, seed: int) -> float:
    """How much faster the numpy backend runs without the domain checks of feature values."""
    numpy = partial(VectorisedRuntime, backend="numpy")
    with_checks = _overall(hitab_rates(hand, numpy, sizes, warmup, seed)[0].cpu, sizes)
    check = GroundFeature.check
    GroundFeature.check = lambda *a, **k: None  # type: ignore[method-assign]
    try:
        without = _overall(hitab_rates(hand, numpy, sizes, warmup, seed)[0].cpu, sizes)
    finally:
        GroundFeature.check = check  # type: ignore[method-assign]
    return without / with_checks - 1


def profile_step(
    behaviors: ForagingBehaviors, warmup: int, seed: int, reps: int = 2000
) -> dict[str, float]:
    """Where a compiled step's time goes, in microseconds of CPU time per step: the whole step,
    each level's kernel call (repeated on the state reached after ``warmup`` steps), the
    physics, the transition uniforms, and the rest (Python between those)."""
    agents, size, boxes = tiled(1)
    world = Foraging(agents, seed, size=size, boxes=boxes)
    h = build_hierarchy(world, behaviors, BRANCHING, runtime=partial(VectorisedRuntime))
    h.run(warmup)

    def per_call(fn: Callable[[], object]) -> float:
        fn()
        c0 = time.process_time()
        for _ in range(reps):
            fn()
        return 1e6 * (time.process_time() - c0) / reps

    out: dict[str, float] = {"step": per_call(h.step)}
    for k, rt in enumerate(h.runtimes):
        engine = rt._engine
        if engine is None or not engine.active:
            continue
        u = rt.world.rng.random((rt.n_agents, rt.program.depth))
        forced = h.layers[k].commands if k < len(h.layers) else engine.no_force
        packed = engine.packed
        assert packed is not None
        state = flatten(rt.world.compiled_state(), packed.forms.state)
        run, args = engine.kernel.run, engine.plain
        name = "agents" if k == 0 else f"level {k}"
        out[f"kernel, {name}"] = per_call(partial(run, *args, u, forced, state, 0, False))
        out[f"compiled state, {name}"] = per_call(rt.world.compiled_state)
    out["physics"] = per_call(world.advance)
    out["uniforms"] = sum(
        per_call(partial(world.rng.random, (rt.n_agents, rt.program.depth))) for rt in h.runtimes
    )
    out["rest"] = out["step"] - sum(v for k, v in out.items() if k != "step")
    return {k: round(v, 1) for k, v in out.items()}


def main() -> None:
    ap = _cli.parser(__doc__)
    ap.add_argument(
        "--steps", type=_cli.positive, default=4000, help="timed steps after the warm-up"
    )
    ap.add_argument("--window", type=_cli.positive, default=500, help="steps per reported window")
    ap.add_argument(
        "--ref-steps", type=_cli.positive, default=200, help="reference steps (window start)"
    )
    ap.add_argument("--warmup", type=_cli.non_negative, default=1000)
    ap.add_argument("--seed", type=_cli.non_negative, default=1)
    ap.add_argument("--trained", type=Path, default=None)
    ap.add_argument("--scales", default="1,4,16", help="tilings for the scaling rows ('' for none)")
    ap.add_argument("--exp1-steps", type=_cli.non_negative, default=100_000, help="0: no exp1 run")
    ap.add_argument("--exp1-runs", type=_cli.positive, default=3, help="exp1 runs (median)")
    ap.add_argument("--no-compile-times", action="store_true", help="skip the compile runs")
    args = ap.parse_args()
    scales = [int(x) for x in args.scales.split(",") if x.strip()]
    if args.ref_steps >= args.steps:
        ap.error("--ref-steps must be smaller than --steps")

    def sizes(total: int) -> list[int]:
        out = [args.window] * (total // args.window)
        return out + ([total % args.window] if total % args.window else [])

    hand = hand_coded_behaviors(LEGACY)
    backends = available_backends()
    fastest = backends[0]
    figures: dict[str, Any] = {
        "setup": "5x5x5x5, 625 agents + 156 controllers, hand-coded, 225 x 225, 31 boxes",
        "clock": "process CPU time (wall-clock figures under *_wall)",
        "backends": list(backends),
    }
    t0, t1 = args.warmup, args.warmup + args.steps
    # Every backend and the reference interpreter follow the same trajectory (the runtime
    # tests check it), so the reference is timed over the same first --ref-steps steps.
    vec_sizes = [args.ref_steps, *sizes(args.steps - args.ref_steps)]
    rates: dict[str, Timed] = {}
    for b in backends:
        rt = partial(VectorisedRuntime, backend=b)
        rates[b], n = hitab_rates(hand, rt, vec_sizes, args.warmup, args.seed)
    ref_t, _ = hitab_rates(hand, ReferenceInterpreter, [args.ref_steps], args.warmup, args.seed)
    mesa_sizes = sizes(args.steps)
    mesa_t = mesa_rates(mesa_sizes, args.warmup, args.seed)
    ref, mesa = ref_t.cpu[0], _overall(mesa_t.cpu, mesa_sizes)
    mesa_wall = _overall(mesa_t.wall, mesa_sizes)
    figures |= {
        "agents_counted": n,
        "timed_steps": [t0, t1],
        "reference_agent_steps_per_s": round(ref),
        "mesa_agent_steps_per_s": round(mesa),
        "mesa_windows": [round(r) for r in mesa_t.cpu],
    }
    print(f"steps {t0:,} to {t1:,} after a {args.warmup:,}-step warm-up, by process CPU time:")
    for b in backends:
        r = rates[b]
        rate, wall = _overall(r.cpu, vec_sizes), _overall(r.wall, vec_sizes)
        figures |= {
            f"{b}_agent_steps_per_s": round(rate),
            f"{b}_windows": [round(x) for x in r.cpu[1:]],
            f"{b}_over_reference": round(r.cpu[0] / ref, 1),
            f"{b}_over_mesa": round(rate / mesa, 1),
            f"{b}_agent_steps_per_s_wall": round(wall),
            f"{b}_over_reference_wall": round(r.wall[0] / ref_t.wall[0], 1),
            f"{b}_over_mesa_wall": round(wall / mesa_wall, 1),
        }
        print(
            f"{b:<6} {rate:>11,.0f} agent-steps/s: {r.cpu[0] / ref:.1f} times the reference "
            f"(same {args.ref_steps} steps), {rate / mesa:.1f} times Mesa (wall clock {wall:,.0f})"
        )
    print(f"reference {ref:,.0f} agent-steps/s over steps {t0:,}-{t0 + args.ref_steps:,}")
    print(f"mesa 3    {mesa:,.0f} agent-steps/s")
    if args.trained is not None:
        # Trained behaviors run their own design (the committed ones: the default design).
        trained = ForagingBehaviors.from_dict(json.loads(args.trained.read_text()))
        for b in backends:
            rt = partial(VectorisedRuntime, backend=b)
            tw, _ = hitab_rates(trained, rt, sizes(args.steps), args.warmup, args.seed)
            rate = _overall(tw.cpu, sizes(args.steps))
            figures[f"trained_{b}_agent_steps_per_s"] = round(rate)
            print(f"trained, {b}: {rate:,.0f} agent-steps/s, {rate / mesa:.1f} times Mesa")
    rows = []
    for k in scales:
        row: dict[str, Any] = {"tiles": k}
        if k == 1:
            row["agents"] = n
            row |= {b: figures[f"{b}_agent_steps_per_s"] for b in backends}
            row["mesa"] = round(mesa)
        else:
            few = sizes(max(args.steps // k, args.window))
            for b in backends:
                rt = partial(VectorisedRuntime, backend=b)
                vw, row["agents"] = hitab_rates(hand, rt, few, args.warmup, args.seed, k)
                row[b] = round(_overall(vw.cpu, few))
            row["mesa"] = round(_overall(mesa_rates(few, args.warmup, args.seed, k).cpu, few))
        row[f"{fastest}_over_mesa"] = round(row[fastest] / row["mesa"], 1)
        rows.append(row)
        print(
            f"x{k:<3} {row['agents']:>6} agents: "
            + ", ".join(f"{b} {row[b]:,}" for b in backends)
            + f", mesa {row['mesa']:,} agent-steps/s: {fastest} {row[fastest] / row['mesa']:.1f}"
            " times Mesa"
        )
    if rows:
        figures["scaling"] = rows
    if "numba" in backends and not args.no_compile_times:
        cold, warm = compile_times()
        figures |= {"compile_cold_s": round(cold, 2), "compile_warm_s": round(warm, 2)}
        print(f"compile: {cold:.1f} s in a new process with an empty cache, {warm:.2f} s warm")
    if args.exp1_steps:
        times = [exp1_run(args.exp1_steps) for _ in range(args.exp1_runs)]
        wall, cpu = (statistics.median(t[i] for t in times) for i in (0, 1))
        figures |= {"exp1_run_s": round(wall, 2), "exp1_run_cpu_s": round(cpu, 2)}
        figures["exp1_runs_s"] = [round(t[0], 2) for t in times]
        figures["exp1_steps"] = args.exp1_steps
        runs = ", ".join(f"{t[0]:.2f}" for t in times)
        print(f"exp1, 60 agents, {args.exp1_steps:,} steps ({fastest}): {wall:.2f} s ({runs})")
    if "numba" in backends:
        figures["profile_us"] = prof = profile_step(hand, args.warmup, args.seed)
        print("where a compiled step's time goes (us of CPU time):", prof)
    cost = value_check_cost(hand, sizes(args.steps), args.warmup, args.seed)
    figures["value_check_cost_numpy"] = round(cost, 4)
    print(f"the numpy backend runs {100 * cost:.1f} % faster without the value checks")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
