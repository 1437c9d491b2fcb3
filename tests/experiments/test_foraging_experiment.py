"""Box-foraging experiments: trained teachers collect boxes, setups run, executors agree."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy
from hitab.domains.foraging.training import sample_counts_table
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.experiments.foraging import (
    SETUPS,
    execute,
    make_tasks,
    summarise,
    write_report,
    write_setup,
)


def test_training_records_examples_and_round_trips(trained: ForagingBehaviors) -> None:
    rows = sample_counts_table(trained)
    assert [r[0] for r in rows] == [
        "wander",
        "goto",
        "return-with-box",
        "join",
        "forage",
        "control-forage-1",
        "control-forage-2",
    ]
    for name, provided, total in rows:
        assert 0 < provided <= total, name
    again = ForagingBehaviors.from_dict(json.loads(json.dumps(trained.to_dict())))
    assert again == trained


def test_trained_agents_collect_boxes(trained: ForagingBehaviors) -> None:
    """Agents trained by the scripted teachers forage on their own."""
    w = Foraging(6, 11, size=(60.0, 60.0), boxes=(1, 1, 1, 1))
    build_hierarchy(w, trained).run(2500)
    assert w.collected >= 3


def test_trained_controllers_collect_heavy_boxes(trained: ForagingBehaviors) -> None:
    """A trained level-1 controller gets its five agents to deliver boxes needing five."""
    w = Foraging(5, 12, size=(60.0, 60.0), boxes=(5, 5))
    build_hierarchy(w, trained, (5,)).run(4000)
    assert w.collected >= 1


def test_trained_two_levels_collect_a_box_for_25(trained: ForagingBehaviors) -> None:
    """A trained level-2 controller brings its 25 agents to a box no group of five can move."""
    w = Foraging(25, 13, size=(70.0, 70.0), boxes=(25,))
    h = build_hierarchy(w, trained, (5, 5))
    for _ in range(8000):
        h.step()
        if w.collected:
            break
    assert w.collected_by_need[25] >= 1


@pytest.mark.parametrize("name", sorted(SETUPS))
def test_setup_smoke(name: str, trained: ForagingBehaviors, tmp_path: Path) -> None:
    """Each setup runs every treatment (seeded, short) and writes its report."""
    setup = SETUPS[name]
    tasks = make_tasks(setup, runs=2, steps=60, seed=5, sample_every=20, behaviors=trained)
    assert len(tasks) == 2 * len(setup.treatments)
    results = execute(tasks)
    again = execute(tasks[:1])
    assert again[0].collected == results[0].collected  # the same seed, the same run
    assert all(r.times == [0, 20, 40, 60] for r in results)
    arms, tests = summarise(setup, results)
    assert [a.name for a in arms] == [t.name for t in setup.treatments]
    assert len(tests) == len(setup.comparisons)
    files = write_setup(setup, results, tmp_path, behaviors=trained, workers="test", seconds=1.0)
    assert all(f.exists() for f in files)
    report = write_report(tmp_path).read_text()
    assert f"## {name}" in report
    assert "2 runs of 60 steps" in report
    assert "| control-forage-1 |" in report
    claims = [line for line in report.splitlines() if line.startswith(f"| {name} | ")]
    assert len(claims) == len(setup.comparisons)
    assert all(line.endswith("| not run |") for line in claims)  # no ablation in tmp_path
    assert "Fewer runs or steps than the dissertation's" in report


def test_claims_section_reads_the_ablation(tmp_path: Path) -> None:
    """Each claim's row: the verdict of the full run, and the ablation's verdicts by reading."""
    import json

    from hitab.experiments.foraging.report import _claims_section

    test = {"a": "two levels", "b": "one level", "diff": -5.0, "p_bonferroni": 0.001,
            "significant": True}  # fmt: skip
    summary = {"setup": "exp2", "runs": 100, "steps": 100_000, "tests": [test]}
    rows = [
        {"setup": "exp2", "variant": v, "tests": [{"verdict": verdict}]}
        for v, verdict in (("default", "opposite"), ("join", "opposite"), ("x", "agrees"))
    ]
    ablation = tmp_path / "ablation.json"
    ablation.write_text(json.dumps({"rows": rows}))
    text = "\n".join(_claims_section([summary], ablation))
    assert (
        "| -5.0, p = 0.001 (100 x 100,000) | opposite | opposite: default, join; agrees: x |"
        in (text)
    )
    ablation.write_text("{damaged")
    text = "\n".join(_claims_section([summary], ablation))
    assert "| opposite | not run |" in text
    assert "could not be read: JSONDecodeError" in text


def test_statistics_on_known_numbers() -> None:
    """Means, intervals and Bonferroni-corrected tests on runs with known outcomes."""
    from hitab.experiments.foraging import RunResult

    setup = SETUPS["exp2"]
    results = [
        RunResult("exp2", t.name, r, r, 10, [0, 10], [0, base + r], {}, 0.0)
        for t, base in zip(setup.treatments, (0, 10), strict=True)
        for r in range(5)
    ]
    arms, tests = summarise(setup, results)
    assert arms[0].final_mean == 2.0
    assert arms[1].final_mean == 12.0
    from scipy import stats

    hw = stats.t.ppf(0.975, 4) * np.std([0, 1, 2, 3, 4], ddof=1) / np.sqrt(5)
    assert arms[0].final_half_width == pytest.approx(hw)
    (test,) = tests
    assert test.diff == 10.0
    assert test.significant
    assert test.p_bonferroni == pytest.approx(test.p)  # one comparison in exp2


def test_bad_requests_are_clear_errors() -> None:
    with pytest.raises(HitabError, match="needs the trained behaviors"):
        make_tasks(SETUPS["exp2"], runs=1, steps=10)
    with pytest.raises(HitabError, match="must be positive"):
        make_tasks(SETUPS["exp1"], runs=0, steps=10)
    with pytest.raises(HitabError, match="no treatment"):
        SETUPS["exp1"].treatment("nobody")


def test_dask_cluster_gives_the_process_pool_results(trained: ForagingBehaviors) -> None:
    """The same seeds give the same runs on a local Dask cluster and on worker processes."""
    distributed = pytest.importorskip("dask.distributed")
    tasks = make_tasks(SETUPS["exp1"], runs=2, steps=80, seed=3, behaviors=trained)
    pool = execute(tasks, workers=2)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        done: list[str] = []
        on_dask = execute(
            tasks, dask=cluster.scheduler_address, on_result=lambda r: done.append(r.treatment)
        )
    assert len(done) == len(tasks)
    assert [(r.treatment, r.run, r.collected) for r in on_dask] == [
        (r.treatment, r.run, r.collected) for r in pool
    ]
    assert [r.by_need for r in on_dask] == [r.by_need for r in pool]


def test_cli_command_writes_the_report(trained: ForagingBehaviors, tmp_path: Path) -> None:
    """`hitab experiment foraging` with saved behaviors: runs, CSV, figure and report."""
    from typer.testing import CliRunner

    from hitab.cli import app

    saved = tmp_path / "behaviors.json"
    saved.write_text(json.dumps(trained.to_dict()))
    args = ["experiment", "foraging", "--setup", "exp2", "--runs", "2", "--steps", "40"]
    args += ["--workers", "1", "--out", str(tmp_path), "--behaviors", str(saved)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "foraging" / "exp2-runs.csv").read_text().count("\n") == 5
    assert (tmp_path / "foraging" / "exp2.png").stat().st_size > 1000
    assert "2 runs of 40 steps" in (tmp_path / "foraging.md").read_text()
    store = tmp_path / "foraging" / "exp2-runs.jsonl"
    assert len(store.read_text().splitlines()) == 4  # every finished run, kept as it came
    again = CliRunner().invoke(app, args)  # the same command again: resumes, runs nothing
    assert again.exit_code == 0, again.output
    assert "4 of 4 runs loaded" in again.output
    assert (
        "4 of the 4 runs were loaded from the run store" in (tmp_path / "foraging.md").read_text()
    )
    assert len(store.read_text().splitlines()) == 4
    fresh = CliRunner().invoke(app, [*args, "--no-resume"])
    assert fresh.exit_code == 0
    assert "loaded" not in fresh.output
    assert len(store.read_text().splitlines()) == 8
    bad = CliRunner().invoke(app, ["experiment", "foraging", "--setup", "exp9", "--runs", "1"])
    assert bad.exit_code != 0


def test_design_and_field_options_reach_the_runs(
    trained: ForagingBehaviors, tmp_path: Path
) -> None:
    """A variant field and another design are stored under their own keys and named in the
    report; the report opens with how the design is read."""
    from hitab.domains.foraging.design import Design
    from hitab.experiments.foraging import task_key

    setup = SETUPS["exp3"]
    assert setup.size == (255.0, 225.0)  # the text's field
    assert setup.on_field("exp3-square").size == (225.0, 225.0)
    with pytest.raises(HitabError, match="no field 'exp1-mixed'"):
        setup.on_field("exp1-mixed")
    mixed = SETUPS["exp1"].on_field("exp1-mixed")
    assert mixed.boxes == SETUPS["exp2"].boxes
    join = Design("join", "lacking")
    hand = [t for t in mixed.treatments if t.behaviors == "hand-coded"]
    only_hand = mixed.__class__(**{**mixed.__dict__, "treatments": tuple(hand)})
    keys = {task_key(t) for t in make_tasks(only_hand, runs=1, steps=30, design=join)}
    assert keys.isdisjoint(task_key(t) for t in make_tasks(only_hand, runs=1, steps=30))
    tasks = make_tasks(
        mixed, runs=1, steps=30, sample_every=10, behaviors=trained, design=trained.design
    )
    assert {t.field_name for t in tasks} == {"exp1-mixed"}
    results = execute(tasks)
    write_setup(
        mixed,
        results,
        tmp_path,
        behaviors=trained,
        workers="test",
        seconds=1.0,
        design=trained.design,
    )
    report = write_report(tmp_path).read_text()
    assert "## How the design is read" in report
    assert "`exp1-mixed`, 200 x 200" in report
    assert f"design `{trained.design.label}`" in report


def test_behaviors_of_another_design_are_refused(trained: ForagingBehaviors) -> None:
    from hitab.domains.foraging.design import Design

    other = Design("join") if trained.design != Design("join") else Design("goto")
    with pytest.raises(HitabError, match="made for design"):
        make_tasks(SETUPS["exp1"], runs=1, steps=10, behaviors=trained, design=other)


def test_cli_design_option_errors_name_the_choice(tmp_path: Path) -> None:
    """A bad --design is one error line naming the choices, before any training or run."""
    import subprocess
    import sys

    args = ["experiment", "foraging", "--setup", "exp1", "--runs", "1", "--steps", "10"]
    args += ["--out", str(tmp_path), "--design", "gather=walk"]
    r = subprocess.run(
        [sys.executable, "-m", "hitab.cli", *args], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 1
    assert r.stderr.startswith("error: foraging design: gather must be one of goto, join")
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "foraging").exists()


def test_two_readings_side_by_side(trained: ForagingBehaviors, tmp_path: Path) -> None:
    """A setup run under the default reading and under other world rules: each has its own
    files, named by the reading, and the report's claims table has a column pair for each."""
    from hitab.domains.foraging.rules import Rules
    from hitab.experiments.foraging.report import stem

    setup = SETUPS["exp2"]
    leave = Rules(leave=3)
    assert stem(setup, trained.design, Rules()) == "exp2"
    assert stem(setup, trained.design, leave) == "exp2.leave-3"
    for rules in (Rules(), leave):
        tasks = make_tasks(setup, runs=2, steps=40, sample_every=20, behaviors=trained, rules=rules)
        assert {r.rules for r in execute(tasks)} == {rules.changes}
        write_setup(
            setup,
            execute(tasks),
            tmp_path,
            behaviors=trained,
            workers="t",
            seconds=1.0,
            rules=rules,
        )
    assert (tmp_path / "foraging" / "exp2.leave-3-runs.csv").exists()
    assert json.loads((tmp_path / "foraging" / "exp2.leave-3.json").read_text())["rules"] == {
        "leave": "3"
    }
    report = write_report(tmp_path).read_text()
    assert "| here, default | verdict | here, leave=3 | verdict |" in report
    (claim,) = [line for line in report.splitlines() if line.startswith("| exp2 | ")]
    assert claim.count("(2 x 40)") == 2
    assert "## exp2 under `leave=3`:" in report
    assert "world rules `radius=0.6sqrt,leave=3,pull=mean`" in report
    assert "![exp2.leave-3](foraging/exp2.leave-3.png)" in report
    assert "need-weighted (Σ need × boxes)" in report


