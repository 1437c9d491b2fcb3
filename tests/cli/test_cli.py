"""The hitab command line: show, check and demo, and one-line errors without tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.model.document import dumps, to_document
from hitab.testing import chain_document, random_library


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


def _big_integer(path: Path) -> str:
    doc = json.loads(path.read_text())
    doc["automata"][-1]["examples"][0]["values"]["energy"] = 12345
    return json.dumps(doc).replace("12345", "9" * 401)


@pytest.mark.parametrize("command", ["check", "show", "import"])
@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("zero", "holds more than 33554432 bytes, the limit of a document"),
        ("integer", "has 401 digits, the limit is 18"),
        ("chain", "nested 33 deep, the limit is 32"),
    ],
)
def test_hostile_files_are_one_line_errors(
    automaton_file: Path, tmp_path: Path, command: str, name: str, message: str
) -> None:
    """``/dev/zero`` was read until memory ran out; the others were tracebacks."""
    if name == "zero":
        path = Path("/dev/zero")
    else:
        path = tmp_path / f"{name}.json"
        path.write_text(
            _big_integer(automaton_file) if name == "integer" else json.dumps(chain_document(1_000))
        )
    db = ["--db", str(tmp_path / "lib.sqlite")] if command == "import" else []
    r = hitab(command, str(path), *db)
    assert r.returncode == 1
    assert "Traceback" not in r.stderr
    assert r.stderr.startswith("error: ")
    assert len(r.stderr.strip().splitlines()) == 1
    assert message in r.stderr
