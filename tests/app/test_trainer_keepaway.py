"""The trainer offers keepaway: a whole field of keepers, a keeper draft, the drawing, and the
bootstrap checkbox driving the session API's behavior bootstrapping."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from hitab.app.protocol import parse_message
from hitab.app.trainer import Trainer, world_info
from hitab.domains import get_domain
from hitab.errors import HitabError


def send(t: Trainer, **msg: Any) -> list[Any]:
    return t.handle(parse_message(json.dumps(msg)))


@pytest.fixture
def trainer(tmp_path: Path) -> Trainer:
    t = Trainer(tmp_path / "t.sqlite", default_world="keepaway")
    yield t
    t.close()


def _new_keeper(t: Trainer, agents: int = 1) -> None:
    draft = world_info(get_domain("keepaway"))["draft"]
    states = [{"name": st["name"], "run": st["run"]} for st in draft["states"]]
    send(
        t,
        type="new_session",
        world="keepaway",
        name="keeper",
        agents=agents,
        states=states,
        features=draft["features"],
    )


def test_keepaway_offers_a_field_of_keepers_and_a_keeper_draft(trainer: Trainer) -> None:
    info = world_info(get_domain("keepaway"))
    assert [s["name"] for s in info["draft"]["states"]] == [
        "get-open",
        "intercept",
        "hold",
        "pass",
        "receive",
    ]
    _new_keeper(trainer)
    world = trainer.base_world()
    assert world.n_agents == 3  # one whole field: the trainee's teammates are agents too
    frame = trainer.frame()
    scene = frame["world"]
    assert len(scene["agents"]["x"]) == 3
    labels = [o.get("label") for o in scene["objects"]]
    assert labels.count("T") == 2
    assert "ball" in labels
    assert frame["state"] == "start"


def test_the_bootstrap_checkbox_runs_the_session_apis_bootstrapping(trainer: Trainer) -> None:
    _new_keeper(trainer)
    send(trainer, type="bootstrap", on=True)
    s = trainer.session
    assert s is not None
    first = s.trainee
    assert s.held is not None
    assert s.held.tolist() == [i != first for i in range(3)]  # round 0: do-nothing teammates
    send(trainer, type="select_state", state="intercept")
    send(trainer, type="step", n=3)
    assert [s.runtime.stack_names(i) for i in range(3) if i != first] == [["start"]] * 2
    send(trainer, type="select_agent", level=0, index=(first + 1) % 3)  # the demonstrator's pick
    assert s.held.tolist() == [i != (first + 1) % 3 for i in range(3)]
    replies = send(trainer, type="distribute")
    assert s.held is None  # everyone runs the current version
    assert s.trainee != (first + 1) % 3  # a new trainee, drawn at random
    assert any(msg.get("type") == "info" and "round 1" in msg["message"] for _, msg in replies)
    send(trainer, type="set_mode", mode="testing")
    send(trainer, type="step", n=1)
    assert [s.runtime.stack_names(i) for i in range(3)] == [["intercept"]] * 3
    send(trainer, type="bootstrap", on=False)
    assert s.held is None
    assert trainer.session_view()["bootstrap"] is False  # type: ignore[index]


def test_bootstrapping_one_agent_is_refused(tmp_path: Path) -> None:
    t = Trainer(tmp_path / "t.sqlite")  # the testbed, one agent
    try:
        with pytest.raises(HitabError, match="at least two agents"):
            send(t, type="bootstrap", on=True)
        assert t.bootstrap is False
    finally:
        t.close()


def test_another_session_is_bootstrapped_from_its_own_round_zero(trainer: Trainer) -> None:
    """Opening a stored session with the checkbox on bootstraps that session (not the old
    one); a session whose team has one agent turns the checkbox off and says so."""
    _new_keeper(trainer)
    first_id = trainer.session.id  # type: ignore[union-attr]
    send(trainer, type="bootstrap", on=True)
    send(trainer, type="distribute")  # round 1 of the first session
    _new_keeper(trainer)  # a second session, bootstrapped from round 0
    second = trainer.session
    assert second is not None
    assert second.held is not None
    assert second.held.tolist() == [i != second.trainee for i in range(3)]
    send(trainer, type="open_session", id=first_id)
    again = trainer.session
    assert again is not None
    assert again.id == first_id
    assert again.held is not None  # round 0 again: its teammates idle
    assert again.held.tolist() == [i != again.trainee for i in range(3)]
    send(trainer, type="distribute")
    assert again.held is None  # the bootstrap is this session's, not the second one's
    replies = send(
        trainer,
        type="new_session",
        world="testbed",
        name="alone",
        agents=1,
        states=[{"name": "go", "run": "forward"}],
    )
    assert trainer.bootstrap is False
    assert any("bootstrapping is off" in msg.get("message", "") for _, msg in replies)
