"""The box-foraging experiments of dissertation section 7.4 (Figures 7.7 to 7.9).

Three setups, each a set of treatments run for the same seeds:

- ``exp1``: 50 independent agents against ten level-1 controllers of five agents, each with the
  trained and the hand-coded behaviors, in a 200 x 200 field. The dissertation does not give this
  experiment's boxes; this reproduction uses ten boxes that each need five agents (the second
  experiment's ten boxes, all of the small kind).
- ``exp2``: one level (ten controllers of five) against two levels (two level-2 controllers of
  five level-1 controllers of five), eight boxes needing five agents and two needing 25.
- ``exp3``: 625 independent agents against a four-level hierarchy (``5x5x5x5``: 625 agents, 156
  controllers) in a 225 x 225 field with 25 size-5, five size-25 and one size-125 box.

Run ``r`` of every treatment uses world seed ``seed + r``, so treatments start from the same
placements. A run is a pure function of its task (:func:`run_task`), so the same seeds give the
same results whether the runs go to worker processes or to a Dask cluster (:func:`execute`).
Reports (:func:`write_setup`, :func:`write_report`): mean boxes collected over time with 95 %
confidence bands (PNG), per-run CSV, and a markdown report with Bonferroni-corrected two-tailed
Welch t-tests at the final step beside the dissertation's conclusions.
"""

from __future__ import annotations

import csv
import functools
import itertools
import json
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from hitab.domains.foraging.training import (
    ForagingBehaviors,
    build_hierarchy,
    hand_coded_behaviors,
    sample_counts_table,
)
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.experiments.runstore import RunStore, digest, run_key, typed
from hitab.teams.hierarchy import parse_structure

T = TypeVar("T")
R = TypeVar("R")

DEFAULT_RUNS = 100
"""Runs per treatment in the dissertation."""
DEFAULT_STEPS = 100_000
"""Timesteps per run in the dissertation."""
CONFIDENCE = 0.95
"""Confidence of the bands and of the tests."""


@dataclass(frozen=True)
class Treatment:
    """One arm of an experiment.

    Attributes:
        name: label in figures and tables.
        structure: the hierarchy, ``"flat"`` for independent agents or e.g. ``"5x5"``.
        behaviors: ``"trained"`` or ``"hand-coded"``.
    """

    name: str
    structure: str
    behaviors: str


@dataclass(frozen=True)
class Setup:
    """One experiment.

    Attributes:
        name: ``exp1``, ``exp2`` or ``exp3``.
        title: one line for the report.
        agents: number of agents.
        size: the field's width and height.
        boxes: the need of each box.
        treatments: the arms.
        comparisons: pairs of treatment names tested at the final step.
        found: what the dissertation found for each comparison, in the same order.
        dissertation: what the dissertation concluded, for the report.
        figure: the dissertation's figure number.
        note: a choice this reproduction made where the dissertation is silent.
    """

    name: str
    title: str
    agents: int
    size: tuple[float, float]
    boxes: tuple[int, ...]
    treatments: tuple[Treatment, ...]
    comparisons: tuple[tuple[str, str], ...]
    found: tuple[str, ...]
    dissertation: str
    figure: str
    note: str = ""

    def treatment(self, name: str) -> Treatment:
        """The treatment called ``name``."""
        for t in self.treatments:
            if t.name == name:
                return t
        raise HitabError(
            f"setup {self.name} has no treatment {name!r}, expected one of: "
            f"{', '.join(t.name for t in self.treatments)}"
        )


