"""The servo experiment, run in full (a few seconds), asserts the claims its report makes."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from hitab.experiments.servo import Result, run, write_report
from hitab.stats import mean_ci


@pytest.fixture(scope="module")
def result() -> Result:
    return run(seed=0, trials=10)


def test_stateful_servo_from_few_examples_reaches_the_ball_every_time(result: Result) -> None:
    servo = result.trained["servo"].saved
    assert servo.counts.provided <= 15
    assert servo.automaton.state_names == ("start", "left", "right", "forwardL", "forwardR")
    assert result.tests["servo"].per_start() == [10, 10, 10]


def test_stateful_is_faster_than_stateless(result: Result) -> None:
    stateful, stateless = result.tests["servo"], result.tests["servo-stateless"]
    m1, h1 = mean_ci(stateful.times())
    m2, h2 = mean_ci(stateless.times())
    assert math.isfinite(h1)
    assert math.isfinite(h2)
    assert m1 < m2
    # Where the ball leaves the image to the right, the stateless robot turns the wrong way.
    assert mean_ci(stateful.times(2))[0] + 2.0 < mean_ci(stateless.times(2))[0]


def test_hierarchical_needs_fewer_examples_for_the_same_success(result: Result) -> None:
    rate, flat, hier = result.same_rate()
    assert flat is not None
    assert hier is not None
    assert rate >= 20  # two thirds of the trials: a comparison worth making
    assert hier.counts.total < flat.counts.total
    reused = result.trained["servo"].saved.counts.total
    assert hier.counts.total + reused < flat.counts.total  # even counting the reused automaton
    assert result.tests["approach-stop"].successes >= rate


def test_report_has_the_numbers(result: Result, tmp_path: Path) -> None:
    files = write_report(result, tmp_path)
    text = (tmp_path / "servo.md").read_text()
    summary = result.summary()
    assert f"| {summary['servo']['examples']} | {summary['servo']['provided']} |" in text
    assert "95 %" in text
    assert "Table 4.3" in text
    assert "Figure 4.6" in text
    m, h = mean_ci(result.tests["servo"].times())
    assert f"{m:.1f} ± {h:.1f}" in text
    pngs = [f for f in files if f.suffix == ".png"]
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert pngs == []
    else:
        assert len(pngs) == 3
        assert all(p.stat().st_size > 1000 for p in pngs)
    json.dumps(summary)


def hitab(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "hitab.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )


def test_cli_train_library_export_import(tmp_path: Path) -> None:
    db = str(tmp_path / "lib.sqlite")
    r = hitab("train", "servo", "--db", db, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "servo v1:" in r.stdout
    assert "approach-stop v1:" in r.stdout
    r = hitab("library", "--db", db, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for name in ("servo", "servo-stateless", "approach-stop-flat", "approach-stop"):
        assert name in r.stdout
    out = tmp_path / "ap.json"
    r = hitab("export", "approach-stop", "--db", db, "-o", str(out), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["format"] == "hitab.automaton/1"
    assert [a["name"] for a in doc["automata"]] == ["servo", "approach-stop"]
    r = hitab("import", str(out), "--db", str(tmp_path / "other.sqlite"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "servo: imported as version 1" in r.stdout
    r = hitab("export", "approach-stop", "--db", str(tmp_path / "other.sqlite"), cwd=tmp_path)
    assert json.loads(r.stdout) == doc
    doc["format"] = "hitab.automaton/9"
    out.write_text(json.dumps(doc))
    r = hitab("import", str(out), "--db", db, cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.startswith("error: unsupported format version")
    assert "Traceback" not in r.stderr
    r = hitab("export", "nothing", "--db", db, cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1
    assert "no automaton 'nothing'" in r.stderr
