"""The trainer's database: what it cannot trust it reports and keeps, never replaces."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path
from typing import Any

import pytest

from hitab.app.protocol import parse_message
from hitab.app.trainer import SETTINGS_KEY, Trainer
from hitab.errors import HitabError
from hitab.training.storage import Database


def send(t: Trainer, **msg: Any) -> list[tuple[str, dict[str, Any]]]:
    return t.handle(parse_message(json.dumps(msg)))


def demonstrated(path: Path) -> tuple[int, int]:
    """A trainer database with one session holding examples; (session id, examples)."""
    t = Trainer(path)
    view = t.session_view()
    assert view is not None
    send(t, type="select_state", state=view["states"][1]["name"])  # the first after start
    send(t, type="step", n=3)
    view = t.session_view()
    assert view is not None
    assert len(view["examples"]) == 2
    t.close()
    return int(view["id"]), len(view["examples"])


def test_an_unreadable_session_is_reported_and_kept(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    sid, n = demonstrated(path)
    c = sqlite3.connect(path)
    c.execute("UPDATE sessions SET draft = '{\"name\": 3}' WHERE id = ?", (sid,))
    c.commit()
    c.close()
    t = Trainer(path)
    assert any(f"session {sid}" in note for note in t.notices)
    assert t.hello()["notices"] == t.notices
    view = t.session_view()
    assert view is not None
    assert view["id"] != sid  # a new session was started beside it ...
    t.close()
    db = Database(path)  # ... and the old one is still there with every example
    assert db.session(sid).id == sid
    assert len(db.examples(sid)) == n
    db.close()


def test_settings_of_the_wrong_type_are_reported_and_ignored(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    demonstrated(path)
    db = Database(path)
    db.set_setting(SETTINGS_KEY, {"session": "one", "agents": 3})
    db.close()
    t = Trainer(path)
    assert any("ignored the trainer's settings" in note for note in t.notices)
    assert t.base_world().n_agents == 1
    t.close()


def test_settings_live_in_the_database_not_beside_it(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    t = Trainer(path)
    send(t, type="reset", seed=7)
    t.close()
    assert not Path(f"{path}.trainer.json").exists()
    db = Database(path)
    assert db.get_setting(SETTINGS_KEY)["seed"] == 7
    db.close()
    again = Trainer(path)
    assert again.seed == 7
    again.close()


def test_an_older_side_file_is_read_once(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    sid, _ = demonstrated(path)
    db = Database(path)
    db._rows("DELETE FROM settings")  # as written by a version that kept them in a file
    db.close()
    Path(f"{path}.trainer.json").write_text(json.dumps({"session": sid, "agents": 4, "seed": 2}))
    t = Trainer(path)
    assert t.seed == 2
    assert t.base_world().n_agents == 4
    assert any("can be deleted" in note for note in t.notices)
    t.close()


def test_two_trainers_on_one_database(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    first = Trainer(path)
    with pytest.raises(HitabError, match="another hitab trainer is using"):
        Trainer(path)
    first.close()
    Trainer(path).close()


def test_saving_nothing_is_refused_and_dead_ends_are_warned(tmp_path: Path) -> None:
    t = Trainer(tmp_path / "t.sqlite")
    with pytest.raises(HitabError, match="nothing to save"):
        send(t, type="save")
    view = t.session_view()
    assert view is not None
    assert view["warnings"] == ["no example leaves 'start': once there, the trainee stays for ever"]
    first = view["states"][1]["name"]
    send(t, type="select_state", state=first)
    view = t.session_view()
    assert view is not None
    assert view["warnings"] == []  # start has a way out; the state entered has its default
    t._require().keep_doing()  # (an example leaving it, to itself)
    send(t, type="save")
    t.close()
