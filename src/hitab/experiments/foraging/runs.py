"""Running the foraging experiments: tasks, the executor, the run store.

A run is a pure function of its task (:func:`run_task`), so the same seeds give the same results
whether the runs go to worker processes or to a Dask cluster (:func:`execute`); every finished
run is appended to a run store and reused when an interrupted experiment resumes
(:func:`execute_stored`).
"""

from __future__ import annotations

import functools
import itertools
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from typing import Any, TypeVar

from hitab.domains.foraging.design import Design
from hitab.domains.foraging.rules import Rules
from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy, hand_coded_behaviors
from hitab.errors import HitabError
from hitab.experiments.foraging.setups import SETUPS, Setup, Treatment
from hitab.experiments.runstore import RunStore, digest, run_key, typed
from hitab.teams.hierarchy import parse_structure

T = TypeVar("T")
R = TypeVar("R")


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
        field_name: the field's name in :data:`~hitab.domains.foraging.fields.FIELDS` (empty: the
            setup's own).
        design: the controllers' design as :meth:`Design.to_dict` (empty: the default).
        rules: the world's open rules as :meth:`Rules.to_dict` (empty: the default).
    """

    setup: str
    treatment: str
    run: int
    seed: int
    steps: int
    sample_every: int
    behaviors: dict[str, Any] | None = field(default=None, hash=False, compare=False)
    field_name: str = ""
    design: dict[str, str] = field(default_factory=dict, hash=False)
    rules: dict[str, str] = field(default_factory=dict, hash=False)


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
        field_name: the field it ran on (:attr:`RunTask.field_name`).
        design: the controllers' design, as :attr:`Design.label`.
        rules: the world rules that differ from the default, as :attr:`Rules.changes`.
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
    field_name: str = ""
    design: str = ""
    rules: str = ""

    @property
    def final(self) -> int:
        """Boxes collected by the last step."""
        return self.collected[-1]


_BEHAVIORS: dict[str, ForagingBehaviors] = {}


def _behaviors(task: RunTask, treatment: Treatment) -> ForagingBehaviors:
    if treatment.behaviors == "hand-coded":
        design = Design.from_dict(task.design)
        key = f"hand-coded {design.label}"
        if key not in _BEHAVIORS:
            _BEHAVIORS[key] = hand_coded_behaviors(design)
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
    if behaviors.design != Design.from_dict(task.design):
        raise HitabError(
            f"task {task.treatment!r} run {task.run}: its behaviors were made for design "
            f"{behaviors.design.label}, the task asks for {Design.from_dict(task.design).label}"
        )
    rules = Rules.from_dict(task.rules)
    world = setup.on_field(task.field_name or None).field.world(task.seed, rules=rules)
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
        task.field_name,
        Design.from_dict(task.design).label,
        rules.changes,
    )


def make_tasks(
    setup: Setup,
    *,
    runs: int,
    steps: int,
    seed: int = 0,
    sample_every: int | None = None,
    behaviors: ForagingBehaviors | None = None,
    design: Design | None = None,
    rules: Rules | None = None,
) -> list[RunTask]:
    """The runs of every treatment of ``setup``: run ``r`` uses world seed ``seed + r``.

    Args:
        setup: the experiment.
        runs: runs per treatment.
        steps: timesteps per run.
        seed: the first world seed.
        sample_every: sampling period of the curves (default: 100 samples per run).
        behaviors: the trained behaviors (needed when a treatment uses them; made for
            ``design``).
        design: the controllers' design (default: the text's reading, :class:`Design`).
        rules: the world's open rules (default: :class:`Rules`'s defaults).

    ``setup`` may be on a variant field (:meth:`Setup.on_field`).
    """
    if runs < 1 or steps < 1:
        raise HitabError(f"runs and steps must be positive, got runs={runs}, steps={steps}")
    every = sample_every or max(1, steps // 100)
    needs = any(t.behaviors == "trained" for t in setup.treatments)
    if needs and behaviors is None:
        raise HitabError(f"setup {setup.name} needs the trained behaviors")
    d = design or Design()
    if needs and behaviors is not None and behaviors.design != d:
        raise HitabError(
            f"the trained behaviors were made for design {behaviors.design.label}, not {d.label}"
        )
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
            setup.field_name,
            d.to_dict(),
            (rules or Rules()).to_dict(),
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


def task_key(task: RunTask, code: str | None = None) -> str:
    """The run store key of a task: its setup, treatment, seed, steps, behaviors and the code
    (this process's, or the digest ``code`` of another version)."""
    setup = SETUPS[task.setup].on_field(task.field_name or None)
    treatment = setup.treatment(task.treatment)
    rules = Rules.from_dict(task.rules).changes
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
            # Runs stored before the design options existed have no design in their key and
            # were made with another design: they are never reused.
            "design": Design.from_dict(task.design).label,
            # The world's open rules, when they are not the default (so that the keys of runs
            # stored before the rules were options still name them).
            **({"rules": rules} if rules else {}),
        },
        code,
    )


