"""The keepaway experiment on tiny settings: training, every cell, the report and its data, and
the two commands (``hitab experiment keepaway``, ``hitab train keepaway``)."""

from __future__ import annotations

import csv
import gzip
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hitab.cli import app
from hitab.experiments.keepaway import Behaviors, plan, train_all
from hitab.experiments.keepaway.design import (
    CHUNK,
    FRAMEWORK_PASS_A,
    MAIN,
    PUBLISHED_A,
    SPEEDS,
    ZERO_PASS_B,
)
from hitab.experiments.keepaway.run import chunks_of
from hitab.experiments.runstore import code_digest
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
    cells = [c for c, _ in plan(behaviors)]
    keys = [c.key for c in cells]
    assert len(keys) == len(set(keys))
    main = {(c.treatment.key, c.variant, c.speed) for c in cells if c.group == "main"}
    want = {(t.key, "", s) for t in MAIN if t.kind == "baseline" for s in SPEEDS}
    want |= {(d, f"seed {k}", s) for d in ("A", "B") for k in (0, 1) for s in SPEEDS}
    assert main == want
    passes = {(c.treatment.key, c.settings) for c in cells if c.group == "pass"}
    assert ("A", FRAMEWORK_PASS_A) in passes
    assert ("B", ZERO_PASS_B) in passes
    for group in ("noise", "takers", "collisions", "rules", "one-touch", "freeze"):
        assert {c.speed for c in cells if c.group == group} == set(SPEEDS), group
    rounds = [c for c in cells if c.group == "rounds"]
    assert {c.treatment.key for c in rounds} == {"A-round0", "A-round1", "A-round2"} | {
        "B-round0",
        "B-round1",
    }


def test_a_cell_is_whole_chunks() -> None:
    assert chunks_of(200) == [(200, 100)]
    assert chunks_of(3) == [(3, 1)]
    assert chunks_of(3 * CHUNK) == [(CHUNK, 100)] * 3
    with pytest.raises(ValueError, match="whole chunks"):
        chunks_of(CHUNK + 1)


def _run(behaviors_file: Path, tmp_path: Path, *extra: str) -> tuple[str, str]:
    out = tmp_path / "results"
    args = ["experiment", "keepaway", "--episodes", "3", "--ablation-episodes", "2"]
    args += ["--seeds", "2", "--workers", "1", "--behaviors", str(behaviors_file)]
    args += ["--store", str(tmp_path / "runs.jsonl"), "--out", str(out), *extra]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return (out / "keepaway.md").read_text(), result.output


def test_the_command_writes_the_report_and_its_data(behaviors_file: Path, tmp_path: Path) -> None:
    report, output = _run(behaviors_file, tmp_path)
    out = tmp_path / "results"
    for heading in (
        "## Size of this run",
        "## What changed since the last report",
        "## Sample counts and bootstrapping rounds (beside Tables 6.1 and 6.2)",
        "## Possession and passes (Tables 6.1 and 6.2's decompositions)",
        "## Beside the dissertation",
        "## Welch tests",
        "## The hand-coded keepers beside the framework's published figures",
        "## Bootstrapping, measured",
        "## Findings: every reading of an open choice, measured",
        "### The passes' end speed",
        "### The server's noise",
        "### The takers' view of a held ball",
        "### Ball-player collisions",
        "## How much depends on the training seed",
    ):
        assert heading in report
    assert "this report is labelled with that size: the full size is 10,000" in report
    assert f"{PUBLISHED_A['seconds']} ± {PUBLISHED_A['half_width']} s" in report
    assert '"clearly superior"' in report
    assert "hitab experiment keepaway --episodes 3" in report
    assert "from the store" not in output
    summary = json.loads((out / "keepaway" / "summary.json").read_text())
    assert len(summary["tests"]) == 14
    cells = summary["cells"]
    assert {c["n"] for c in cells if c["group"] == "main"} == {3}
    assert {c["n"] for c in cells if c["group"] != "main"} == {2}
    assert summary["counts"]["A"]["seed 0"]["keepaway-a"]["total"] > 0
    with gzip.open(out / "keepaway" / "episodes.csv.gz", "rt") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sum(c["n"] for c in cells)
    assert (out / "keepaway" / "episode-lengths.png").stat().st_size > 0
    again = Behaviors.from_dict(json.loads((out / "keepaway" / "behaviors.json").read_text()))
    assert again.to_dict() == json.loads(behaviors_file.read_text())

    # Run again: every chunk comes from the run store, and the report's figures are the same.
    second, output = _run(behaviors_file, tmp_path)
    assert output.count("from the store") == len(cells)
    assert f"{len(cells)} of them read from the store" in second

    def main_table(text: str) -> str:
        return text.split("## Possession and passes")[1].split("## Bootstrapping")[0]

    assert main_table(second) == main_table(report)

    # A report of the chunks another version of the code stored: nothing runs.
    third, output = _run(behaviors_file, tmp_path, "--code", code_digest())
    assert output.count("from the store") == len(cells)
    assert main_table(third) == main_table(report)
    bad = CliRunner().invoke(
        app,
        [
            *("experiment", "keepaway", "--episodes", "3", "--ablation-episodes", "2"),
            *("--seeds", "2", "--behaviors", str(behaviors_file)),
            *("--store", str(tmp_path / "runs.jsonl"), "--code", "0" * 64),
            *("--out", str(tmp_path / "other")),
        ],
    )
    assert bad.exit_code != 0
    assert "is not in" in str(bad.exception or bad.output)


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