SETUPS: dict[str, Setup] = {
    "exp1": Setup(
        "exp1",
        "One-level hierarchies: 50 independent agents vs ten controllers of five",
        50,
        (200.0, 200.0),
        (5,) * 10,
        (
            Treatment("independent, trained", "flat", "trained"),
            Treatment("independent, hand-coded", "flat", "hand-coded"),
            Treatment("10 controllers x 5, trained", "5", "trained"),
            Treatment("10 controllers x 5, hand-coded", "5", "hand-coded"),
        ),
        (
            ("10 controllers x 5, trained", "independent, trained"),
            ("10 controllers x 5, hand-coded", "independent, hand-coded"),
            ("independent, trained", "independent, hand-coded"),
            ("10 controllers x 5, trained", "10 controllers x 5, hand-coded"),
        ),
        (
            "controllers significantly better",
            "controllers significantly better",
            "hand-coded better (significance not stated)",
            "trained significantly better",
        ),
        "Controllers beat the swarm significantly with both trained and hand-coded behaviors. "
        "The trained group beat the hand-coded group significantly (a more random exploration "
        "dispersed the agents better); in the swarm the same exploration did worse. Conclusion: "
        "training does not significantly impair performance.",
        "7.7",
        "The dissertation does not give this experiment's boxes; this reproduction uses ten "
        "boxes that each need five agents (the second experiment's count, all small).",
    ),
    "exp2": Setup(
        "exp2",
        "Two levels vs one: 2 x 5 x 5 against ten controllers of five",
        50,
        (200.0, 200.0),
        (5,) * 8 + (25,) * 2,
        (
            Treatment("one level (10 x 5)", "5", "trained"),
            Treatment("two levels (2 x 5 x 5)", "5x5", "trained"),
        ),
        (("two levels (2 x 5 x 5)", "one level (10 x 5)"),),
        ("two levels significantly better",),
        "Two levels significantly outperformed one: in the one-level case a group that found a "
        "25-agent box had to wait for four other groups to discover it at random.",
        "7.8",
    ),
    "exp3": Setup(
        "exp3",
        "Four levels (5x5x5x5: 625 agents, 156 controllers) vs 625 independent agents",
        625,
        (225.0, 225.0),
        (5,) * 25 + (25,) * 5 + (125,),
        (
            Treatment("625 independent", "flat", "trained"),
            Treatment("four levels (5x5x5x5)", "5x5x5x5", "trained"),
        ),
        (("four levels (5x5x5x5)", "625 independent"),),
        ("four levels far better",),
        "No contest: the swarm was simply outclassed; the point was that the approach scales to "
        "large numbers of agents and more complex environments.",
        "7.9",
    ),
}
"""The three experiments by name."""


@dataclass(frozen=True)
class RunTask:
    """One run: everything a worker needs (JSON-able, so any executor can ship it).

    Attributes:
        setup: the setup's name.
        treatment: the treatment's name.
        run: the run's index within its treatment.
        seed: the world's seed.
        steps: timesteps to run.
        sample_every: record the boxes collected every this many steps.
        behaviors: the trained behaviors as :meth:`ForagingBehaviors.to_dict`; None for
            hand-coded treatments.
    """

    setup: str
    treatment: str
    run: int
    seed: int
    steps: int
    sample_every: int
    behaviors: dict[str, Any] | None = field(default=None, hash=False, compare=False)


@dataclass(frozen=True)
class RunResult:
    """What one run produced.

    Attributes:
        setup: the setup's name.
        treatment: the treatment's name.
        run: the run's index.
        seed: the world's seed.
        steps: timesteps run.
        times: the sample times (steps), starting at 0.
        collected: boxes collected by each sample time.
        by_need: boxes collected by the end, by need.
        seconds: wall time of the run.
    """

    setup: str
    treatment: str
    run: int
    seed: int
    steps: int
    times: list[int]
    collected: list[int]
    by_need: dict[str, int]
    seconds: float

    @property
    def final(self) -> int:
        """Boxes collected by the last step."""
        return self.collected[-1]


_BEHAVIORS: dict[str, ForagingBehaviors] = {}


