"""Why the box-foraging results come out as they do: two measurements behind the report.

``hitab experiment foraging-diagnostics`` runs both and writes
``docs/results/foraging-diagnostics.md`` (and ``foraging/diagnostics.json``):

- **Occupancy** (:func:`~hitab.experiments.foraging.occupancy.occupancy`): runs of the second
  and third setups' structures (by default), sampled: what share of the agents gathers, holds a
  box of each need, waits for helpers, is stalled, or is stranded away from its team's
  gathering; how long the longest stretch without a delivery is; the boxes by need and
  need-weighted. Under the default world rules and, with ``rules``, under other rules too, so
  that a reader sees whether a loss is a deadlock or the cost of trading small boxes for
  large ones.
- **Swaps** (:func:`swap_task`): the trained team with one automaton at a time replaced by its
  hand-coded version (its teacher's rule, :func:`~hitab.runtime.policies.install_hand_coded`),
  several seeds each, beside the fully trained and fully hand-coded teams. A swap that recovers
  most of the gap names the learned behavior that costs the boxes. Welch t-tests against the
  fully trained team, Bonferroni-corrected over the swaps. Without ``swaps`` the swaps of the
  previous report in the folder are kept.

Every task is a pure function of its arguments (the world seed decides everything), so the
numbers are reproducible whichever worker runs them.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from hitab import stats
from hitab.domains.foraging.rules import Rules
from hitab.domains.foraging.teachers import control_forage_name
from hitab.domains.foraging.teams import AGENT_ORDER, build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.experiments.foraging.occupancy import (
    HAND_CODED,
    TRAINED,
    Occupancy,
    behaviors_of,
    occupancy,
    table,
)
from hitab.experiments.foraging.runs import default_workers, map_runs
from hitab.experiments.foraging.setups import SETUPS
from hitab.runtime.policies import install_hand_coded
from hitab.teams.hierarchy import Hierarchy, parse_structure

STRUCTURES = {
    "exp1": (("flat", TRAINED), ("5", TRAINED)),
    "exp2": (("5", TRAINED), ("5x5", TRAINED)),
    "exp3": (("5x5x5x5", TRAINED), ("5x5x5x5", HAND_CODED), ("flat", TRAINED)),
}
"""The structures (and behaviors) whose occupancy each setup measures."""


def _scene(setup: str) -> str:
    f = SETUPS[setup].field
    return f"{f.agents} agents, {f.size[0]:.0f} x {f.size[1]:.0f}, {len(f.boxes)} boxes"


def swap_names(structure: str) -> list[str]:
    """The automata a swap can replace in ``structure``: the agents', then the controllers'."""
    levels = len(parse_structure(structure))
    names = list(AGENT_ORDER)
    if levels == 0:
        names.remove("join")  # only controllers command it
    if levels >= 1:
        names.append(control_forage_name(1))
    if levels >= 2:
        names.append("control-forage-N")  # every level >= 2 at once (one trained automaton)
    return names


def swap_task(
    setup: str,
    structure: str,
    swap: str,
    trained: dict[str, Any],
    *,
    steps: int,
    seed: int,
) -> tuple[str, int, int]:
    """Boxes collected in ``steps`` by the trained team with ``swap`` hand-coded.

    ``swap`` is an automaton name of :func:`swap_names`, ``"trained"`` (nothing swapped) or
    ``"hand-coded"`` (everything).

    Returns:
        ``(swap, seed, boxes)``.
    """
    s = SETUPS[setup]
    world = s.field.world(seed)
    swapped(world, structure, swap, trained).run(steps)
    return swap, seed, world.collected


def swapped(world: Foraging, structure: str, swap: str, trained: dict[str, Any]) -> Hierarchy:
    """The team of :func:`swap_task` on ``world``, built and ready to run.

    The swapped automaton is replaced by its script's draft (the trained one may select fewer
    features than the rule reads), whose transitions are then the rule.
    """
    branching = parse_structure(structure)
    levels = len(branching)
    if swap == HAND_CODED:
        return build_hierarchy(world, behaviors_of(HAND_CODED, trained), branching)
    behaviors = behaviors_of(TRAINED, trained)
    if swap == TRAINED:
        return build_hierarchy(world, behaviors, branching)
    if swap not in swap_names(structure):
        raise HitabError(
            f"cannot swap {swap!r} in structure {structure!r}, expected one of: "
            f"{', '.join(swap_names(structure))}"
        )
    hand = hand_coded_behaviors(behaviors.design)
    if swap == control_forage_name(1):
        behaviors = replace(behaviors, level1=hand.level1)
        names = {swap}
    elif swap == "control-forage-N":
        behaviors = replace(behaviors, upper=hand.upper)
        names = {control_forage_name(k) for k in range(2, levels + 1)}
    else:
        drafts = {a.name: a for a in hand.agents}
        agents = tuple(drafts[a.name] if a.name == swap else a for a in behaviors.agents)
        behaviors = replace(behaviors, agents=agents)
        names = {swap}
    h = build_hierarchy(world, behaviors, branching)
    install_hand_coded(h.runtimes, [sc for sc in behaviors.scripts(levels) if sc.name in names])
    return h


@dataclass(frozen=True)
class SwapRow:
    """One swap's boxes over the seeds, and its test against the fully trained team."""

    swap: str
    boxes: list[int]
    mean: float
    half_width: float
    t: float
    p_adjusted: float


