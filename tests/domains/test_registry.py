"""The domain registry: built-in domains, a third-party domain found through its entry point
(the package in ``plugin/``), and what the trainer shows of it."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hitab.domains import (
    DomainSpec,
    all_domains,
    check_world,
    get_domain,
    register,
    unregister,
)
from hitab.domains.testbed import Testbed
from hitab.errors import HitabError

PLUGIN = Path(__file__).resolve().parent / "plugin"


def _env(*paths: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join(str(p) for p in paths)}


def test_an_entry_point_domain_is_found_and_conforms() -> None:
    code = (
        "from hitab.domains import all_domains, check_world\n"
        "d = all_domains()\n"
        "check_world(lambda n, s: d['tiny'].world(n, s))\n"
        "print(sorted(d))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=_env(PLUGIN), timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[0] == "['foraging', 'keepaway', 'servo', 'testbed', 'tiny']"


def test_hitab_train_teaches_a_plugin_domains_curriculum(tmp_path: Path) -> None:
    """The generic ``hitab train`` runs a third-party domain's curriculum into the library."""
    exe = Path(sys.executable).with_name("hitab")
    db = str(tmp_path / "t.db")
    listed = subprocess.run(
        [str(exe), "train", "tiny", "--list"],
        capture_output=True, text=True, env=_env(PLUGIN), timeout=120,
    )  # fmt: skip
    assert listed.returncode == 0, listed.stderr
    assert "middle: step toward the middle (states start, left, right; features x;" in listed.stdout
    done = subprocess.run(
        [str(exe), "train", "tiny", "--db", db],
        capture_output=True, text=True, env=_env(PLUGIN), timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "middle v1:" in done.stdout
    shown = subprocess.run(
        [str(exe), "library", "--db", db],
        capture_output=True, text=True, env=_env(PLUGIN), timeout=120,
    )  # fmt: skip
    assert "middle" in shown.stdout


def test_a_broken_entry_point_is_skipped_with_a_warning(tmp_path: Path) -> None:
    dist = tmp_path / "broken-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: broken\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[hitab.domains]\nbroken = no_such_module:DOMAIN\n")
    code = (
        "import warnings\n"
        "warnings.simplefilter('error')\n"
        "from hitab.domains import all_domains\n"
        "try:\n"
        "    all_domains()\n"
        "except RuntimeWarning as w:\n"
        "    print('warned:', w)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=_env(tmp_path, PLUGIN),
        timeout=120,
    )
    assert "warned: entry point 'broken' (no_such_module:DOMAIN) skipped" in done.stdout


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_hitab_serve_lists_and_draws_a_plugin_domain(tmp_path: Path) -> None:
    """The trainer offers the plug-in's world and draws it, with no change to hitab."""
    from websockets.sync.client import connect

    port = _free_port()
    exe = Path(sys.executable).with_name("hitab")
    server = subprocess.Popen(
        [str(exe), "serve", "--port", str(port), "--world", "tiny", "--db", str(tmp_path / "t.db")],
        env=_env(PLUGIN),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                ws = connect(f"ws://127.0.0.1:{port}/ws", open_timeout=5)
                break
            except OSError:
                if time.monotonic() > deadline or server.poll() is not None:
                    raise
                time.sleep(0.2)
        with ws:
            hello = json.loads(ws.recv(timeout=30))
            frame = json.loads(ws.recv(timeout=30))
    finally:
        server.terminate()
        server.wait(timeout=30)
    worlds = {w["name"]: w for w in hello["worlds"]}
    assert set(worlds) == {"foraging", "keepaway", "servo", "testbed", "tiny"}
    assert worlds["tiny"]["behaviors"] == ["left", "right"]
    assert worlds["tiny"]["controllers"] is False
    assert hello["session"]["world"] == "tiny"
    assert frame["world"]["bounds"] == [0.0, -1.0, 10.0, 1.0]


def test_register_and_unregister_in_process() -> None:
    class Other(Testbed):
        name = "other-testbed"

    spec = register(DomainSpec(Other, "a renamed testbed"))
    try:
        assert get_domain("other-testbed") is spec
        check_world(lambda n, s: spec.new_world(n, s))
        team = spec.new_team(3, 0)
        assert team.world.n_agents == 3
        with pytest.raises(HitabError, match="offers no controllers"):
            spec.new_team(4, 0, (2,))
    finally:
        unregister("other-testbed")
    assert "other-testbed" not in all_domains()
    with pytest.raises(HitabError, match="unknown world 'other-testbed'"):
        get_domain("other-testbed")


def test_register_refuses_what_is_not_a_domain() -> None:
    with pytest.raises(HitabError, match="expected a DomainSpec"):
        register(Testbed)  # type: ignore[arg-type]


def test_default_draft_uses_the_domains_own_vocabulary() -> None:
    draft = get_domain("servo").default_draft()
    vocab = get_domain("servo").vocabulary
    assert all(s.run is None or s.run.name in vocab.behaviors for s in draft.states)
    assert all(f.name in vocab.features for f in draft.features)