def test_a_report_of_a_run_under_way_says_each_cells_episodes(
    behaviors_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import hitab.experiments.keepaway.run as run

    monkeypatch.setattr(run, "CHUNK", 2)
    monkeypatch.setattr(run, "CHUNK_FIELDS", 1)
    behaviors = Behaviors.from_dict(json.loads(behaviors_file.read_text()))
    cells = run.plan(behaviors)
    complete, _ = _run(behaviors_file, tmp_path, "--episodes", "2")
    assert "partial report" not in complete
    # Keep only the main cells' first chunk: the ablations are not measured yet.
    store = tmp_path / "runs.jsonl"
    drop = {
        run.chunk_key(k, c, (2, 1), run.chunk_seed(421, 0), 1)
        for c, k in cells
        if c.group != "main"
    }
    lines = [x for x in store.read_text().splitlines() if json.loads(x)["key"] not in drop]
    store.write_text("\n".join(lines) + "\n")

    report, output = _run(behaviors_file, tmp_path, "--episodes", "4", "--stored-only")
    main = [c for c, _ in cells if c.group == "main"]
    others = [c for c, _ in cells if c.group != "main"]
    assert output.count("from the store") == len(main)
    assert not re.search(r"chunk \d+ of \d+ in ", output)
    assert "**This is a partial report of a run under way**" in report
    assert (
        f"Of the main table's {len(main)} cells {len(main)} are measured, with 2 episodes each "
        f"(0 of them at the planned 4), and 0 are not measured yet; of the other {len(others)} "
        "cells 0 are measured."
    ) in report
    for c in main:
        assert f"| `{c.key}` | 2 | 4 | partial |" in report
    for c in others:
        assert f"| `{c.key}` | 0 | 2 | not measured yet |" in report
    noise = report.split("### The server's noise")[1].split("###")[0]
    assert "Not measured yet in this partial report" in noise
    bootstrap = report.split("## Bootstrapping, measured")[1].split("##")[0]
    assert "Not measured yet in this partial report" in bootstrap
    assert "A, the demonstrator's rules run directly (not measured yet)" in report
    summary = json.loads((tmp_path / "results" / "keepaway" / "summary.json").read_text())
    assert sorted(summary["not_measured"]) == sorted(c.key for c in others)
    assert {c["n"] for c in summary["cells"]} == {2}
    assert {c["episodes_planned"] for c in summary["cells"]} == {4}

    # A main cell with no chunk yet: its rows say so, the tests that need it are left out.
    first = run.chunk_key(cells[0][1], cells[0][0], (2, 1), run.chunk_seed(421, 0), 1)
    assert cells[0][0].key == "main/A/seed 0/1"
    lines = [x for x in lines if json.loads(x)["key"] != first]
    store.write_text("\n".join(lines) + "\n")
    report, _ = _run(behaviors_file, tmp_path, "--episodes", "4", "--stored-only")
    assert "| `main/A/seed 0/1` | 0 | 4 | not measured yet |" in report
    assert "| decomposition A (trained) | not measured yet |" in report
    assert "- **Decomposition B against A, takers at full speed**: not measured yet." in report
    assert "In this partial report 10 of them have both cells measured." in report
    # No main cell at all: nothing to report.
    store.write_text("")
    args = ["experiment", "keepaway", "--episodes", "4", "--ablation-episodes", "2"]
    args += ["--seeds", "2", "--behaviors", str(behaviors_file), "--store", str(store)]
    bad = CliRunner().invoke(app, [*args, "--stored-only", "--out", str(tmp_path / "other")])
    assert bad.exit_code != 0
    assert "no chunk of a main cell" in str(bad.exception or bad.output)
