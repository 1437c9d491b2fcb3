"""The keepaway experiment on tiny settings: training, every cell, the report and its data, and
the two commands (``hitab experiment keepaway``, ``hitab train keepaway``)."""

from __future__ import annotations

import csv
import gzip
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hitab.cli import app
from hitab.experiments.keepaway import Behaviors, plan, train_all
from hitab.experiments.keepaway.design import (
    FULL,
    MAIN,
    PASS_SPEEDS,
    PUBLISHED_A,
    QUARTER,
    SPEEDS,
)
from hitab.training.library import Library
from hitab.training.storage import Database

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def behaviors_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Both decompositions, their controls and one more seed, trained once for the module."""
    path = tmp_path_factory.mktemp("keepaway") / "behaviors.json"
    path.write_text(json.dumps(train_all(seed=0, seeds=2).to_dict()))
    return path


def test_the_plan_covers_every_treatment_at_both_speeds(behaviors_file: Path) -> None:
    behaviors = Behaviors.from_dict(json.loads(behaviors_file.read_text()))
    cells = [c for c, _ in plan(behaviors, long=SPEEDS)]
    keys = [c.key for c in cells]
    assert len(keys) == len(set(keys))
    for group in ("main", "long"):
        got = {(c.treatment.key, c.speed) for c in cells if c.group == group}
        assert got == {(t.key, s) for t in MAIN for s in SPEEDS}
    assert {c.pass_end_speed for c in cells if c.group == "pass-speed"} == set(PASS_SPEEDS[1:])
    rounds = [c for c in cells if c.group == "rounds"]
    assert {c.treatment.key for c in rounds} == {"A-round0", "A-round1", "A-round2"} | {
        "B-round0",
        "B-round1",
    }
    assert {c.variant for c in cells if c.group == "seeds"} == {"seed 1"}


def test_the_command_writes_the_report_and_its_data(behaviors_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "results"
    args = ["experiment", "keepaway", "--episodes", "2", "--long", "3", "--long-quarter", "4"]
    args += ["--seeds", "2", "--workers", "1", "--behaviors", str(behaviors_file)]
    args += ["--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = (out / "keepaway.md").read_text()
    for heading in (
        "## Sample counts (beside Tables 6.1 and 6.2)",
        "## Possession and passes",
        "## Beside the dissertation",
        "## Welch tests",
        "## The long version",
        "## Bootstrapping, measured",
        "## Findings, and the measurements behind them",
        "## How much depends on the training seed",
    ):
        assert heading in report
    assert f"{PUBLISHED_A['seconds']} ± {PUBLISHED_A['half_width']} s" in report
    assert '"clearly superior"' in report
    assert "hitab experiment keepaway --episodes 2" in report
    summary = json.loads((out / "keepaway" / "summary.json").read_text())
    assert len(summary["tests"]) == 14
    cells = summary["cells"]
    long = {(c["taker_speed"], c["n"]) for c in cells if c["group"] == "long"}
    assert long == {(FULL, 3), (QUARTER, 4)}
    assert "3 episodes per treatment at full speed, 4 episodes per treatment at 1/4" in report
    assert {c["n"] for c in cells if c["group"] != "long"} == {2}
    assert summary["counts"]["A"]["keepaway-a"]["total"] > 0
    with gzip.open(out / "keepaway" / "episodes.csv.gz", "rt") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sum(c["n"] for c in cells)
    assert (out / "keepaway" / "episode-lengths.png").stat().st_size > 0
    again = Behaviors.from_dict(json.loads((out / "keepaway" / "behaviors.json").read_text()))
    assert again.to_dict() == json.loads(behaviors_file.read_text())


def test_bad_behaviors_file_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "behaviors.json"
    bad.write_text("{}")
    args = ["experiment", "keepaway", "--episodes", "2", "--behaviors", str(bad)]
    result = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "out")])
    assert result.exit_code != 0
    assert "not a keepaway behaviors file" in str(result.exception or result.output)


def test_train_keepaway_stores_the_decomposition_in_the_library(tmp_path: Path) -> None:
    db = tmp_path / "hitab.sqlite"
    args = ["train", "keepaway", "--db", str(db), "--decomposition", "A"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "keepaway-a v1:" in result.output
    with Database(db) as database:
        from hitab.domains.keepaway import Keepaway

        names = {e.name for e in Library(database, Keepaway).entries()}
    assert names == {"approach-ball", "goto-ball", "control-ball", "keepaway-a"}


def test_the_long_version_can_leave_out_the_slow_takers(
    behaviors_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "results"
    args = ["experiment", "keepaway", "--episodes", "2", "--long", "3", "--long-quarter", "0"]
    args += ["--seeds", "1", "--workers", "1", "--behaviors", str(behaviors_file)]
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = (out / "keepaway.md").read_text()
    long = report.split("## The long version")[1].split("## ")[0]
    assert "Not run with the takers at 1/4 speed" in long
    assert "1/4 speed: possession" not in long
    assert "full speed: possession" in long
    summary = json.loads((out / "keepaway" / "summary.json").read_text())
    assert {c["taker_speed"] for c in summary["cells"] if c["group"] == "long"} == {FULL}
    assert "--long-quarter 0" in summary["settings"]["command"]