def summarise_swaps(results: Sequence[tuple[str, int, int]], order: Sequence[str]) -> list[SwapRow]:
    """Mean, 95 % interval and the Bonferroni-corrected Welch test against ``"trained"``."""
    by: dict[str, list[tuple[int, int]]] = {}
    for swap, seed, boxes in results:
        by.setdefault(swap, []).append((seed, boxes))
    base = np.array([b for _, b in sorted(by[TRAINED])], dtype=np.float64)
    tested = [s for s in order if s != TRAINED]
    rows = []
    for swap in order:
        x = np.array([b for _, b in sorted(by[swap])], dtype=np.float64)
        n = x.size
        hw = float(stats.half_width(x))
        t_stat, p_adj = 0.0, 1.0
        if swap != TRAINED and n > 1 and (x.std() > 0 or base.std() > 0):
            t_stat, p = stats.welch(x, base)
            p_adj = stats.bonferroni(p, len(tested))
        rows.append(SwapRow(swap, x.astype(int).tolist(), float(x.mean()), hw, t_stat, p_adj))
    return rows


def _call(job: Callable[[], Any]) -> Any:
    """Run one job (a picklable ``functools.partial``); :func:`map_runs` maps it."""
    return job()


def run_diagnostics(
    *,
    behaviors: Path,
    out_dir: Path = Path("hitab-results/foraging"),
    occupancy_steps: int = 20_000,
    occupancy_setups: str = "exp3",
    occupancy_seeds: int = 1,
    rules: str = "",
    reading_behaviors: Path | None = None,
    swap_setup: str = "exp1",
    swap_structure: str = "flat",
    swap_steps: int = 20_000,
    seeds: int = 5,
    swaps: bool = True,
    workers: int = 0,
    console: Any = None,
) -> Path:
    """Run both measurements and write the report; returns its path.

    Args:
        occupancy_setups: comma-separated setups whose structures (:data:`STRUCTURES`) are
            sampled.
        occupancy_seeds: world seeds (from 0) per occupancy row.
        rules: world rules (:meth:`Rules.parse`) of a second reading to sample besides the
            default one ("": the default rules).
        reading_behaviors: the trained behaviors of that second reading (another design;
            default: ``behaviors``). Without it and without ``rules``, only the default reading
            is sampled.
        swaps: run the swaps (False: keep those of the folder's previous report, if any).
        seeds: world seeds per swap.
    """
    from rich.console import Console
    from rich.progress import Progress

    con = console if console is not None else Console(stderr=True)
    if seeds < 1 or occupancy_steps < 1 or swap_steps < 1 or occupancy_seeds < 1:
        raise HitabError("seeds and steps must be positive")
    setups = [x.strip() for x in occupancy_setups.split(",") if x.strip()]
    for name in [*setups, swap_setup]:
        if name not in STRUCTURES:
            raise HitabError(f"unknown setup {name!r}, expected one of: {', '.join(STRUCTURES)}")
    trained = json.loads(behaviors.read_text())
    readings = [(trained, Rules())]
    if rules.strip() or reading_behaviors is not None:
        other = json.loads(reading_behaviors.read_text()) if reading_behaviors else trained
        readings.append((other, Rules.parse(rules)))
    every = max(1, occupancy_steps // 200)
    occ_jobs = [
        partial(
            occupancy,
            setup,
            st,
            lb,
            behaviors_dict,
            steps=occupancy_steps,
            seed=seed,
            every=every,
            rules=r.to_dict(),
        )
        for setup in setups
        for behaviors_dict, r in readings
        for st, lb in STRUCTURES[setup]
        for seed in range(occupancy_seeds)
    ]
    order = [TRAINED, *swap_names(swap_structure), HAND_CODED]
    swap_jobs = [
        partial(swap_task, swap_setup, swap_structure, sw, trained, steps=swap_steps, seed=s)
        for sw in order
        for s in range(seeds)
    ]
    if not swaps:
        swap_jobs = []
    n_workers = workers or default_workers()
    t0 = time.perf_counter()
    with Progress(console=con) as bar:
        task = bar.add_task(
            f"diagnostics: {len(occ_jobs) + len(swap_jobs)} runs on {n_workers} worker(s)",
            total=len(occ_jobs) + len(swap_jobs),
        )
        jobs: list[Callable[[], Any]] = [*occ_jobs, *swap_jobs]
        done = map_runs(_call, jobs, workers=n_workers, on_result=lambda _: bar.advance(task))
    seconds = time.perf_counter() - t0
    occ: list[Occupancy] = done[: len(occ_jobs)]
    folder = out_dir / "foraging"
    folder.mkdir(parents=True, exist_ok=True)
    if swaps:
        swap_meta = {
            "swaps": [asdict(r) for r in summarise_swaps(done[len(occ_jobs) :], order)],
            "swap_setup": swap_setup,
            "swap_structure": swap_structure,
            "swap_steps": swap_steps,
        }
    else:
        swap_meta = _kept_swaps(folder / "diagnostics.json")
    (folder / "diagnostics.json").write_text(
        json.dumps(
            {
                "occupancy": [asdict(o) for o in occ],
                **swap_meta,
                "seconds": seconds,
                "swaps_run": swaps,
            }
        )
        + "\n"
    )
    report = out_dir / "foraging-diagnostics.md"
    report.write_text(_report(occ, swap_meta, seconds, behaviors, swaps))
    return report


def _kept_swaps(path: Path) -> dict[str, Any]:
    """The swaps of the report in ``path`` (none if there is no readable one)."""
    try:
        old = json.loads(path.read_text())
        keys = ("swaps", "swap_setup", "swap_structure", "swap_steps")
        return {k: old[k] for k in keys}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _report(
    occ: Sequence[Occupancy],
    swap_meta: dict[str, Any],
    seconds: float,
    behaviors: Path,
    swaps_run: bool,
) -> str:
    lines = [
        "# Box foraging: diagnostics",
        "",
        "Generated by `hitab experiment foraging-diagnostics` "
        "(`src/hitab/experiments/foraging/diagnostics.py`) with the trained behaviors of "
        f"`{behaviors}`; see [foraging.md](foraging.md) for the "
        f"experiments these explain. Wall time {seconds:.0f} s"
        + ("" if swaps_run else " (the swaps were kept from the previous report)")
        + ".",
        "",
    ]
    for setup in dict.fromkeys(o.setup for o in occ):
        mine = [o for o in occ if o.setup == setup]
        seeds = sorted({o.seed for o in mine})
        lines += [
            f"## Occupancy in {setup} ({_scene(setup)})",
            "",
            f"{len(seeds)} run(s) (world seeds {seeds[0]} to {seeds[-1]}) of {mine[0].steps:,} "
            f"steps per row, sampled every {mine[0].times[0] if mine[0].times else 0} steps; "
            "shares are time averages, averaged over the runs. *Stalled*: moved less than 1 "
            "unit in the last 1,000 steps. *Stranded*: holds a box that lacks holders, other "
            "than the one its controller is gathering at, while it gathers. The longest "
            "stretch without a delivery and the boxes are means over the runs.",
            "",
            *table(mine),
            "",
        ]
    rows = [SwapRow(**r) for r in swap_meta.get("swaps", [])]
    if rows:
        setup, structure = swap_meta["swap_setup"], swap_meta["swap_structure"]
        lines += [
            f"## Swaps: {setup}, structure {structure}, {swap_meta['swap_steps']:,} steps, "
            f"{len(rows[0].boxes)} seeds",
            "",
            "The trained team with one automaton replaced by its teacher's own rule. Welch "
            "t-tests against the fully trained team, Bonferroni-corrected over the rows tested.",
            "",
            "| team | boxes (mean ± 95 % CI) | per seed | t | p (Bonferroni) |",
            "| --- | ---: | --- | ---: | ---: |",
        ]
        for r in rows:
            label = r.swap if r.swap in (TRAINED, HAND_CODED) else f"trained, hand-coded {r.swap}"
            test = "" if r.swap == TRAINED else f"{r.t:.2f} | {r.p_adjusted:.3g}"
            lines.append(
                f"| {label} | {r.mean:.1f} ± {r.half_width:.1f} | "
                f"{', '.join(map(str, r.boxes))} | {test or ' | '} |"
            )
    return "\n".join(lines) + "\n"


__all__ = [
    "STRUCTURES",
    "Occupancy",
    "SwapRow",
    "occupancy",
    "run_diagnostics",
    "summarise_swaps",
    "swap_names",
    "swap_task",
    "swapped",
]
