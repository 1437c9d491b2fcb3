"""A seeded smoke run of ``benchmarks/keepaway.py`` (its code path, small; no timing asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

BENCHMARK = Path(__file__).resolve().parents[3] / "benchmarks" / "keepaway.py"


def test_benchmark_prints_its_figures() -> None:
    out = subprocess.run(
        [sys.executable, str(BENCHMARK), "--episodes", "12", "--fields", "4", "--seed", "3"],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    ).stdout
    figures = json.loads(out.strip().splitlines()[-1])
    assert figures["episodes"] == 12
    assert figures["workers"] == 2
    assert figures["episodes_per_s"] > 0
    assert figures["agent_steps_per_s"] > 0
    assert figures["mean_possession_s"] > 0
