"""Browser tests: Playwright drives Debian's headless Chromium against the real server.

Each test trains through the page alone, with clicks and keys, as a demonstrator would: the test
reads what the page shows (the trainee's features, exposed by the page as ``window.hitabStats``)
and presses the key of the state it wants.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from conftest import LiveServer, new_behavior, press_state, stats, step_once, wait_for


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


def test_train_servo_through_the_page(
    live_server: LiveServer, page: Any, screenshots: Path
) -> None:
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
    page.screenshot(path=str(screenshots / "trainer-servo.png"))
    save_and_reload(page, "servo-page")


GOTO_STATES = """left: rotate-left
right: rotate-right
ahead: forward"""
GOTO_KEYS = {"left": "1", "right": "2", "ahead": "3"}


def goto_choice(f: dict[str, float]) -> str:
    """Steer toward the deposit: ahead when it is within 0.3 rad of the heading."""
    a = f["direction-to(deposit)"]
    if a < 0.3 or a > 2 * math.pi - 0.3:
        return "ahead"
    return "left" if a < math.pi else "right"


def test_train_a_foraging_behavior_through_the_page(
    live_server: LiveServer, page: Any, screenshots: Path
) -> None:
    """One agent of ten is trained (the others wait in start), then the team runs what it
    learned, and the palette of a controller over it lists the saved behavior."""
    page.goto(live_server.url)
    wait_for(page, "() => window.hitabStats.session !== null")
    new_behavior(page, "foraging", "to-deposit", GOTO_STATES, "direction-to(deposit)", agents=10)
    page.focus("#world")
    state = "start"
    for _ in range(80):
        want = goto_choice(stats(page)["lastFrame"]["features"])
        if want != state:
            press_state(page, GOTO_KEYS[want], want)
            state = want
        else:
            step_once(page)
        if stats(page)["session"]["counts"]["provided"] >= 12:
            break
    page.keyboard.press("t")
    wait_for(page, "() => window.hitabStats.session.mode === 'testing'")
    before = stats(page)["lastFrame"]["features"]["distance-to(deposit)"]
    t0 = stats(page)["lastFrame"]["t"]
    page.keyboard.press(" ")
    wait_for(page, f"() => window.hitabStats.lastFrame.t > {t0 + 60}")
    page.keyboard.press(" ")
    after = stats(page)["lastFrame"]["features"]["distance-to(deposit)"]
    assert after < before - 3, f"distance to the deposit went from {before:.1f} to {after:.1f}"
    page.fill("#savename", "to-deposit")
    page.click("#save")
    page.wait_for_selector("#library td:text-is('to-deposit')")
    # The whole team runs it; a level-1 controller could command it, as its palette says.
    page.click("#distribute")
    t0 = stats(page)["lastFrame"]["t"]
    page.keyboard.press(" ")
    wait_for(page, f"() => window.hitabStats.lastFrame.t > {t0 + 30}")
    page.keyboard.press(" ")
    page.click("#newbox summary")
    page.fill("#nstructure", "5")
    page.fill("#nstates", "deliver: to-deposit\nlook: wander")
    page.fill("#nfeatures", "someone-is-finished")
    wait_for(page, "() => document.getElementById('palette').textContent.includes('level-1')")
    page.wait_for_selector("#palette .chip[data-insert='to-deposit']")
    page.screenshot(path=str(screenshots / "trainer-foraging.png"))
    page.reload()
    page.wait_for_selector("#library td:text-is('to-deposit')")


def test_four_level_team_frame_rate_and_button_latency(
    live_server: LiveServer, page: Any, screenshots: Path
) -> None:
    """With the 781-agent foraging hierarchy running, the page keeps drawing and answers clicks.

    The figures (frames per second, click-to-frame latency) are printed as JSON and reported in
    docs/trainer.md; the assertions are only liveness bounds, loose enough for a loaded machine
    (speed is measured, not asserted: the machine is shared).
    """
    page.goto(live_server.url)
    wait_for(page, "() => window.hitabStats.session !== null")
    page.click("#newbox summary")
    page.select_option("#nworld", "foraging")
    page.fill("#nname", "commander")
    page.fill("#nagents", "625")
    page.fill("#nstructure", "5x5x5x5")
    page.fill("#nlevel", "4")
    page.fill("#nstates", "forage: control-forage-3\nreturn: return-with-box")
    page.fill("#nfeatures", "someone-is-finished")
    page.click("#create")
    wait_for(page, "() => window.hitabStats.session && window.hitabStats.session.level === 4")
    assert stats(page)["session"]["agents"] == 625
    page.click("#states button[data-state='forage']")
    wait_for(page, "() => window.hitabStats.lastFrame.state === 'forage'")
    # Run the team fast, as a demonstrator would, and let the page settle.
    page.evaluate(
        "() => { const s = document.getElementById('speed'); s.value = 120;"
        " s.dispatchEvent(new Event('input')); }"
    )
    page.click("#pause")
    wait_for(page, "() => window.hitabStats.lastFrame.paused === false")
    page.wait_for_timeout(1500)
    start = stats(page)
    page.wait_for_timeout(3000)
    end = stats(page)
    fps = (end["framesDrawn"] - start["framesDrawn"]) / 3.0
    latencies = []
    for state in ["return", "forage", "return", "forage", "return", "forage"]:
        page.click(f"#states button[data-state='{state}']")
        wait_for(page, f"() => window.hitabStats.lastFrame.state === '{state}'")
        latencies.append(stats(page)["latencies"][-1])
        page.wait_for_timeout(150)
    latencies.sort()
    median = latencies[len(latencies) // 2]
    t_moved = end["lastFrame"]["t"] - start["lastFrame"]["t"]
    print(
        json.dumps(
            {
                "agents": 625,
                "controllers": 156,
                "fps": round(fps, 1),
                "button_latency_ms_median": round(median, 1),
                "button_latency_ms_max": round(latencies[-1], 1),
                "steps_in_3s": t_moved,
            }
        )
    )
    # The picture: agents coloured by what their level-1 controllers command.
    page.select_option("#colourby", "level1")
    page.wait_for_timeout(300)
    page.screenshot(path=str(screenshots / "trainer-hierarchy.png"))
    assert t_moved > 30, "the team did not run"
    assert fps >= 5, f"the page drew only {fps:.1f} frames per second"
    assert median <= 1000, f"a state button took {median:.0f} ms (median) to take effect"
