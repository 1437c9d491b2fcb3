"""A clone where the trainer ran and experiments wrote their results shows no untracked files."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "name",
    [
        "hitab.sqlite-wal",  # the database in WAL mode, while the trainer runs
        "hitab.sqlite-shm",
        "hitab.sqlite.trainer.json",  # the trainer's settings beside the database
        "hitab-results/foraging/exp1-runs.jsonl",
    ],
)
def test_what_the_trainer_and_experiments_write_is_ignored(name: str) -> None:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    r = subprocess.run(
        ["git", "-C", str(ROOT), "check-ignore", "--no-index", "-q", name],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert r.returncode == 0, f"{name} is not ignored by .gitignore {r.stderr}"
