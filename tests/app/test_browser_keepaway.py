"""Keepaway through the page: a field of keepers drawn, one driven with keys while the others
idle (round 0 of bootstrapping), then distributed with the bootstrap checkbox on (what the
teammates run is checked server-side in ``test_trainer_keepaway.py``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from conftest import LiveServer
from test_browser import new_behavior, press_state, stats, step_once, wait_for

KEEPER_STATES = """get-open: get-open
intercept: intercept
hold: hold-ball
pass: pass-and-yell"""


def test_drive_a_keeper_with_bootstrapping(
    live_server: LiveServer, page: Any, screenshots: Path
) -> None:
    page.goto(live_server.url)
    wait_for(page, "() => window.hitabStats.session !== null")
    features = "closest-to-ball\npossess-ball\ndefender-close"
    new_behavior(page, "keepaway", "my-keeper", KEEPER_STATES, features)
    assert stats(page)["session"]["agents"] == 3  # a whole field: the trainee and two teammates
    page.check("#bootstrap")
    wait_for(page, "() => window.hitabStats.session.bootstrap === true")
    page.click("#world")
    first = stats(page)["session"]["trainee"]
    press_state(page, "2", "intercept")
    for _ in range(5):
        step_once(page)
    drawn = stats(page)["framesDrawn"]
    wait_for(page, f"() => window.hitabStats.framesDrawn > {drawn}")
    assert stats(page)["lastFrame"]["agent"] is not None  # the trainee is on the field
    assert stats(page)["errors"] == []
    page.screenshot(path=str(screenshots / "trainer-keepaway.png"))
    page.click("#distribute")
    wait_for(page, f"() => window.hitabStats.session.trainee !== {first}")
    page.keyboard.press("t")
    wait_for(page, "() => window.hitabStats.session.mode === 'testing'")
    step_once(page)
    assert stats(page)["lastFrame"]["state"] == "intercept"  # the new trainee runs it too
    assert stats(page)["errors"] == []