def _behaviors(task: RunTask, treatment: Treatment) -> ForagingBehaviors:
    if treatment.behaviors == "hand-coded":
        key = "hand-coded"
        if key not in _BEHAVIORS:
            _BEHAVIORS[key] = hand_coded_behaviors()
        return _BEHAVIORS[key]
    if task.behaviors is None:
        raise HitabError(f"task {task.treatment!r} run {task.run} needs trained behaviors")
    key = json.dumps(task.behaviors, sort_keys=True)
    if key not in _BEHAVIORS:  # parse once per worker process
        _BEHAVIORS[key] = ForagingBehaviors.from_dict(task.behaviors)
    return _BEHAVIORS[key]


def run_task(task: RunTask) -> RunResult:
    """Run one treatment once (a pure function of ``task``)."""
    setup = SETUPS[task.setup]
    treatment = setup.treatment(task.treatment)
    behaviors = _behaviors(task, treatment)
    world = Foraging(setup.agents, task.seed, size=setup.size, boxes=setup.boxes)
    h = build_hierarchy(world, behaviors, parse_structure(treatment.structure))
    times, collected = [0], [0]
    t0 = time.perf_counter()
    for t in range(1, task.steps + 1):
        h.step()
        if t % task.sample_every == 0 or t == task.steps:
            times.append(t)
            collected.append(world.collected)
    return RunResult(
        task.setup,
        task.treatment,
        task.run,
        task.seed,
        task.steps,
        times,
        collected,
        {str(k): v for k, v in sorted(world.collected_by_need.items())},
        time.perf_counter() - t0,
    )


