"""The hitab command line: show, check and demo, and one-line errors without tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.model.document import dumps, to_document
from hitab.testing import random_library


def hitab(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "hitab.cli", *args], capture_output=True, text=True, timeout=120
    )


@pytest.fixture
def automaton_file(tmp_path: Path) -> Path:
    case = random_library(Testbed.VOCABULARY, 4, depth=3)
    path = tmp_path / "a.json"
    path.write_text(dumps(to_document(case.root, case.catalog, "testbed")))
    return path


def test_check_ok(automaton_file: Path) -> None:
    r = hitab("check", str(automaton_file))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("ok: a2-0 for world testbed (")


def test_show_prints_graph_and_rules(automaton_file: Path) -> None:
    r = hitab("show", str(automaton_file))
    assert r.returncode == 0, r.stderr
    assert "automaton a2-0" in r.stdout
    assert "graph:" in r.stdout
    assert "rules:" in r.stdout
    assert " -> " in r.stdout


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "not valid JSON"),
        ('{"format": "hitab.automaton/0"}', "unsupported format version"),
        (
            '{"format": "hitab.automaton/1", "world": "mars", "main": "a", "automata": []}',
            "unknown world 'mars'",
        ),
    ],
)
def test_bad_file_is_one_line_error(tmp_path: Path, content: str, message: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(content)
    for cmd in ("check", "show"):
        r = hitab(cmd, str(path))
        assert r.returncode == 1
        assert "Traceback" not in r.stderr
        assert r.stderr.startswith("error: ")
        assert message in r.stderr


def test_definition_error_in_file(automaton_file: Path, tmp_path: Path) -> None:
    doc = json.loads(automaton_file.read_text())
    doc["automata"][-1]["states"].append({"name": "x", "run": "goto(moon)"})
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    r = hitab("check", str(bad))
    assert r.returncode == 1
    assert "Traceback" not in r.stderr
    assert "argument 'moon' of goto(moon)" in r.stderr


def test_missing_file() -> None:
    r = hitab("check", "/nonexistent/file.json")
    assert r.returncode == 1
    assert "cannot read" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["--behaviors", "/nonexistent/behaviors.json"],  # unreadable input
        ["--out", "/proc/hitab-cannot-write-here"],  # unwritable output
        ["--store", "/"],  # a folder as the run store
        ["--store", "/proc/hitab-no/runs.jsonl"],  # a store that cannot be created
    ],
)
def test_experiment_path_errors_are_one_line(args: list[str], tmp_path: Path) -> None:
    base = ["experiment", "foraging", "--setup", "exp2", "--runs", "1", "--steps", "5"]
    r = hitab(*base, "--workers", "1", "--out", str(tmp_path), *args)
    assert r.returncode == 1
    assert "error:" in r.stderr
    assert "Traceback" not in r.stderr


def test_demo_smoke(tmp_path: Path) -> None:
    out = tmp_path / "demo.json"
    r = hitab("demo", "--agents", "50", "--steps", "100", "--save", str(out))
    assert r.returncode == 0, r.stderr
    assert "from rest:" in r.stdout
    assert "agent-steps/s" in r.stdout
    assert hitab("check", str(out)).returncode == 0


def test_train_foraging_writes_the_behaviors(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`hitab train foraging` writes a behaviors file the experiments read back."""
    from typer.testing import CliRunner

    import hitab.domains.foraging.training as training
    from hitab.cli import app
    from hitab.domains.foraging.teams import ForagingBehaviors

    real = training.train_behaviors
    monkeypatch.setattr(training, "train_behaviors", lambda seed: real(seed, 0.1))  # quick
    out = tmp_path / "deep" / "behaviors.json"
    result = CliRunner().invoke(app, ["train", "foraging", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "control-forage-2:" in result.output
    behaviors = ForagingBehaviors.from_dict(json.loads(out.read_text()))
    assert behaviors.counts["control-forage-1"].total > 0
