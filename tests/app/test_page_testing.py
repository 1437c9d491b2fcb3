"""Testing mode: state buttons that look and say they are off, a one-key
"take over now" correction, and saving nothing refused where the demonstrator clicked."""

from __future__ import annotations

from typing import Any

from conftest import LiveServer, new_behavior, open_trainer, press_state, stats, wait_for

STATES = "left: turn-left\nright: turn-right\nahead: walk-forward"


def test_testing_mode_buttons_take_over_and_saving_nothing(
    live_server: LiveServer, page: Any
) -> None:
    open_trainer(page, live_server)
    new_behavior(page, "servo", "take-over", STATES, "ball-x\nball-visible")
    page.focus("#world")
    press_state(page, "1", "left")
    page.keyboard.press("t")
    wait_for(page, "() => window.hitabStats.session.mode === 'testing'")
    # The buttons look disabled and say why.
    button = "#states button[data-state='right']"
    assert page.get_attribute(button, "aria-disabled") == "true"
    assert "off" in (page.get_attribute(button, "class") or "").split()
    title = page.get_attribute(button, "title") or ""
    assert "Testing" in title
    assert "take over" in title
    errors = len(stats(page)["errors"])
    page.click(button, force=True)  # playwright will not click what says it is disabled
    page.wait_for_timeout(300)
    assert stats(page)["errors"][errors:] == []
    assert stats(page)["session"]["mode"] == "testing"
    # One key takes over: the correction is recorded and testing goes on.
    before = stats(page)["session"]["counts"]
    page.keyboard.press("2")
    wait_for(page, f"() => window.hitabStats.session.counts.total > {before['total']}")
    session = stats(page)["session"]
    assert session["mode"] == "testing"
    assert session["counts"]["provided"] == before["provided"] + 1
    assert session["examples"][-2]["to"] == "right"
    assert session["examples"][-2]["provided"] is True
    wait_for(page, "() => window.hitabStats.lastFrame.state === 'right'")
    assert stats(page)["errors"][errors:] == []
    assert "took over" in page.inner_text("#status")
    # Ctrl+Z undoes the correction like any other recording.
    page.keyboard.press("Control+z")
    wait_for(page, f"() => window.hitabStats.session.counts.total === {before['total']}")
    assert stats(page)["session"]["mode"] == "testing"
    # Saved, the automaton is listed, and the message says so where the demonstrator clicked.
    page.click("#save")
    page.wait_for_selector("#library td:text-is('take-over')")
    assert "saved take-over v1" in page.inner_text("#savemsg")
    # A new session: saving it with no example is refused, with the session's own message.
    new_behavior(page, "servo", "nothing-yet", STATES, "ball-x")
    page.click("#save")
    wait_for(page, "() => document.getElementById('savemsg').textContent !== ''")
    assert "nothing to save" in page.inner_text("#savemsg")
    assert page.get_attribute("#savemsg", "class") == "msg error"
    names = page.eval_on_selector_all(
        "#library tr td:first-child", "(td) => td.map((t) => t.textContent)"
    )
    assert names == ["take-over"]
