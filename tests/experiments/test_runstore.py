"""Run stores: finished runs survive a crash, and a rerun resumes instead of starting over."""

from __future__ import annotations

import dataclasses
import io
import json
from pathlib import Path
from typing import Any

import pytest
from rich.console import Console

from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.errors import HitabError
from hitab.experiments import foraging
from hitab.experiments.foraging import (
    SETUPS,
    RunTask,
    execute,
    execute_stored,
    make_tasks,
    run_setup,
    runs,
)
from hitab.experiments.runstore import RunStore, code_digest, digest, run_key


def test_store_round_trips_and_survives_a_torn_line(tmp_path: Path) -> None:
    path = tmp_path / "deep" / "runs.jsonl"
    store = RunStore(path)
    assert len(store) == 0
    assert not path.exists()
    store.put("a", {"x": 1})
    store.put("b", {"x": [2, 3]})
    # A crash in the middle of a write leaves a torn last line.
    with path.open("ab") as fh:
        fh.write(b'{"key": "c", "resu')
    again = RunStore(path)
    assert again.get("a") == {"x": 1}
    assert again.get("b") == {"x": [2, 3]}
    assert "c" not in again
    assert again.skipped == 1
    again.put("d", {"x": 4})  # starts on a fresh line: nothing else is damaged
    last = RunStore(path)
    assert sorted(k for k in ("a", "b", "c", "d") if k in last) == ["a", "b", "d"]
    assert last.skipped == 1
    lines = path.read_text().splitlines()
    assert json.loads(lines[-1]) == {"key": "d", "result": {"x": 4}}


