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

The package, by job: :mod:`~hitab.experiments.foraging.setups` (the set-ups, as data),
:mod:`~hitab.experiments.foraging.runs` (tasks, executor, run store),
:mod:`~hitab.experiments.foraging.analysis` (statistics), :mod:`~hitab.experiments.foraging.report`
(reports) and :mod:`~hitab.experiments.foraging.diagnostics` (what explains the results);
:func:`run_setup` is the command.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.errors import HitabError
from hitab.experiments.foraging.analysis import Arm, Test, summarise
from hitab.experiments.foraging.report import write_report, write_setup
from hitab.experiments.foraging.runs import (
    RunResult,
    RunTask,
    default_workers,
    execute,
    execute_stored,
    make_tasks,
    map_runs,
    run_task,
    task_key,
)
from hitab.experiments.foraging.setups import DEFAULT_RUNS, DEFAULT_STEPS, SETUPS, Setup, Treatment
from hitab.experiments.runstore import RunStore


def run_setup(
    setup: str,
    *,
    runs: int = DEFAULT_RUNS,
    steps: int = DEFAULT_STEPS,
    workers: int = 0,
    dask: str | None = None,
    out_dir: Path = Path("hitab-results/foraging"),
    seed: int = 0,
    train_seed: int = 0,
    behaviors: Path | None = None,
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
        setup: ``exp1``, ``exp2`` or ``exp3``.
        runs: runs per treatment.
        steps: timesteps per run.
        workers: worker processes (0: one per core); ignored with ``dask``.
        dask: scheduler address of an existing Dask cluster.
        out_dir: report folder (``foraging.md`` and ``foraging/``).
        seed: the first world seed.
        train_seed: seed of the scripted teachers' training.
        behaviors: trained behaviors saved by an earlier run (skips training).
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

    if setup not in SETUPS:
        raise HitabError(f"unknown setup {setup!r}, expected one of: {', '.join(SETUPS)}")
    con = console if console is not None else Console(stderr=True)
    name, out = setup, out_dir
    the_setup = SETUPS[name]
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
    if behaviors is not None:
        trained = ForagingBehaviors.from_dict(json.loads(behaviors.read_text()))
    else:
        t0 = time.perf_counter()
        con.print(f"training the behaviors (seed {train_seed}) ...", markup=False)
        trained = train_behaviors(train_seed)
        con.print(f"trained in {time.perf_counter() - t0:.0f} s", markup=False)
        (folder / "behaviors.json").write_text(json.dumps(trained.to_dict()) + "\n")
    tasks = make_tasks(
        the_setup, runs=runs, steps=steps, seed=seed, sample_every=sample_every, behaviors=trained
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
    finished = [0]

    with Progress(*columns, console=con) as bar:
        job = bar.add_task(f"{name}: {len(tasks)} runs on {where}", total=len(tasks))

        def done(r: RunResult) -> None:
            bar.advance(job)
            finished[0] += 1
            if not con.is_terminal:  # a log line per run where no bar can be drawn
                con.print(
                    f"{name}: run {finished[0]} of {len(tasks)} done ({r.treatment}, seed "
                    f"{r.seed}: {r.final} boxes, {r.seconds:.1f} s)",
                    markup=False,
                )

        results, loaded = execute_stored(
            tasks, run_store, resume=resume, workers=n_workers, dask=dask, on_result=done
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
    written = write_setup(
        the_setup, results, out, behaviors=trained, workers=where, seconds=seconds, loaded=loaded
    )
    report = write_report(out)
    for path in [
        *written,
        run_store.path,
        *([folder / "behaviors.json"] if behaviors is None else []),
    ]:
        con.print(f"wrote {path}", markup=False)
    return report


__all__ = [
    "DEFAULT_RUNS",
    "DEFAULT_STEPS",
    "SETUPS",
    "Arm",
    "RunResult",
    "RunTask",
    "Setup",
    "Test",
    "Treatment",
    "default_workers",
    "execute",
    "execute_stored",
    "make_tasks",
    "map_runs",
    "run_setup",
    "run_task",
    "summarise",
    "task_key",
    "write_report",
    "write_setup",
]
