"""Browser tests: Playwright drives Debian's headless Chromium against the real server.

Each test trains through the page alone, with clicks and keys, as a demonstrator would: the test
reads what the page shows (the trainee's features, exposed by the page as ``window.hitabStats``)
and presses the key of the state it wants.
"""

from __future__ import annotations

import json
from typing import Any

from conftest import SCREENSHOTS, LiveServer


def stats(page: Any) -> dict[str, Any]:
    out: dict[str, Any] = page.evaluate("() => JSON.parse(JSON.stringify(window.hitabStats))")
    return out


def wait_for(page: Any, predicate: str, timeout: float = 15_000) -> None:
    page.wait_for_function(predicate, timeout=timeout)


def new_behavior(
    page: Any, world: str, name: str, states: str, features: str, agents: int = 1
) -> None:
    page.click("#newbox summary")
    page.select_option("#nworld", world)
    page.fill("#nname", name)
    page.fill("#nagents", str(agents))
    page.fill("#nstates", states)
    page.fill("#nfeatures", features)
    page.click("#create")
    session = "window.hitabStats.session"
    wait_for(page, f"() => {session} && {session}.name === {json.dumps(name)}")


def step_once(page: Any) -> None:
    t = stats(page)["lastFrame"]["t"]
    page.keyboard.press(".")
    wait_for(page, f"() => window.hitabStats.lastFrame.t > {t}")


def press_state(page: Any, key: str, state: str) -> None:
    page.keyboard.press(key)
    wait_for(page, f"() => window.hitabStats.lastFrame.state === {json.dumps(state)}")


def save_and_reload(page: Any, name: str) -> None:
    page.fill("#savename", name)
    page.click("#save")
    page.wait_for_selector(f"#library td:text-is('{name}')")
    page.reload()
    page.wait_for_selector(f"#library td:text-is('{name}')")


SERVO_STATES = """left: turn-left
right: turn-right
forwardL: walk-forward
forwardR: walk-forward"""
SERVO_KEYS = {"left": "1", "right": "2", "forwardL": "3", "forwardR": "4"}


def servo_choice(state: str, f: dict[str, float]) -> str:
    """The demonstrator's policy of Figure 4.5, applied to what the page shows."""
    if f["ball-visible"] >= 0.5:
        return "forwardL" if f["ball-x"] < 160 else "forwardR"
    return "left" if state in ("forwardL", "left") else "right"


def test_train_servo_through_the_page(live_server: LiveServer, page: Any) -> None:
    page.goto(live_server.url)
    wait_for(page, "() => window.hitabStats.session !== null")
    new_behavior(page, "servo", "servo-page", SERVO_STATES, "ball-x\nball-visible")
    page.click("#world")  # focus the page, not a form field, so keys go to the trainer
    state = "start"
    for _ in range(120):
        f = stats(page)["lastFrame"]["features"]
        want = servo_choice(state, f)
        if want != state:
            press_state(page, SERVO_KEYS[want], want)
            state = want
        else:
            step_once(page)
    session = stats(page)["session"]
    assert session["counts"]["provided"] >= 3
    # Testing: the learned automaton drives the robot.
    page.keyboard.press("t")
    wait_for(page, "() => window.hitabStats.session.mode === 'testing'")
    rules = page.inner_text("#rules")
    assert "from forwardL:" in rules or "from forwardR:" in rules
    before = stats(page)["lastFrame"]
    page.keyboard.press(" ")  # run
    wait_for(page, f"() => window.hitabStats.lastFrame.t > {before['t'] + 20}")
    page.keyboard.press(" ")  # pause
    after = stats(page)["lastFrame"]
    assert after["agent"] != before["agent"], "the robot did not move under its learned automaton"
    page.screenshot(path=str(SCREENSHOTS / "trainer-servo.png"))
    save_and_reload(page, "servo-page")