def test_the_folder_s_trained_behaviors_are_reused(
    trained: ForagingBehaviors, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`run_setup` trains once per design and training seed and keeps the behaviors in the
    folder; the next call (a resumed run, another setup) reuses them."""
    import io

    from rich.console import Console

    from hitab.domains.foraging import training
    from hitab.experiments.foraging import run_setup
    from hitab.experiments.foraging.trained import read_behaviors

    calls: list[int] = []

    def train(seed: int, design: object = None) -> ForagingBehaviors:
        calls.append(seed)
        return trained

    monkeypatch.setattr(training, "train_behaviors", train)
    log = io.StringIO()
    con = Console(file=log, width=200)
    kwargs = {"runs": 1, "steps": 20, "workers": 1, "out_dir": tmp_path, "console": con}
    run_setup("exp2", **kwargs)  # type: ignore[arg-type]
    assert calls == [0]
    saved = tmp_path / "foraging" / "behaviors.json"
    assert read_behaviors(saved)[1] == 0  # the training seed is kept beside the behaviors
    run_setup("exp1", **kwargs)  # type: ignore[arg-type]
    assert calls == [0]
    assert "reusing the trained behaviors" in log.getvalue()
    run_setup("exp1", **kwargs, train_seed=2)  # type: ignore[arg-type]
    assert calls == [0, 2]
    assert "train seed 0: training again" in log.getvalue()
    run_setup("exp1", **kwargs, train_seed=2, retrain=True)  # type: ignore[arg-type]
    assert calls == [0, 2, 2]
