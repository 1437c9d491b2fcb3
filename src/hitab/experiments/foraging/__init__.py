"""The box-foraging experiments of dissertation section 7.4 (Figures 7.7 to 7.9).

Three setups, each a set of treatments run for the same seeds:

- ``exp1``: 50 independent agents against ten level-1 controllers of five agents, each with the
  trained and the hand-coded behaviors, in a 200 x 200 field. The dissertation does not give this
  experiment's boxes; this reproduction uses ten boxes that each need five agents (the second
  experiment's ten boxes, all of the small kind).
- ``exp2``: one level (ten controllers of five) against two levels (two level-2 controllers of
  five level-1 controllers of five), eight boxes needing five agents and two needing 25.
- ``exp3``: 625 independent agents against a four-level hierarchy (``5x5x5x5``: 625 agents, 156
  controllers) in a 255 x 225 field with 25 size-5, five size-25 and one size-125 box.

The controllers' design (:mod:`hitab.domains.foraging.design`), the world's open rules
(:mod:`hitab.domains.foraging.rules`) and a variant field of a setup are options of
:func:`run_setup`; :mod:`~hitab.experiments.foraging.reading` lists every point where the code
reads the text, for the report.

Run ``r`` of every treatment uses world seed ``seed + r``, so treatments start from the same
placements. A run is a pure function of its task (:func:`run_task`), so the same seeds give the
same results whether the runs go to worker processes or to a Dask cluster (:func:`execute`).
Reports (:func:`write_setup`, :func:`write_report`): mean boxes collected over time with 95 %
confidence bands (PNG), per-run CSV, and a markdown report with Bonferroni-corrected two-tailed
Welch t-tests at the final step beside the dissertation's conclusions.

The package, by job: :mod:`~hitab.experiments.foraging.setups` (the set-ups, as data),
:mod:`~hitab.experiments.foraging.runs` (tasks, executor, run store),
:mod:`~hitab.experiments.foraging.analysis` (statistics), :mod:`~hitab.experiments.foraging.report`
(reports), :mod:`~hitab.experiments.foraging.trained` (trained behaviors, kept and reused),
:mod:`~hitab.experiments.foraging.ablation` (every reading, every claim) and
:mod:`~hitab.experiments.foraging.diagnostics` (what explains the results); :func:`run_setup`
is the command.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from hitab.domains.foraging.design import Design
from hitab.domains.foraging.rules import Rules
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
from hitab.experiments.foraging.trained import read_behaviors, trained_behaviors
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
    design: Design | None = None,
    field: str | None = None,
    rules: Rules | None = None,
    retrain: bool = False,
) -> Path:
    """Train (or load) the behaviors, run one setup with a progress bar, write the reports.

    Every finished run is appended to a run store (:mod:`hitab.experiments.runstore`) as it
    comes back; run again with the same settings and code, the setup loads the runs already
    there and runs only the rest, so an interrupted experiment resumes where it stopped. The
    trained behaviors are kept in the results folder too and reused by the next call with the
    same design and training seed (:func:`~hitab.experiments.foraging.trained.trained_behaviors`).

    Args:
        setup: ``exp1``, ``exp2`` or ``exp3``.
        runs: runs per treatment.
        steps: timesteps per run.
        workers: worker processes (0: one per core); ignored with ``dask``.
        dask: scheduler address of an existing Dask cluster.
        out_dir: report folder (``foraging.md`` and ``foraging/``).
        seed: the first world seed.
        train_seed: seed of the scripted teachers' training.
        behaviors: trained behaviors saved by an earlier run (skips training; without it, the
            folder's behaviors of the design and training seed, if it holds them).
        sample_every: sampling period of the curves.
        store: the run store (default ``out/foraging/<name>-runs.jsonl``).
        resume: reuse the runs already in the store (False: run everything again, still
            appending to the store).
        console: a rich console for progress and messages (default: a new one).
        design: the controllers' design (default: the text's reading; see
            :mod:`hitab.domains.foraging.design`).
        field: a variant field of the setup (``exp1-mixed``, ``exp3-square``; default its own).
        rules: the world's open rules (default: :class:`Rules`'s defaults).
        retrain: train the behaviors even if the folder holds them.

    Returns:
        the markdown report's path.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    if setup not in SETUPS:
        raise HitabError(f"unknown setup {setup!r}, expected one of: {', '.join(SETUPS)}")
    con = console if console is not None else Console(stderr=True)
    name, out = setup, out_dir
    the_design = design or Design()
    the_rules = rules or Rules()
    the_setup = SETUPS[name].on_field(field)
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
    trained_path = None
    if behaviors is not None:
        trained = read_behaviors(behaviors)[0]
        if trained.design != the_design:
            raise HitabError(
                f"{behaviors} holds behaviors made for design {trained.design.label}, not "
                f"{the_design.label}: pass --design {trained.design.label}, or leave out "
                "--behaviors to train for this design"
            )
    else:
        trained, path, fresh = trained_behaviors(
            folder,
            the_design,
            train_seed,
            retrain=retrain,
            log=lambda line: con.print(line, markup=False),
        )
        trained_path = path if fresh else None
    tasks = make_tasks(
        the_setup,
        runs=runs,
        steps=steps,
        seed=seed,
        sample_every=sample_every,
        behaviors=trained,
        design=the_design,
        rules=the_rules,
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
        the_setup,
        results,
        out,
        behaviors=trained,
        workers=where,
        seconds=seconds,
        loaded=loaded,
        design=the_design,
        rules=the_rules,
    )
    report = write_report(out)
    for path in [*written, run_store.path, *([trained_path] if trained_path else [])]:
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
