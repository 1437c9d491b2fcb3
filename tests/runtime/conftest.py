"""The compiled backend's kernels are ready from the first step in these tests (they test the
compiled path; by default the first steps of a process run on numpy while the kernels load)."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def _wait_for_kernels(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HITAB_COMPILE", "wait")
