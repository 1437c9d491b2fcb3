"""Two versions of hitab's source, timed alternately on the compiled foraging step.

A change to the compiled kernels (inlining a helper, passing fewer arrays) is judged by this:
on a shared machine one timing of each version says little, so the two source trees (folders
that hold a ``hitab`` package, e.g. ``src`` of two worktrees) run in turn, ``--rounds`` times
each, every run in a new process (its own kernels, compiled or loaded from the cache first).
Each run measures, by process CPU time:

- ``exp1_us_step``: microseconds per step of the first experiment's hand-coded ten controllers
  of five (60 agents; the best of three runs of ``--exp1-steps``);
- ``rate_781`` and ``rate_12496``: agent-steps per second of the hand-coded four-level
  hierarchy (the legacy design on the 225 x 225 field, as ``benchmarks/foraging.py`` times it)
  at one tile and at sixteen.

The timed script is self-contained rather than importing ``benchmarks/foraging.py``: it runs
against either tree, and an older tree may lack names that file imports. It uses only
``RunTask``/``run_task``, ``build_hierarchy``, ``hand_coded_behaviors`` and ``Foraging``.

Usage: ``python benchmarks/ab_sources.py SRC_A SRC_B [--rounds 2]``. The last line printed is a
JSON object: each version's runs and the ratios of B over A of the medians.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cli

_RUN = """
import json, math, time
from hitab.domains.foraging.design import LEGACY
from hitab.domains.foraging.teams import build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.experiments.foraging.runs import RunTask, run_task

steps = {steps}
out = {{}}
run_task(RunTask("exp1", "10 controllers x 5, hand-coded", 0, 0, 10, 1))  # kernels first
task = RunTask("exp1", "10 controllers x 5, hand-coded", 0, 0, steps, max(1, steps // 100))
best = math.inf
for _ in range(3):
    c0 = time.process_time()
    run_task(task)
    best = min(best, time.process_time() - c0)
out["exp1_us_step"] = best / steps * 1e6
behaviors = hand_coded_behaviors(LEGACY)
for k, warm, timed in ((1, 200, 1000), (16, 50, 200)):
    side = math.sqrt(k)
    boxes = ((5,) * 25 + (25,) * 5 + (125,)) * k
    world = Foraging(625 * k, 0, size=(225.0 * side, 225.0 * side), boxes=boxes)
    h = build_hierarchy(world, behaviors, (5, 5, 5, 5))
    h.run(warm)
    n = world.n_agents + sum(layer.n_agents for layer in h.layers)
    c0 = time.process_time()
    h.run(timed)
    out[f"rate_{{n}}"] = n * timed / (time.process_time() - c0)
print(json.dumps(out))
"""


def run(src: Path, steps: int) -> dict[str, float]:
    """One timing of the source tree ``src`` in a new process."""
    env = {**os.environ, "PYTHONPATH": str(src), "HITAB_COMPILE": "wait"}
    done = subprocess.run(
        [sys.executable, "-c", _RUN.format(steps=steps)], env=env, capture_output=True, text=True
    )
    if done.returncode:
        raise SystemExit(f"the run of {src} failed:\n{done.stderr[-3000:]}")
    figures: dict[str, float] = json.loads(done.stdout.strip().splitlines()[-1])
    return figures


def main() -> None:
    ap = _cli.parser(__doc__)
    ap.add_argument("a", type=Path, help="source tree A (holds the hitab package)")
    ap.add_argument("b", type=Path, help="source tree B")
    ap.add_argument("--rounds", type=_cli.positive, default=2, help="timings of each (default 2)")
    ap.add_argument("--exp1-steps", type=_cli.positive, default=5000, help="steps of exp1 runs")
    args = ap.parse_args()
    for src in (args.a, args.b):
        if not (src / "hitab" / "__init__.py").is_file():
            ap.error(f"{src} holds no hitab package")
    for src in (args.a, args.b):  # compile (or load) each version's kernels before timing
        run(src, 10)
    runs: dict[str, list[dict[str, float]]] = {"a": [], "b": []}
    for i in range(args.rounds):
        for name, src in (("a", args.a), ("b", args.b)):
            runs[name].append(run(src, args.exp1_steps))
            print(f"round {i + 1}, {name.upper()}: {runs[name][-1]}", file=sys.stderr)
    keys = list(runs["a"][0])
    ratios = {
        k: statistics.median(r[k] for r in runs["b"]) / statistics.median(r[k] for r in runs["a"])
        for k in keys
    }
    result: dict[str, Any] = {"a": str(args.a), "b": str(args.b), "runs": runs, "b_over_a": ratios}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
