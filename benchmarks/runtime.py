"""Runtime speed: vectorised runtime over the reference interpreter, and classifier refit time.

Workload: 1,000 testbed agents running a three-level automaton (``main`` runs ``patrol`` runs
``seek(X)``) whose transitions are C4.5 decision trees (:func:`hitab.testing.three_level_library`).
Both runtimes are timed in the same process, one after the other, so the ratio is meaningful on a
noisy machine even when the absolute rates are not.

Also: the median time to refit every classifier of an automaton holding 50 examples (``main``:
five states, ten examples each), as happens each time the demonstrator switches to testing.

Usage: ``python benchmarks/runtime.py [--agents 1000] [--steps 200] [--ref-steps 10]``.
The last line printed is a JSON object with the figures.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from hitab.domains.testbed.world import Testbed
from hitab.learn.fitting import fit_transitions
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.testing import three_level_library


def rate(runtime: Runtime, steps: int) -> float:
    """Agent-steps per second over ``steps`` steps (after two warm-up steps)."""
    runtime.run(2)
    t0 = time.perf_counter()
    runtime.run(steps)
    return runtime.n_agents * steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--ref-steps", type=int, default=10)
    ap.add_argument("--refits", type=int, default=200)
    args = ap.parse_args()

    case = three_level_library(Testbed.VOCABULARY, seed=0, per_state=10)
    vec = VectorisedRuntime(Testbed(args.agents, 1), case.root, case.catalog)
    ref = ReferenceInterpreter(Testbed(args.agents, 1), case.root, case.catalog)
    vec_rate = rate(vec, args.steps)
    ref_rate = rate(ref, args.ref_steps)

    main_automaton = case.root
    times = []
    for _ in range(args.refits):
        fresh = main_automaton.replace()  # a new object: nothing cached
        t0 = time.perf_counter()
        learned = fit_transitions(case.catalog, fresh)
        times.append(time.perf_counter() - t0)
    refit_ms = 1000 * statistics.median(times)

    figures = {
        "agents": args.agents,
        "depth": vec.program.depth,
        "vectorised_agent_steps_per_s": round(vec_rate),
        "reference_agent_steps_per_s": round(ref_rate),
        "ratio": round(vec_rate / ref_rate, 1),
        "refit_examples": len(main_automaton.examples),
        "refit_classifiers": len(learned),
        "refit_median_ms": round(refit_ms, 3),
    }
    print(f"vectorised {vec_rate:,.0f} agent-steps/s, reference {ref_rate:,.0f} agent-steps/s")
    print(f"ratio {vec_rate / ref_rate:.1f} (target >= 30); refit median {refit_ms:.2f} ms (< 5)")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