def test_store_skips_lines_of_the_wrong_shape(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    path.write_bytes(
        b'[1, 2]\n{"key": 3, "result": {}}\n\n\xff\xfe\n{"key": "k", "result": {"x": 1}}\n'
    )
    store = RunStore(path)
    assert store.skipped == 3
    assert store.get("k") == {"x": 1}


def test_a_folder_is_not_a_store(tmp_path: Path) -> None:
    with pytest.raises(HitabError, match="is not a file"):
        RunStore(tmp_path)


def test_keys_depend_on_every_field_and_on_the_code() -> None:
    base = {"seed": 1, "steps": 10}
    assert run_key(base) == run_key(dict(base))
    assert run_key(base) != run_key({"seed": 2, "steps": 10})
    assert run_key(base) != run_key({**base, "extra": None})
    assert len(code_digest()) == 64
    assert digest({"a": 1, "b": 2}) == digest({"b": 2, "a": 1})


def _timeless(results: list[foraging.RunResult]) -> list[foraging.RunResult]:
    return [dataclasses.replace(r, seconds=0.0) for r in results]


def _tasks(trained: ForagingBehaviors, **kw: int) -> list[RunTask]:
    args = {"runs": 2, "steps": 40, "seed": 3, "sample_every": 20, **kw}
    return make_tasks(SETUPS["exp1"], behaviors=trained, **args)


def test_rerun_loads_every_stored_run(trained: ForagingBehaviors, tmp_path: Path) -> None:
    store = RunStore(tmp_path / "runs.jsonl")
    tasks = _tasks(trained)
    first, loaded = execute_stored(tasks, store)
    assert loaded == 0
    assert len(store) == len(tasks)
    second, loaded = execute_stored(tasks, RunStore(store.path))
    assert loaded == len(tasks)
    assert second == first  # loaded exactly as stored, wall times included
    assert _timeless(second) == _timeless(execute(tasks))
    # Other settings are other runs; resume=False runs everything again.
    _, loaded = execute_stored(_tasks(trained, steps=60), RunStore(store.path))
    assert loaded == 0
    _, loaded = execute_stored(tasks, RunStore(store.path), resume=False)
    assert loaded == 0


def test_interrupted_experiment_resumes(
    trained: ForagingBehaviors, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The runs finished before a crash are kept; the rerun runs only the others."""
    tasks = _tasks(trained)
    real = runs.run_task
    calls: list[RunTask] = []

    def crashing(task: RunTask) -> foraging.RunResult:
        if len(calls) == 3:
            raise KeyboardInterrupt  # the process dies
        calls.append(task)
        return real(task)

    monkeypatch.setattr(runs, "run_task", crashing)
    store = RunStore(tmp_path / "runs.jsonl")
    with pytest.raises(KeyboardInterrupt):
        execute_stored(tasks, store)
    assert len(RunStore(store.path)) == 3
    monkeypatch.setattr(runs, "run_task", real)
    ran: list[foraging.RunResult] = []
    results, loaded = execute_stored(tasks, RunStore(store.path), on_result=ran.append)
    assert loaded == 3
    assert len(ran) == len(tasks) - 3
    assert _timeless(results) == _timeless(execute(tasks))


def _damage(results: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Stored results (by key) damaged in each way an audit of the store found, one way per run."""
    keys = sorted(results)
    a = results[keys[0]]
    return {
        keys[0]: {**a, "collected": [float("nan")] * len(a["collected"])},
        keys[1]: a,  # another run's result under this run's key
        keys[2]: {**results[keys[2]], "seed": str(results[keys[2]]["seed"])},
        keys[3]: {k: v for k, v in results[keys[3]].items() if k != "by_need"},
        keys[4]: {**results[keys[4]], "collected": [0, 2, 1]},
        keys[5]: {**results[keys[5]], "seconds": True},
        keys[6]: {**results[keys[6]], "times": [0, 1]},
    }


def test_damaged_runs_are_refused_and_run_again(trained: ForagingBehaviors, tmp_path: Path) -> None:
    """``RunResult(**stored)`` took anything: NaN curves and swapped runs reached the report,
    wrong types made every resume fail with a traceback."""
    tasks = _tasks(trained, runs=4)
    path = tmp_path / "runs.jsonl"
    fresh, _ = execute_stored(tasks, RunStore(path))
    stored = {
        json.loads(line)["key"]: json.loads(line)["result"]
        for line in path.read_text().splitlines()
    }
    damaged = _damage(stored)
    path.write_text(
        "".join(
            json.dumps({"key": k, "result": damaged.get(k, r)}) + "\n" for k, r in stored.items()
        )
    )
    store = RunStore(path)
    results, loaded = execute_stored(tasks, store)
    assert loaded == len(tasks) - len(damaged)
    assert _timeless(results) == _timeless(fresh)
    assert store.refused == len(damaged)
    reasons = "\n".join(store.refusals)
    for why in (
        "collected[0] is float nan, expected int",
        "seed is str",
        "'by_need'] are missing",
        "collected is not a count by each sample time",
        "seconds is bool True, expected a number",
        "times is [0, 1], expected [0, 20, 40]",
    ):
        assert why in reasons, reasons
    assert reasons.count("(another run's result?)") == 2  # the times, and the swapped run


def test_the_experiment_says_how_many_runs_it_refused(
    trained: ForagingBehaviors, tmp_path: Path
) -> None:
    behaviors = tmp_path / "behaviors.json"
    behaviors.write_text(json.dumps(trained.to_dict()))
    store = tmp_path / "runs.jsonl"
    args = {"runs": 1, "steps": 40, "workers": 1, "out_dir": tmp_path, "sample_every": 20}
    run_setup("exp1", behaviors=behaviors, store=store, **args)
    line = json.loads(store.read_text().splitlines()[0])
    line["result"]["collected"] = [float("nan")] * len(line["result"]["collected"])
    store.write_text(json.dumps(line) + "\n" + "\n".join(store.read_text().splitlines()[1:]))
    out = io.StringIO()
    report = run_setup(
        "exp1", behaviors=behaviors, store=store, console=Console(file=out, width=300), **args
    )
    assert "refused 1 stored run(s) that did not check, and ran them again" in out.getvalue()
    text = report.read_text() + (tmp_path / "foraging" / "exp1.json").read_text()
    assert "nan" not in text.lower()
