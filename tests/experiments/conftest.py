"""Fixtures shared by the experiment tests."""

from __future__ import annotations

import pytest

from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.domains.foraging.training import train_behaviors


@pytest.fixture(scope="session")
def trained() -> ForagingBehaviors:
    """The whole foraging training pipeline, with shortened long episodes (suite speed)."""
    return train_behaviors(seed=0, effort=0.4)