def make_tasks(
    setup: Setup,
    *,
    runs: int,
    steps: int,
    seed: int = 0,
    sample_every: int | None = None,
    behaviors: ForagingBehaviors | None = None,
) -> list[RunTask]:
    """The runs of every treatment of ``setup``: run ``r`` uses world seed ``seed + r``.

    Args:
        setup: the experiment.
        runs: runs per treatment.
        steps: timesteps per run.
        seed: the first world seed.
        sample_every: sampling period of the curves (default: 100 samples per run).
        behaviors: the trained behaviors (needed when a treatment uses them).
    """
    if runs < 1 or steps < 1:
        raise HitabError(f"runs and steps must be positive, got runs={runs}, steps={steps}")
    every = sample_every or max(1, steps // 100)
    needs = any(t.behaviors == "trained" for t in setup.treatments)
    if needs and behaviors is None:
        raise HitabError(f"setup {setup.name} needs the trained behaviors")
    payload = behaviors.to_dict() if behaviors is not None else None
    return [
        RunTask(
            setup.name,
            t.name,
            r,
            seed + r,
            steps,
            every,
            payload if t.behaviors == "trained" else None,
        )
        for r in range(runs)
        for t in setup.treatments
    ]


def execute(
    tasks: Sequence[RunTask],
    *,
    workers: int = 1,
    dask: str | None = None,
    on_result: Callable[[RunResult], None] | None = None,
) -> list[RunResult]:
    """Run the tasks and return their results in task order (:func:`map_runs` of run_task).

    Args:
        tasks: the runs.
        workers: worker processes (1: in this process); ignored with ``dask``.
        dask: the scheduler address of an existing Dask cluster (``tcp://host:8786``).
        on_result: called as each run finishes (e.g. to advance a progress bar).
    """
    return map_runs(run_task, tasks, workers=workers, dask=dask, on_result=on_result)


def map_runs(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    *,
    workers: int = 1,
    dask: str | None = None,
    on_result: Callable[[R], None] | None = None,
) -> list[R]:
    """``[fn(t) for t in tasks]``, in this process, in worker processes or on a Dask cluster.

    ``fn`` and the tasks must be picklable for workers and Dask (module-level functions,
    dataclasses, ``functools.partial`` of those). Results come back in task order; ``on_result``
    is called as each finishes.
    """
    results: dict[int, R] = {}

    def done(i: int, r: R) -> None:
        results[i] = r
        if on_result is not None:
            on_result(r)

    if dask is not None:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed

        # dask.distributed's Client and as_completed carry no type annotations.
        with Client(dask) as client:  # type: ignore[no-untyped-call]
            futures = client.map(fn, list(tasks), pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for fut in dask_completed(futures):  # type: ignore[no-untyped-call]
                done(index[fut.key], fut.result())
    elif workers <= 1:
        for i, task in enumerate(tasks):
            done(i, fn(task))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            pending = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
            for fut in as_completed(pending):
                done(pending[fut], fut.result())
    if len(results) != len(tasks):
        raise HitabError(f"{len(tasks) - len(results)} run(s) returned no result")
    return [results[i] for i in range(len(tasks))]


def task_key(task: RunTask) -> str:
    """The run store key of a task: its setup, treatment, seed, steps, behaviors and the code."""
    setup = SETUPS[task.setup]
    treatment = setup.treatment(task.treatment)
    return run_key(
        {
            "experiment": "foraging",
            "setup": task.setup,
            "agents": setup.agents,
            "size": list(setup.size),
            "boxes": list(setup.boxes),
            "treatment": task.treatment,
            "structure": treatment.structure,
            "behaviors_kind": treatment.behaviors,
            "run": task.run,
            "seed": task.seed,
            "steps": task.steps,
            "sample_every": task.sample_every,
            "behaviors": digest(task.behaviors) if task.behaviors is not None else None,
        }
    )


def stored_run(stored: Mapping[str, Any], task: RunTask) -> RunResult:
    """A stored result of ``task``, refused (:class:`HitabError`) unless it is one: the types,
    the task's own fields and sample times, and a curve of boxes that never goes down."""
    se = task.sample_every
    times = [0, *range(se, task.steps + 1, se)] + ([task.steps] if task.steps % se else [])
    fields = ("setup", "treatment", "run", "seed", "steps")
    r = typed(RunResult, stored, {**{f: getattr(task, f) for f in fields}, "times": times})
    c = r.collected
    if len(c) != len(times) or c[0] != 0 or any(b < a for a, b in itertools.pairwise(c)):
        raise HitabError(f"collected is not a count by each sample time: {str(c)[:60]}")
    if sum(r.by_need.values()) != c[-1] or r.seconds < 0:
        raise HitabError(f"by_need {r.by_need} or seconds {r.seconds} disagree with the run")
    return r


def execute_stored(
    tasks: Sequence[RunTask],
    store: RunStore,
    *,
    resume: bool = True,
    workers: int = 1,
    dask: str | None = None,
    on_result: Callable[[RunResult], None] | None = None,
) -> tuple[list[RunResult], int]:
    """:func:`execute` with a run store: finished runs are kept, and reused when resuming.

    Each new run is appended to ``store`` as soon as its result comes back, so a run that
    finished is never lost; with ``resume``, runs already in the store (same settings, same
    code) are loaded instead of run again.

    Returns:
        the results in task order, and how many of them came from the store.
    """
    keys = [task_key(t) for t in tasks]
    loaded: dict[int, RunResult] = {}
    for i, (key, task) in enumerate(zip(keys, tasks, strict=True)):
        # A result that does not check (another version of RunResult, a damaged or edited
        # file) is refused and runs again.
        run = store.load(key, functools.partial(stored_run, task=task)) if resume else None
        if run is not None:
            loaded[i] = run
    todo = [i for i in range(len(tasks)) if i not in loaded]
    key_of = {(tasks[i].setup, tasks[i].treatment, tasks[i].run): keys[i] for i in todo}

    def done(r: RunResult) -> None:
        store.put(key_of[(r.setup, r.treatment, r.run)], asdict(r))
        if on_result is not None:
            on_result(r)

    fresh = execute([tasks[i] for i in todo], workers=workers, dask=dask, on_result=done)
    results = {**loaded, **dict(zip(todo, fresh, strict=True))}
    return [results[i] for i in range(len(tasks))], len(loaded)


# -- statistics -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Arm:
    """The runs of one treatment, summarised.

    Attributes:
        name: the treatment.
        runs: number of runs.
        times: sample times, shape (n_times,).
        mean: mean boxes collected at each time.
        half_width: half width of the 95 % confidence interval of the mean at each time.
        finals: boxes collected by the last step, per run.
    """

    name: str
    runs: int
    times: list[int]
    mean: list[float]
    half_width: list[float]
    finals: list[int]

    @property
    def final_mean(self) -> float:
        """Mean boxes collected by the last step."""
        return float(np.mean(self.finals))

    @property
    def final_half_width(self) -> float:
        """Half width of its 95 % confidence interval."""
        return self.half_width[-1]


@dataclass(frozen=True)
class Test:
    """A two-tailed Welch t-test of two treatments at the final step.

    Attributes:
        a: the first treatment (the one expected to be better).
        b: the second.
        diff: mean of ``a`` minus mean of ``b``.
        t: the t statistic.
        p: the two-tailed p-value.
        p_bonferroni: ``p`` times the number of tests in the experiment (at most 1).
        significant: ``p_bonferroni < 0.05``.
    """

    a: str
    b: str
    diff: float
    t: float
    p: float
    p_bonferroni: float
    significant: bool


def _half_width(x: np.ndarray) -> np.ndarray:
    from scipy import stats

    n = x.shape[0]
    if n < 2:
        return np.zeros(x.shape[1:])
    sem = x.std(axis=0, ddof=1) / math.sqrt(n)
    return np.asarray(sem * stats.t.ppf(0.5 + CONFIDENCE / 2, n - 1))


def summarise(setup: Setup, results: Sequence[RunResult]) -> tuple[list[Arm], list[Test]]:
    """Curves with confidence bands per treatment, and the setup's tests at the final step."""
    from scipy import stats

    arms: list[Arm] = []
    for t in setup.treatments:
        rs = sorted((r for r in results if r.treatment == t.name), key=lambda r: r.run)
        if not rs:
            raise HitabError(f"no runs of treatment {t.name!r}")
        curves = np.array([r.collected for r in rs], dtype=np.float64)
        arms.append(
            Arm(
                t.name,
                len(rs),
                rs[0].times,
                curves.mean(axis=0).tolist(),
                _half_width(curves).tolist(),
                [r.final for r in rs],
            )
        )
    by_name = {a.name: a for a in arms}
    tests = []
    m = len(setup.comparisons)
    for a, b in setup.comparisons:
        xa = np.array(by_name[a].finals, dtype=np.float64)
        xb = np.array(by_name[b].finals, dtype=np.float64)
        if len(xa) < 2 or len(xb) < 2 or (xa.std() == 0 and xb.std() == 0):
            t_stat = math.inf if xa.mean() != xb.mean() else 0.0
            p = 0.0 if xa.mean() != xb.mean() else 1.0
        else:
            res = stats.ttest_ind(xa, xb, equal_var=False)
            t_stat, p = float(res.statistic), float(res.pvalue)
        p_adj = min(1.0, p * m)
        tests.append(
            Test(a, b, float(xa.mean() - xb.mean()), t_stat, p, p_adj, p_adj < 1 - CONFIDENCE)
        )
    return arms, tests


# -- reports ----------------------------------------------------------------------------------


def write_setup(
    setup: Setup,
    results: Sequence[RunResult],
    out: Path,
    *,
    behaviors: ForagingBehaviors | None,
    workers: str,
    seconds: float,
    loaded: int = 0,
) -> list[Path]:
    """Write a setup's per-run CSV, figure and summary under ``out/foraging/``.

    Returns:
        the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "foraging"
    folder.mkdir(parents=True, exist_ok=True)
    arms, tests = summarise(setup, results)
    runs_csv = folder / f"{setup.name}-runs.csv"
    with runs_csv.open("w", newline="") as fh:
        w = csv.writer(fh)
        needs = sorted({k for r in results for k in r.by_need}, key=int)
        w.writerow(
            ["setup", "treatment", "run", "seed", "steps", "collected", "seconds"]
            + [f"collected_need_{k}" for k in needs]
        )
        for r in sorted(results, key=lambda r: (r.treatment, r.run)):
            w.writerow(
                [r.setup, r.treatment, r.run, r.seed, r.steps, r.final, f"{r.seconds:.2f}"]
                + [r.by_need.get(k, 0) for k in needs]
            )
    curves_csv = folder / f"{setup.name}-curves.csv"
    with curves_csv.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["treatment", "t", "mean", "ci_low", "ci_high"])
        for a in arms:
            for t, m, h in zip(a.times, a.mean, a.half_width, strict=True):
                w.writerow([a.name, t, f"{m:.4f}", f"{m - h:.4f}", f"{m + h:.4f}"])
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    for a in arms:
        mean, hw = np.array(a.mean), np.array(a.half_width)
        ax.plot(a.times, mean, label=a.name)
        ax.fill_between(a.times, mean - hw, mean + hw, alpha=0.25)
    ax.set_xlabel("timestep")
    ax.set_ylabel("boxes collected (mean, 95% CI)")
    ax.set_title(f"{setup.name}: {setup.title}", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    png = folder / f"{setup.name}.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    summary = {
        "setup": setup.name,
        "runs": arms[0].runs,
        "steps": results[0].steps,
        "executor": workers,
        "seconds": round(seconds, 1),
        "loaded_runs": loaded,
        "arms": [asdict(a) for a in arms],
        "tests": [asdict(t) for t in tests],
        "mean_run_seconds": {
            a.name: round(float(np.mean([r.seconds for r in results if r.treatment == a.name])), 2)
            for a in arms
        },
        "sample_counts": sample_counts_table(behaviors) if behaviors is not None else [],
    }
    js = folder / f"{setup.name}.json"
    js.write_text(json.dumps(summary, indent=1) + "\n")
    return [runs_csv, curves_csv, png, js]


def _by_need(runs_csv: Path) -> dict[str, dict[str, float]]:
    """Mean boxes collected per need, by treatment, from a per-run CSV (empty if missing)."""
    if not runs_csv.exists():
        return {}
    with runs_csv.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    out: dict[str, dict[str, float]] = {}
    for name in dict.fromkeys(r["treatment"] for r in rows):
        mine = [r for r in rows if r["treatment"] == name]
        cols = [c for c in mine[0] if c.startswith("collected_need_")]
        out[name] = {
            c.removeprefix("collected_need_"): float(np.mean([float(r[c]) for r in mine]))
            for c in cols
        }
    return out


def _verdict(test: dict[str, Any]) -> str:
    if not test["significant"]:
        return "no significant difference"
    better = test["a"] if test["diff"] > 0 else test["b"]
    return f"**{better}** significantly better"


def write_report(out: Path) -> Path:
    """Write ``out/foraging.md`` from every setup summary found under ``out/foraging/``."""
    folder = out / "foraging"
    summaries = []
    for name in SETUPS:
        p = folder / f"{name}.json"
        if p.exists():
            summaries.append(json.loads(p.read_text()))
    if not summaries:
        raise HitabError(f"no foraging results under {folder}; run an experiment first")
    lines = [
        "# Box foraging with agent hierarchies (dissertation section 7.4)",
        "",
        "Generated by `hitab experiment foraging --setup exp1|exp2|exp3` "
        "(`src/hitab/experiments/foraging.py`); see `docs/foraging.md` for the world, the "
        "behaviors and how to reproduce. Numbers are measured by the code in this repository.",
        "",
        "Tests: two-tailed Welch t-tests of the boxes collected by the final step, Bonferroni-"
        "corrected for the number of tests of each experiment, at the 95 % level. Bands and "
        "intervals: 95 % t-intervals of the mean over runs. Run `r` of every treatment starts "
        "from the same placement (world seed `r`).",
        "",
        "*Trained* behaviors are the automata learned from the scripted teachers' examples; "
        "*hand-coded* behaviors are the same automata run by the teachers' own rules "
        "(`hitab.runtime.policies`), so the difference between the two is what learning from a "
        "few examples costs. Fewer runs and steps than the dissertation's mean wider intervals: "
        "a difference reported as not significant here may still exist.",
        "",
    ]
    counts: list[list[Any]] = next(
        (s["sample_counts"] for s in summaries if s["sample_counts"]), []
    )
    if counts:
        lines += [
            "## Trained behaviors: sample counts",
            "",
            "Examples recorded while the scripted teachers trained each automaton (provided: "
            "changes of state and explicit keep-doing; all: with the default examples).",
            "",
            "| automaton | provided | all |",
            "| --- | ---: | ---: |",
        ]
        lines += [f"| {n} | {p} | {t} |" for n, p, t in counts]
        lines.append("")
    for s in summaries:
        setup = SETUPS[s["setup"]]
        boxes = ", ".join(f"{setup.boxes.count(k)} x size {k}" for k in sorted(set(setup.boxes)))
        lines += [
            f"## {setup.name}: {setup.title}",
            "",
            f"Dissertation: Figure {setup.figure}, {DEFAULT_RUNS} runs of {DEFAULT_STEPS:,} "
            f"steps per treatment. **This report: {s['runs']} runs of {s['steps']:,} steps per "
            f"treatment** ({s['executor']}, {s['seconds']:.0f} s of wall time"
            + (
                f"; {s['loaded_runs']} of the {s['runs'] * len(setup.treatments)} runs were "
                "loaded from the run store, computed earlier by the same code"
                if s.get("loaded_runs")
                else ""
            )
            + "). Field "
            f"{setup.size[0]:.0f} x {setup.size[1]:.0f}, {setup.agents} agents, boxes: {boxes}."
            + (f" {setup.note}" if setup.note else ""),
            "",
            f"![{setup.name}](foraging/{setup.name}.png)",
            "",
            "| treatment | runs | boxes by the last step (mean ± 95 % CI) | of which, by need "
            "(mean) | s per run |",
            "| --- | ---: | ---: | --- | ---: |",
        ]
        by_need = _by_need(folder / f"{setup.name}-runs.csv")
        for a in s["arms"]:
            needs = ", ".join(f"{k}: {v:.1f}" for k, v in by_need.get(a["name"], {}).items())
            lines.append(
                f"| {a['name']} | {a['runs']} | {np.mean(a['finals']):.2f} ± "
                f"{a['half_width'][-1]:.2f} | {needs} | {s['mean_run_seconds'][a['name']]:.1f} |"
            )
        lines += [
            "",
            "| comparison (a vs b) | a - b | t | p | p (Bonferroni) | here | dissertation |",
            "| --- | ---: | ---: | ---: | ---: | --- | --- |",
        ]
        for t, found in zip(s["tests"], setup.found, strict=True):
            lines.append(
                f"| {t['a']} vs {t['b']} | {t['diff']:+.2f} | {t['t']:.2f} | {t['p']:.3g} | "
                f"{t['p_bonferroni']:.3g} | {_verdict(t)} | {found} |"
            )
        lines += ["", f"Dissertation's conclusion: {setup.dissertation}", ""]
    path = out / "foraging.md"
    path.write_text("\n".join(lines))
    return path


def default_workers() -> int:
    """Worker processes by default: the machine's cores."""
    return max(1, os.cpu_count() or 1)


__all__ = [
    "DEFAULT_RUNS",
    "DEFAULT_STEPS",
    "SETUPS",
    "RunResult",
    "RunTask",
    "Setup",
    "Treatment",
    "default_workers",
    "execute",
    "make_tasks",
    "run_setup",
    "run_task",
    "summarise",
    "write_report",
    "write_setup",
]


def run_setup(
    name: str,
    *,
    runs: int = DEFAULT_RUNS,
    steps: int = DEFAULT_STEPS,
    workers: int = 0,
    dask: str | None = None,
    out: Path = Path("docs/results"),
    seed: int = 0,
    train_seed: int = 0,
    behaviors_file: Path | None = None,
    sample_every: int | None = None,
    store: Path | None = None,
    resume: bool = True,
    console: Any = None,
) -> Path:
    """Train (or load) the behaviors, run one setup with a progress bar, write the reports.

    Every finished run is appended to a run store (:mod:`hitab.experiments.runstore`) as it
    comes back; run again with the same settings and code, the setup loads the runs already
    there and runs only the rest, so an interrupted experiment resumes where it stopped.

    Args:
        name: ``exp1``, ``exp2`` or ``exp3``.
        runs: runs per treatment.
        steps: timesteps per run.
        workers: worker processes (0: one per core); ignored with ``dask``.
        dask: scheduler address of an existing Dask cluster.
        out: report folder (``foraging.md`` and ``foraging/``).
        seed: the first world seed.
        train_seed: seed of the scripted teachers' training.
        behaviors_file: trained behaviors saved by an earlier run (skips training).
        sample_every: sampling period of the curves.
        store: the run store (default ``out/foraging/<name>-runs.jsonl``).
        resume: reuse the runs already in the store (False: run everything again, still
            appending to the store).
        console: a rich console for progress and messages (default: a new one).

    Returns:
        the markdown report's path.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from hitab.domains.foraging.training import train_behaviors

    if name not in SETUPS:
        raise HitabError(f"unknown setup {name!r}, expected one of: {', '.join(SETUPS)}")
    con = console if console is not None else Console(stderr=True)
    setup = SETUPS[name]
    folder = out / "foraging"
    folder.mkdir(parents=True, exist_ok=True)
    # The run store first: a bad path fails before any training or run.
    run_store = RunStore(store if store is not None else folder / f"{name}-runs.jsonl")
    run_store.touch()
    if run_store.skipped:
        con.print(
            f"run store {run_store.path}: ignored {run_store.skipped} unreadable line(s)",
            markup=False,
        )
    if behaviors_file is not None:
        behaviors = ForagingBehaviors.from_dict(json.loads(behaviors_file.read_text()))
    else:
        t0 = time.perf_counter()
        con.print(f"training the behaviors (seed {train_seed}) ...", markup=False)
        behaviors = train_behaviors(train_seed)
        con.print(f"trained in {time.perf_counter() - t0:.0f} s", markup=False)
        (folder / "behaviors.json").write_text(json.dumps(behaviors.to_dict()) + "\n")
    tasks = make_tasks(
        setup, runs=runs, steps=steps, seed=seed, sample_every=sample_every, behaviors=behaviors
    )
    n_workers = workers or default_workers()
    where = f"Dask cluster {dask}" if dask else f"{n_workers} worker process(es)"
    t0 = time.perf_counter()
    columns = (
        *Progress.get_default_columns()[:1],
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=con) as bar:
        job = bar.add_task(f"{name}: {len(tasks)} runs on {where}", total=len(tasks))
        results, loaded = execute_stored(
            tasks,
            run_store,
            resume=resume,
            workers=n_workers,
            dask=dask,
            on_result=lambda r: bar.advance(job),
        )
        bar.advance(job, loaded)
    if loaded:
        con.print(f"{loaded} of {len(tasks)} runs loaded from {run_store.path}", markup=False)
    if run_store.refused:
        con.print(
            f"run store {run_store.path}: refused {run_store.refused} stored run(s) that did "
            f"not check, and ran them again ({run_store.refusals[0]})",
            markup=False,
        )
    seconds = time.perf_counter() - t0
    write_setup(
        setup, results, out, behaviors=behaviors, workers=where, seconds=seconds, loaded=loaded
    )
    return write_report(out)
