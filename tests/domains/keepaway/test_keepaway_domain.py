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


def test_both_backends_play_the_same_episodes() -> None:
    """Trained keepers (the committed report's decompositions) run by the numpy and by the
    compiled backend, from one seed, with the server's noise: the same world, cycle by cycle."""
    import json
    from pathlib import Path

    import numpy as np

    from hitab.domains.keepaway.evaluation import Settings
    from hitab.learn.fitting import check_spec
    from hitab.model.document import parse
    from hitab.runtime.backend import available_backends
    from hitab.runtime.vectorised import VectorisedRuntime

    if "numba" not in available_backends():
        pytest.skip("Numba cannot be used here")
    path = Path(__file__).resolve().parents[3] / "docs/results/keepaway/behaviors.json"
    behaviors = json.loads(path.read_text())
    for d in ("A", "B"):
        doc = behaviors["trained"][d]["document"]
        runs = []
        for backend in ("numpy", "numba"):
            world = Settings().world(3 * 6, 7, 0.25 if d == "A" else 1.0)
            main, catalog = parse(doc, Keepaway.VOCABULARY, check_spec=check_spec)
            rt = VectorisedRuntime(world, main, catalog, backend=backend)
            states = []
            for _ in range(150):
                rt.step()
                states.append((world.pos.copy(), world.ball_pos.copy(), rt.stacks().copy()))
            runs.append((states, world.episodes().seconds.tolist()))
        (a, ea), (b, eb) = runs
        assert ea == eb
        for x, y in zip(a, b, strict=True):
            for u, v in zip(x, y, strict=True):
                assert np.array_equal(u, v)
