"""Fixtures shared by the experiment tests."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import pytest

from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.domains.foraging.training import train_behaviors


@pytest.fixture(scope="session")
def trained() -> ForagingBehaviors:
    """The whole foraging training pipeline, with shortened long episodes (suite speed)."""
    return train_behaviors(seed=0, effort=0.4)


def _one_line_error(*args: str) -> str:
    r = subprocess.run(
        [sys.executable, "-m", "hitab.cli", *args], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 1
    assert r.stderr.startswith("error: ")
    assert r.stderr.count("\n") == 1
    assert "Traceback" not in r.stderr
    return r.stderr


@pytest.fixture
def one_line_error() -> Callable[..., str]:
    """Runs ``hitab ARGS...``, checks that it failed with one ``error:`` line and returns it."""
    return _one_line_error
