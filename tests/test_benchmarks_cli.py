"""The benchmarks' options: a bad count or an abbreviated option is one error naming it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
SRC = BENCH.parent / "src"


@pytest.mark.parametrize(
    ("script", "args", "message"),
    [
        ("runtime.py", ["--agents", "0"], "argument --agents: must be at least 1, got 0"),
        ("mesa_agreement.py", ["--seeds", "0"], "argument --seeds: must be at least 1, got 0"),
        ("mesa_agreement.py", ["--seed", "3"], "unrecognized arguments: --seed 3"),
        ("foraging.py", ["--steps", "x"], "argument --steps: expected a whole number, got 'x'"),
        ("keepaway.py", ["--episodes", "-1"], "argument --episodes: must be at least 1, got -1"),
        ("ab_sources.py", [str(SRC), str(BENCH)], f"{BENCH} holds no hitab package"),
        ("ab_sources.py", [str(SRC), str(SRC), "--rounds", "0"], "--rounds: must be at least 1"),
    ],
)
def test_bad_option_is_one_error_line(script: str, args: list[str], message: str) -> None:
    r = subprocess.run(
        [sys.executable, str(BENCH / script), *args], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 2
    assert message in r.stderr
    assert "Traceback" not in r.stderr
