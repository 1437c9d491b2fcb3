"""Does the Mesa model of ``benchmarks/mesa_foraging.py`` do the same foraging as hitab?

The speed comparison in ``benchmarks/foraging.py`` is only fair if the Mesa model runs the same
hand-coded logic: the controllers' design it mirrors is ``LEGACY`` (``gather=join,help=lacking``,
:mod:`hitab.domains.foraging.design`), so that is the design hitab runs here. Its random draws
differ (Mesa's generator, one agent at a time), so trajectories cannot be compared; the boxes
collected can. This runs both on the same setups and world seeds and prints the boxes collected,
their means with 95 % t-intervals and a two-tailed Welch t-test per setup: a significant
difference would mean the two models differ.

Usage: ``python benchmarks/mesa_agreement.py [--steps 30000] [--seeds 5]``. The last line
printed is a JSON object with the figures.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cli
from hitab.domains.foraging.design import LEGACY
from hitab.domains.foraging.teams import build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.experiments.foraging import SETUPS
from hitab.stats import half_width
from hitab.teams.hierarchy import parse_structure
from mesa_foraging import ForagingModel

CASES = (("exp2", "5x5"), ("exp2", "5"), ("exp1", "flat"))


def boxes(setup: str, structure: str, steps: int, seed: int) -> tuple[int, int]:
    """Boxes collected by hitab and by the Mesa model from world seed ``seed``."""
    s = SETUPS[setup]
    branching = parse_structure(structure)
    w = Foraging(s.agents, seed, size=s.size, boxes=s.boxes)
    build_hierarchy(w, hand_coded_behaviors(LEGACY), branching).run(steps)
    m = ForagingModel(s.agents, size=s.size, boxes=s.boxes, branching=branching, seed=seed)
    for _ in range(steps):
        m.step()
    return w.collected, m.collected


def main() -> None:
    ap = _cli.parser(__doc__)
    ap.add_argument("--steps", type=_cli.positive, default=30_000)
    ap.add_argument("--seeds", type=_cli.positive, default=5)
    args = ap.parse_args()
    rows = []
    t0 = time.perf_counter()
    for setup, structure in CASES:
        got = []
        for s in range(args.seeds):
            got.append(boxes(setup, structure, args.steps, s))
            # A line per finished pair of runs (minutes each), on stderr: the figures stay last.
            print(
                f"{setup} {structure}: seed {s} done, hitab {got[-1][0]}, mesa {got[-1][1]} "
                f"boxes ({time.perf_counter() - t0:.0f} s so far)",
                file=sys.stderr,
                flush=True,
            )
        pairs = np.array(got)
        h, m = pairs[:, 0].astype(float), pairs[:, 1].astype(float)
        p = float(stats.ttest_ind(h, m, equal_var=False).pvalue) if args.seeds > 1 else 1.0
        rows.append(
            {
                "setup": setup,
                "structure": structure,
                "hitab": pairs[:, 0].tolist(),
                "mesa": pairs[:, 1].tolist(),
                "hitab_mean": round(float(h.mean()), 2),
                "hitab_ci": round(float(half_width(h)), 2),
                "mesa_mean": round(float(m.mean()), 2),
                "mesa_ci": round(float(half_width(m)), 2),
                "p": round(p, 3) if not math.isnan(p) else 1.0,
            }
        )
        r = rows[-1]
        print(
            f"{setup} {structure:>5}: hitab {r['hitab_mean']:.1f} ± {r['hitab_ci']:.1f}, "
            f"mesa {r['mesa_mean']:.1f} ± {r['mesa_ci']:.1f} boxes in {args.steps:,} steps "
            f"({args.seeds} seeds), Welch p = {r['p']}"
        )
    print(json.dumps({"steps": args.steps, "seeds": args.seeds, "cases": rows}))


if __name__ == "__main__":
    main()
