"""Why the box-foraging results come out as they do: two measurements behind the report.

``hitab experiment foraging-diagnostics`` runs both and writes
``docs/results/foraging-diagnostics.md`` (and ``foraging/diagnostics.json``):

- **Occupancy** (:func:`occupancy`): one run of a setup and structure, sampled every ``every``
  steps: the share of level-1 controllers that a controller above commands (their root runs a
  wrapper of the level above, not their own ``control-forage-1``), the share of agents holding a
  box, and the share holding a box that has fewer holders than it needs (waiting for help). For
  the third setup it tells whether the hierarchy's agents are busy with big boxes while no one
  forages for small ones, and how often the swarm's agents wait.
- **Swaps** (:func:`swap_task`): the trained team with one automaton at a time replaced by its
  hand-coded version (its teacher's rule, :func:`~hitab.runtime.policies.install_hand_coded`),
  several seeds each, beside the fully trained and fully hand-coded teams. A swap that recovers
  most of the gap names the learned behavior that costs the boxes. Welch t-tests against the
  fully trained team, Bonferroni-corrected over the swaps.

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

from hitab.domains.foraging.teachers import control_forage_name
from hitab.domains.foraging.teams import (
    AGENT_ORDER,
    ForagingBehaviors,
    build_hierarchy,
    hand_coded_behaviors,
)
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.experiments import stats
from hitab.experiments.foraging.runs import default_workers, map_runs
from hitab.experiments.foraging.setups import SETUPS
from hitab.runtime.policies import install_hand_coded
from hitab.teams.hierarchy import Hierarchy, parse_structure

TRAINED = "trained"
HAND_CODED = "hand-coded"


@dataclass(frozen=True)
class Occupancy:
    """What one run's agents and level-1 controllers were doing, sampled over time.

    Attributes:
        setup, structure, behaviors, seed, steps: the run.
        times: sample times.
        commanded: share of level-1 controllers commanded from above (0 without levels >= 2).
        gathering: share of agents whose commanded behavior is the design's gather behavior
            (``goto`` or ``join`` of an agent that holds a box: walking to a gathering point).
        holding: share of agents holding a box.
        waiting: share of agents holding a box that has fewer holders than it needs.
        collected: boxes collected by each sample time.
    """

    setup: str
    structure: str
    behaviors: str
    seed: int
    steps: int
    times: list[int]
    commanded: list[float]
    gathering: list[float]
    holding: list[float]
    waiting: list[float]
    collected: list[int]

    def mean(self, name: str) -> float:
        """Time average of one sampled share."""
        values: list[float] = getattr(self, name)
        return float(np.mean(values)) if values else 0.0


def _exp3_scene() -> str:
    f = SETUPS["exp3"].field
    return f"{f.agents} agents, {f.size[0]:.0f} x {f.size[1]:.0f}, {len(f.boxes)} boxes"


def _behaviors(label: str, trained: dict[str, Any] | None) -> ForagingBehaviors:
    """The trained behaviors, or the hand-coded ones of the same controllers' design."""
    if label == HAND_CODED:
        if trained is None:
            return hand_coded_behaviors()
        return hand_coded_behaviors(ForagingBehaviors.from_dict(trained).design)
    if trained is None:
        raise HitabError("the trained behaviors are needed (--behaviors FILE)")
    return ForagingBehaviors.from_dict(trained)


