"""The page a demonstrator can trust: the speed it shows is the world's,
and the *New behavior* form says which line it cannot read instead of dropping it."""

from __future__ import annotations

import json
import time
from typing import Any

from conftest import LiveServer, new_behavior, open_trainer, stats, wait_for

from hitab.domains import get_domain


def set_speed(page: Any, value: int) -> None:
    page.evaluate(
        f"() => {{ const s = document.getElementById('speed'); s.value = {value};"
        " s.dispatchEvent(new Event('input')); }"
    )


def test_the_speed_slider_shows_the_worlds_speed_after_a_reload(
    live_server: LiveServer, page: Any
) -> None:
    """Item 1: the slider used to show 20/s after a reload while the world ran at 200/s."""
    open_trainer(page, live_server)
    set_speed(page, 200)
    deadline = time.monotonic() + 10
    while live_server.trainer.speed != 200 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert live_server.trainer.speed == 200
    page.reload()
    wait_for(page, "() => window.hitabStats.session !== null")
    wait_for(page, "() => window.hitabStats.lastFrame !== null")
    assert page.input_value("#speed") == "200"
    assert page.inner_text("#speedv") == "200"
    # Another page (or the server) changes the speed: this page's slider follows.
    live_server.trainer.speed = 60.0
    live_server.trainer.frame_dirty = True
    wait_for(page, "() => document.getElementById('speedv').textContent === '60'")
    assert page.input_value("#speed") == "60"
    # Running, the page says how fast the world really runs (measured from the frames).
    page.focus("#world")
    page.keyboard.press(" ")
    wait_for(page, "() => /^runs [0-9]+\\/s$/.test(document.getElementById('rate').textContent)")
    page.keyboard.press(" ")


def form_errors(page: Any) -> str:
    text: str = page.inner_text("#formerror")
    return text


def test_new_behavior_refuses_what_it_cannot_read_and_starts_from_the_worlds_draft(
    live_server: LiveServer, page: Any
) -> None:
    """Item 2: lines without a colon and a state named start were dropped without a word; the
    default states belonged to another world; an empty list showed raw validation text; the
    form collapsed on error."""
    open_trainer(page, live_server)
    hello_worlds = page.evaluate(
        "() => Object.fromEntries([...document.getElementById('nworld').options]"
        ".map((o) => [o.value, true]))"
    )
    assert {"servo", "testbed", "foraging"} <= set(hello_worlds)
    page.click("#newbox summary")
    # The default world is the session's, and the default states are that world's draft.
    session = stats(page)["session"]
    assert page.input_value("#nworld") == session["world"]

    def draft_lines(world: str) -> str:
        """The states of the draft the server sends in ``hello`` (``worlds[i].draft``)."""
        states = get_domain(world).default_draft().states[1:]
        return "\n".join(f"{s.name}: {s.run or s.kind.value}" for s in states)

    assert page.input_value("#nstates") == draft_lines(session["world"])
    page.select_option("#nworld", "servo")
    assert page.input_value("#nstates") == draft_lines("servo")
    features = get_domain("servo").default_draft().features
    assert page.input_value("#nfeatures") == "\n".join(map(str, features))
    # Lines it cannot read are refused, each named; the form stays open; nothing is sent.
    page.fill("#nstates", "left turn-left\nstart: stop\nright: turn-right")
    page.click("#create")
    errors = form_errors(page)
    assert 'line 1 ("left turn-left")' in errors
    assert "no ':'" in errors
    assert 'line 2 ("start: stop")' in errors
    assert "'start'" in errors
    assert page.evaluate("() => document.getElementById('newbox').open")
    assert stats(page)["session"]["id"] == session["id"]
    # An empty list: a readable message, not pydantic's.
    page.fill("#nstates", "")
    page.click("#create")
    errors = form_errors(page)
    assert "list at least one state" in errors
    assert "List should have" not in errors
    assert "validation" not in errors
    # What only the server can tell (an unknown behavior) is shown in the form too.
    page.fill("#nstates", "left: fly-away")
    page.click("#create")
    wait_for(page, "() => document.getElementById('formerror').textContent.includes('fly-away')")
    assert page.evaluate("() => document.getElementById('newbox').open")
    # The unchanged servo form works.
    page.select_option("#nworld", "testbed")
    page.select_option("#nworld", "servo")
    page.fill("#nstates", draft_lines("servo"))
    page.fill("#nname", "servo-default")
    page.click("#create")
    wait_for(page, "() => window.hitabStats.session.name === 'servo-default'")
    assert stats(page)["session"]["world"] == "servo"
    assert not page.evaluate("() => document.getElementById('newbox').open")
    assert page.is_hidden("#formerror")


def test_new_behavior_form_fills_its_structure_from_the_world(
    live_server: LiveServer, page: Any
) -> None:
    """A world without controllers offers a flat team only; a structure sets the level and a
    team size it divides."""
    open_trainer(page, live_server)
    page.click("#newbox summary")
    page.select_option("#nworld", "servo")
    assert page.is_disabled("#nstructure")
    page.select_option("#nworld", "foraging")
    assert not page.is_disabled("#nstructure")
    page.fill("#nstructure", "5x5")
    assert page.input_value("#nlevel") == "2"
    assert page.input_value("#nagents") == "25"
    new_behavior(
        page,
        "foraging",
        "boss",
        "delegate: forage",
        "someone-needs-help",
        agents=25,
        structure="5x5",
    )
    session = stats(page)["session"]
    assert (session["level"], session["structure"], session["agents"]) == (2, "5x5", 25)
    assert json.dumps(session["states"][1]["run"]) == '"forage"'
