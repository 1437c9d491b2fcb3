"""The hitab command line: show, check and demo, and one-line errors without tracebacks."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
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


def test_train_foraging_writes_the_behaviors(tmp_path: Path) -> None:
    """`hitab train foraging` teaches the curriculum into the library and writes a behaviors
    file the experiments read back."""
    from typer.testing import CliRunner

    from hitab.cli import app
    from hitab.domains.foraging.teams import ForagingBehaviors

    out = tmp_path / "deep" / "behaviors.json"
    db = tmp_path / "lib.sqlite"
    args = ["train", "foraging", "--db", str(db), "--effort", "0.1", "--out", str(out)]
    result = CliRunner().invoke(app, [*args, "--design", "gather=join"])
    assert result.exit_code == 0, result.output
    assert "control-forage-2 v1 (foraging:L2):" in result.output
    assert "wander v1:" in result.output
    behaviors = ForagingBehaviors.from_dict(json.loads(out.read_text()))
    assert behaviors.counts["control-forage-1"].total > 0
    assert behaviors.design.gather == "join"
    from hitab.training.storage import Database

    with Database(db) as database:
        rows = {(r.world, r.name) for r in database.latest()}
    assert ("foraging:L1", "control-forage-1") in rows
    assert ("foraging:L2", "control-forage-2") in rows
    listed = hitab("library", "--db", str(db))  # a controller level's library is listed too
    assert listed.returncode == 0, listed.stderr
    assert "foraging:" in listed.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["train", "testbed"], "domain 'testbed' declares no curriculum to train"),
        (["train", "foraging", "--colour", "red"], "has no option colour"),
        (["train", "foraging", "--effort", "-1"], "--effort must be a number in (0, 10]"),
        (["train", "foraging", "--design"], "option --design needs a value"),
        (["train", "keepaway", "--decomposition", "C"], "decomposition must be A or B"),
        (["train", "servo", "--lesson", "nope"], "has no lesson nope"),
        (["train", "servo", "--out", "x.json"], "writes no behaviors file"),
        (["train", "servo", "stray"], "unexpected argument 'stray'"),
    ],
)
def test_train_refuses_bad_options_in_one_line(
    args: list[str], message: str, tmp_path: Path
) -> None:
    r = hitab(*args, "--db", str(tmp_path / "x.sqlite"))
    assert r.returncode == 1
    assert r.stderr.startswith("error: ")
    assert message in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x.sqlite").exists()


def test_train_lists_a_curriculum() -> None:
    r = hitab("train", "keepaway", "--list", "--decomposition", "B")
    assert r.returncode == 0, r.stderr
    assert "keepaway-b: the top level, by behavior bootstrapping" in r.stdout
    assert "2 rounds" in r.stdout
    assert "keepaway-a" not in r.stdout
    assert "--decomposition: A or B" in r.stdout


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


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _get(url: str, **headers: str) -> int:
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers), timeout=10) as r:
            return int(r.status)
    except urllib.error.HTTPError as e:
        return e.code


def _serve(
    tmp_path: Path, *args: str, env: dict[str, str] | None = None
) -> tuple[str, tuple[int, int]]:
    """Start ``hitab serve``, check it answers, stop it: its output, and the status of
    ``/api/state`` with the token it was given (``secret-token-0123``) and without."""
    port = _free_port()
    cmd = [sys.executable, "-m", "hitab.cli", "serve", "--port", str(port)]
    cmd += ["--db", str(tmp_path / "t.sqlite"), *args]
    full_env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=full_env)
    try:
        url = f"http://127.0.0.1:{port}/api/state"
        deadline = time.monotonic() + 60
        without = 0  # the server never answered
        while True:
            try:
                without = _get(url)
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    break
                time.sleep(0.2)
        with_token = _get(url + "?token=secret-token-0123") if proc.poll() is None else 0
    finally:
        proc.terminate()
        output, _ = proc.communicate(timeout=30)
    return output.decode(), (with_token, without)


@pytest.mark.parametrize("source", ["env", "file"])
def test_serve_takes_the_token_from_the_environment_or_a_file_and_never_prints_it(
    tmp_path: Path, source: str
) -> None:
    if source == "env":
        output, statuses = _serve(tmp_path, env={"HITAB_TOKEN": "secret-token-0123"})
        where = "with the token from HITAB_TOKEN"
    else:
        token_file = tmp_path / "token"
        token_file.write_text("secret-token-0123\n")
        token_file.chmod(0o600)  # one other users can read is refused
        output, statuses = _serve(tmp_path, "--token-file", str(token_file))
        where = f"with the token in {token_file}"
    assert statuses == (200, 401), output
    assert "secret-token-0123" not in output
    assert "access token required: open http://127.0.0.1:" in output
    assert where in output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--token", "two words"], "letters, digits and - _ . ~ only"),
        (["--token", "a", "--token-file", "/etc/hostname"], "give the access token once"),
        (["--token-file", "/nonexistent/token"], "cannot read the token file /nonexistent/token"),
        (["--token-file", "/dev/zero"], "letters, digits and - _ . ~ only"),  # read 4 KiB only
        (["--allow-origin", "evil.example"], "is not an origin: expected scheme://host[:port]"),
    ],
)
def test_serve_option_errors_are_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    r = hitab("serve", "--port", str(_free_port()), "--db", str(tmp_path / "t.sqlite"), *args)
    assert r.returncode == 1, r.stdout
    assert "Traceback" not in r.stderr
    assert r.stderr.startswith("error: ")
    assert message in r.stderr