def occupancy(
    setup: str,
    structure: str,
    label: str,
    trained: dict[str, Any] | None,
    *,
    steps: int,
    seed: int,
    every: int,
) -> Occupancy:
    """Run one setup and structure with ``label`` behaviors, sampling every ``every`` steps."""
    s = SETUPS[setup]
    branching = parse_structure(structure)
    world = Foraging(s.agents, seed, size=s.size, boxes=s.boxes)
    behaviors = _behaviors(label, trained)
    h = build_hierarchy(world, behaviors, branching)
    own = None
    if len(branching) >= 2:
        # The level-1 controllers' root is commanded; "own" is the state running their automaton.
        root = h.runtimes[1].program.nodes[0].automaton
        own = next(
            i
            for i, st in enumerate(root.states)
            if st.run is not None and st.run.name == control_forage_name(1)
        )
    gathers = np.zeros(0, dtype=np.intp)
    if branching:
        # Under a controller the agents' root has a state per command; those running the
        # design's gather behavior (goto or join, of a held box) are the gathering.
        gather = behaviors.design.gather
        agent_root = h.runtimes[0].program.nodes[0].automaton
        gathers = np.array(
            [i for i, st in enumerate(agent_root.states) if st.run and st.run.name == gather],
            dtype=np.intp,
        )
    times: list[int] = []
    commanded: list[float] = []
    gathering: list[float] = []
    holding: list[float] = []
    waiting: list[float] = []
    collected: list[int] = []
    for t in range(1, steps + 1):
        h.step()
        if t % every:
            continue
        held = world.attached >= 0
        times.append(t)
        if own is not None:
            roots = h.runtimes[1].stacks()[:, 0]
            commanded.append(float(np.mean(roots != own)))
        else:
            commanded.append(0.0)
        gathering.append(float(np.isin(h.runtimes[0].stacks()[:, 0], gathers).mean()))
        holding.append(float(held.mean()))
        waiting.append(float(world.waiting().mean()))
        collected.append(world.collected)
    return Occupancy(
        setup,
        structure,
        label,
        seed,
        steps,
        times,
        commanded,
        gathering,
        holding,
        waiting,
        collected,
    )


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
    world = Foraging(s.agents, seed, size=s.size, boxes=s.boxes)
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
        return build_hierarchy(world, _behaviors(HAND_CODED, trained), branching)
    behaviors = _behaviors(TRAINED, trained)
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
    swap_setup: str = "exp1",
    swap_structure: str = "flat",
    swap_steps: int = 20_000,
    seeds: int = 5,
    workers: int = 0,
    console: Any = None,
) -> Path:
    """Run both measurements and write the report; returns its path."""
    from rich.console import Console
    from rich.progress import Progress

    con = console if console is not None else Console(stderr=True)
    if seeds < 1 or occupancy_steps < 1 or swap_steps < 1:
        raise HitabError("seeds and steps must be positive")
    trained = json.loads(behaviors.read_text())
    every = max(1, occupancy_steps // 200)
    occ_jobs = [
        partial(occupancy, "exp3", st, lb, trained, steps=occupancy_steps, seed=0, every=every)
        for st, lb in (("5x5x5x5", TRAINED), ("5x5x5x5", HAND_CODED), ("flat", TRAINED))
    ]
    order = [TRAINED, *swap_names(swap_structure), HAND_CODED]
    swap_jobs = [
        partial(swap_task, swap_setup, swap_structure, sw, trained, steps=swap_steps, seed=s)
        for sw in order
        for s in range(seeds)
    ]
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
    swaps = summarise_swaps(done[len(occ_jobs) :], order)
    folder = out_dir / "foraging"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "diagnostics.json").write_text(
        json.dumps(
            {
                "occupancy": [asdict(o) for o in occ],
                "swaps": [asdict(r) for r in swaps],
                "swap_setup": swap_setup,
                "swap_structure": swap_structure,
                "swap_steps": swap_steps,
                "seconds": seconds,
            }
        )
        + "\n"
    )
    report = out_dir / "foraging-diagnostics.md"
    text = _report(occ, swaps, swap_setup, swap_structure, swap_steps, seconds, behaviors)
    report.write_text(text)
    return report


def _report(
    occ: Sequence[Occupancy],
    swaps: Sequence[SwapRow],
    setup: str,
    structure: str,
    steps: int,
    seconds: float,
    behaviors: Path,
) -> str:
    lines = [
        "# Box foraging: diagnostics",
        "",
        "Generated by `hitab experiment foraging-diagnostics` "
        "(`src/hitab/experiments/foraging/diagnostics.py`) with the trained behaviors of "
        f"`{behaviors}`; see [foraging.md](foraging.md) for the "
        f"experiments these explain. Wall time {seconds:.0f} s.",
        "",
        f"## Occupancy in the third setup ({_exp3_scene()})",
        "",
        f"One run (world seed {occ[0].seed}) of {occ[0].steps:,} steps per row, sampled every "
        f"{occ[0].times[0] if occ[0].times else 0} steps; time averages of the shares.",
        "",
        "| structure | behaviors | level-1 groups commanded from above | agents gathering "
        "| agents holding a box | agents waiting at a box that lacks holders | boxes |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for o in occ:
        lines.append(
            f"| {o.structure} | {o.behaviors} | {100 * o.mean('commanded'):.0f} % | "
            f"{100 * o.mean('gathering'):.0f} % | {100 * o.mean('holding'):.0f} % | "
            f"{100 * o.mean('waiting'):.0f} % | "
            f"{o.collected[-1] if o.collected else 0} |"
        )
    lines += [
        "",
        f"## Swaps: {setup}, structure {structure}, {steps:,} steps, {len(swaps[0].boxes)} seeds",
        "",
        "The trained team with one automaton replaced by its teacher's own rule. Welch t-tests "
        "against the fully trained team, Bonferroni-corrected over the rows tested.",
        "",
        "| team | boxes (mean ± 95 % CI) | per seed | t | p (Bonferroni) |",
        "| --- | ---: | --- | ---: | ---: |",
    ]
    for r in swaps:
        label = r.swap if r.swap in (TRAINED, HAND_CODED) else f"trained, hand-coded {r.swap}"
        test = "" if r.swap == TRAINED else f"{r.t:.2f} | {r.p_adjusted:.3g}"
        lines.append(
            f"| {label} | {r.mean:.1f} ± {r.half_width:.1f} | "
            f"{', '.join(map(str, r.boxes))} | {test or ' | '} |"
        )
    return "\n".join(lines) + "\n"


__all__ = [
    "Occupancy",
    "SwapRow",
    "occupancy",
    "run_diagnostics",
    "summarise_swaps",
    "swap_names",
    "swap_task",
    "swapped",
]
