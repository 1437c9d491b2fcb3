"""The trainer page lists a world's curriculum and teaches one lesson into the library, through
the domain's ``train`` as ``hitab train`` does."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from hitab.app.protocol import ProtocolError, parse_message
from hitab.app.trainer import Trainer, world_info
from hitab.domains import get_domain
from hitab.errors import HitabError


def send(t: Trainer, **msg: Any) -> list[Any]:
    return t.handle(parse_message(json.dumps(msg)))


@pytest.fixture
def trainer(tmp_path: Path) -> Iterator[Trainer]:
    t = Trainer(tmp_path / "t.sqlite", default_world="servo")
    yield t
    t.close()


def test_each_world_offers_its_curriculums_lessons() -> None:
    servo = world_info(get_domain("servo"))["lessons"]
    assert [x["name"] for x in servo] == [x.name for x in get_domain("servo").lessons()]
    assert servo[0]["states"] == ["start", "left", "right", "forwardL", "forwardR"]
    keepaway = {x["name"]: x for x in world_info(get_domain("keepaway"))["lessons"]}
    assert keepaway["keepaway-b"]["rounds"] == 2
    assert world_info(get_domain("testbed"))["lessons"] == []


def test_a_lesson_is_taught_into_the_library(trainer: Trainer) -> None:
    replies = send(trainer, type="train_lesson", world="servo", lesson="servo")
    kinds = [m["type"] for _, m in replies]
    assert kinds == ["library", "info"]
    assert replies[1][1]["message"].startswith(
        "taught servo v1: 23 samples, 12 provided, 8 episodes"
    )
    assert [i["name"] for i in replies[0][1]["items"]] == ["servo"]
    # the same lesson as the command line's: its next lesson builds on it
    send(trainer, type="train_lesson", world="servo", lesson="approach-stop")
    assert {i["name"] for i in trainer.library_items()} == {"servo", "approach-stop"}


def test_a_lesson_that_cannot_be_taught_is_an_error(trainer: Trainer) -> None:
    with pytest.raises(HitabError, match="no automaton 'servo' in the library"):
        send(trainer, type="train_lesson", world="servo", lesson="approach-stop")
    with pytest.raises(HitabError, match="has no lesson nope"):
        send(trainer, type="train_lesson", world="servo", lesson="nope")
    with pytest.raises(HitabError, match="declares no curriculum"):
        send(trainer, type="train_lesson", world="testbed", lesson="x")
    with pytest.raises(ProtocolError):
        parse_message(json.dumps({"type": "train_lesson", "world": "servo", "lesson": "a b"}))