def stored_run(stored: Mapping[str, Any], task: RunTask) -> RunResult:
    """A stored result of ``task``, refused (:class:`HitabError`) unless it is one: the types,
    the task's own fields and sample times, and a curve of boxes that never goes down."""
    se = task.sample_every
    times = [0, *range(se, task.steps + 1, se)] + ([task.steps] if task.steps % se else [])
    fields = ("setup", "treatment", "run", "seed", "steps", "field_name")
    expect = {f: getattr(task, f) for f in fields}
    expect["design"] = Design.from_dict(task.design).label
    expect["rules"] = Rules.from_dict(task.rules).changes
    # A result stored before the rules were options has none: it ran under the default rules.
    r = typed(RunResult, {"rules": "", **stored}, {**expect, "times": times})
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
    code: str | None = None,
) -> tuple[list[RunResult], int]:
    """:func:`execute` with a run store: finished runs are kept, and reused when resuming.

    Each new run is appended to ``store`` as soon as its result comes back, so a run that
    finished is never lost; with ``resume``, runs already in the store (same settings, same
    code) are loaded instead of run again.

    Args:
        code: the :func:`~hitab.experiments.runstore.code_digest` of another version of the
            code: load the runs it stored and run nothing (every task must be in the store).

    Returns:
        the results in task order, and how many of them came from the store.
    """
    if code is not None and (len(code) != 64 or any(c not in "0123456789abcdef" for c in code)):
        raise HitabError(f"a code digest is 64 hexadecimal digits, got {code!r}")
    keys = [task_key(t, code) for t in tasks]
    loaded: dict[int, RunResult] = {}
    for i, (key, task) in enumerate(zip(keys, tasks, strict=True)):
        # A result that does not check (another version of RunResult, a damaged or edited
        # file) is refused and runs again.
        run = store.load(key, functools.partial(stored_run, task=task)) if resume else None
        if run is not None:
            loaded[i] = run
    todo = [i for i in range(len(tasks)) if i not in loaded]
    if code is not None and todo:
        first = tasks[todo[0]]
        raise HitabError(
            f"{len(todo)} of {len(tasks)} runs are not in {store.path} for code {code[:12]}, "
            f"e.g. {first.setup}, {first.treatment!r}, run {first.run}, "
            f"design {Design.from_dict(first.design).label}, rules "
            f"{Rules.from_dict(first.rules).label}: a report of stored runs needs all"
        )

    # A result names its task by these (results come back in any order).
    key_of = {
        (
            t.setup,
            t.treatment,
            t.run,
            t.field_name,
            Design.from_dict(t.design).label,
            Rules.from_dict(t.rules).changes,
        ): keys[i]
        for i in todo
        for t in (tasks[i],)
    }
    if len(key_of) != len(todo):
        raise HitabError(
            "two tasks are the same run (setup, treatment, run, field, design and rules)"
        )

    def done(r: RunResult) -> None:
        store.put(key_of[(r.setup, r.treatment, r.run, r.field_name, r.design, r.rules)], asdict(r))
        if on_result is not None:
            on_result(r)

    fresh = execute([tasks[i] for i in todo], workers=workers, dask=dask, on_result=done)
    results = {**loaded, **dict(zip(todo, fresh, strict=True))}
    return [results[i] for i in range(len(tasks))], len(loaded)


def default_workers() -> int:
    """Worker processes by default: the machine's cores."""
    return max(1, os.cpu_count() or 1)


__all__ = [
    "RunResult",
    "RunTask",
    "default_workers",
    "execute",
    "execute_stored",
    "make_tasks",
    "map_runs",
    "run_task",
    "task_key",
]
