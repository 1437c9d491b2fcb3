"""Keepaway's domain spec: the trainer's world is whole fields of keepers with slow takers, and
its draft uses only the world's own vocabulary."""

from __future__ import annotations

import pytest

from hitab.domains import get_domain
from hitab.domains.keepaway import TRAINER_TAKER_SPEED, Keepaway, trainer_draft
from hitab.model.automaton import Catalog


@pytest.mark.parametrize(("team", "keepers"), [(1, 3), (2, 3), (3, 3), (4, 6), (7, 9)])
def test_the_trainer_rounds_a_team_up_to_whole_fields(team: int, keepers: int) -> None:
    world = get_domain("keepaway").new_world(team, 0)
    assert isinstance(world, Keepaway)
    assert world.n_agents == keepers
    assert get_domain("keepaway").new_world(keepers, 0).n_agents == keepers  # kept as it is
    assert world.taker_speed == TRAINER_TAKER_SPEED


def test_the_draft_is_a_keeper_of_the_frameworks_behaviors() -> None:
    draft = trainer_draft()
    Catalog(Keepaway.VOCABULARY, [draft])  # every reference resolves
    assert get_domain("keepaway").default_draft() == draft
