"""Runtime speed: each backend of the vectorised runtime over the reference interpreter, and
classifier refit time.

Workload: 1,000 testbed agents running a three-level automaton (``main`` runs ``patrol`` runs
``seek(X)``) whose transitions are C4.5 decision trees (:func:`hitab.testing.three_level_library`).
Every runtime is timed in the same process, one after the other, by process CPU time, so the
ratios are meaningful on a noisy machine even when the absolute rates are not.

Also: the median time to refit every classifier of an automaton holding 50 examples (``main``:
five states, ten examples each), as happens each time the demonstrator switches to testing.

Usage: ``python benchmarks/runtime.py [--agents 1000] [--steps 200] [--ref-steps 10]``.
The last line printed is a JSON object with the figures.
"""

from __future__ import annotations

import json
import os
import statistics
import time

# The compiled kernels are ready before anything is timed (not loaded while numpy steps).
os.environ.setdefault("HITAB_COMPILE", "wait")

import _cli
from hitab.domains.testbed.world import Testbed
from hitab.learn.fitting import fit_transitions
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.testing import three_level_library


def rate(runtime: Runtime, steps: int) -> float:
    """Agent-steps per second over ``steps`` steps (after two warm-up steps), by CPU time."""
    runtime.run(2)
    t0 = time.process_time()
    runtime.run(steps)
    return runtime.n_agents * steps / (time.process_time() - t0)


def main() -> None:
    ap = _cli.parser(__doc__)
    ap.add_argument("--agents", type=_cli.positive, default=1000)
    ap.add_argument("--steps", type=_cli.positive, default=200)
    ap.add_argument("--ref-steps", type=_cli.positive, default=10)
    ap.add_argument("--refits", type=_cli.positive, default=200)
    args = ap.parse_args()

    case = three_level_library(Testbed.VOCABULARY, seed=0, per_state=10)
    rates = {}
    for b in available_backends():
        vec = VectorisedRuntime(Testbed(args.agents, 1), case.root, case.catalog, backend=b)
        rates[b] = rate(vec, args.steps)
    ref = ReferenceInterpreter(Testbed(args.agents, 1), case.root, case.catalog)
    ref_rate = rate(ref, args.ref_steps)

    main_automaton = case.root
    times = []
    for _ in range(args.refits):
        fresh = main_automaton.replace()  # a new object: nothing cached
        t0 = time.perf_counter()
        learned = fit_transitions(case.catalog, fresh)
        times.append(time.perf_counter() - t0)
    refit_ms = 1000 * statistics.median(times)

    figures: dict[str, object] = {"agents": args.agents, "depth": ref.program.depth}
    for b, r in rates.items():
        figures[f"{b}_agent_steps_per_s"] = round(r)
        figures[f"{b}_over_reference"] = round(r / ref_rate, 1)
        print(f"{b:<6} {r:,.0f} agent-steps/s: {r / ref_rate:.1f} times the reference")
    figures |= {
        "reference_agent_steps_per_s": round(ref_rate),
        "refit_examples": len(main_automaton.examples),
        "refit_classifiers": len(learned),
        "refit_median_ms": round(refit_ms, 3),
    }
    print(f"reference {ref_rate:,.0f} agent-steps/s; refit median {refit_ms:.2f} ms (< 5)")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
