"""Every message gets a reply: inputs that used to drop the connection get an ``error`` reply,
and the connection (and the session) go on."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest
from conftest import LiveServer
from rawclient import RawSocket, websocket

from hitab.app.trainer import Trainer
from hitab.testing import chain_document


@pytest.fixture
def page(live_server: LiveServer) -> Iterator[RawSocket]:
    status, ws = websocket(live_server.port)
    assert status == 101
    ws.until("hello")
    yield ws
    ws.close()


def still_answers(ws: RawSocket) -> None:
    ws.send_json({"type": "library"})
    assert ws.until("library")["type"] == "library"


def import_text(energy: str = "0.5") -> str:
    """An import message whose one example has ``energy`` written as given."""
    automaton = {
        "name": "a",
        "states": [{"name": "start", "kind": "start"}, {"name": "r", "run": "rest"}],
        "features": ["energy"],
        "examples": [{"from": "start", "to": "r", "values": {"energy": 12345}}],
    }
    doc = {"format": "hitab.automaton/1", "world": "testbed", "main": "a", "automata": [automaton]}
    text = json.dumps({"type": "import", "document": doc})
    return text.replace("12345", energy)


HOSTILE: list[tuple[str, Any, str]] = [
    ("401-digit integer", lambda: import_text("9" * 401), "has 401 digits, the limit is 18"),
    (
        "chain of 1,000 automata",
        lambda: json.dumps({"type": "import", "document": chain_document(1_000)}),
        "nested 33 deep, the limit is 32",
    ),
    (
        "duplicate key",
        lambda: '{"type": "select_state", "state": "rest", "state": "start"}',
        "duplicate key 'state'",
    ),
    (
        "duplicate key in a document",
        lambda: import_text().replace('"main": "a"', '"main": "a", "main": "b"'),
        "duplicate key 'main'",
    ),
    ("binary frame", lambda: b'{"type": "library"}', "binary frame (19 bytes)"),
]


@pytest.mark.parametrize(("name", "make", "message"), HOSTILE, ids=[h[0] for h in HOSTILE])
def test_hostile_messages_get_an_error_reply(
    page: RawSocket, name: str, make: Any, message: str
) -> None:
    page.send(make())
    reply = page.until("error")
    assert message in reply["message"], reply["message"]
    still_answers(page)


def test_a_bug_in_a_handler_is_an_error_reply_not_a_dropped_connection(
    page: RawSocket, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(self: Trainer, msg: Any) -> Any:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(Trainer, "_on_library", broken)
    page.send_json({"type": "library"})
    reply = page.until("error")
    assert reply["message"].startswith("internal error handling a 'library' message")
    assert "ZeroDivisionError: a bug" in reply["message"]
    monkeypatch.undo()
    still_answers(page)
