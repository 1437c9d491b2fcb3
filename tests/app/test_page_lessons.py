"""The page lists the world's curriculum lessons and teaches one into the library."""

from __future__ import annotations

from typing import Any

from conftest import LiveServer, new_behavior, open_trainer, wait_for


def test_the_page_teaches_a_lesson_of_the_worlds_curriculum(
    live_server: LiveServer, page: Any
) -> None:
    open_trainer(page, live_server)
    assert page.is_hidden("#curriculum")  # the testbed has no curriculum
    new_behavior(page, "servo", "mine", "left: turn-left", "ball-x")
    page.wait_for_selector("#curriculum", state="visible")
    lessons = page.eval_on_selector_all("#lesson option", "(os) => os.map((o) => o.value)")
    assert lessons == ["servo", "servo-stateless", "approach-stop-flat", "approach-stop"]
    page.select_option("#lesson", "servo")
    page.click("#teach")
    page.wait_for_selector("#library td:text-is('servo')", timeout=120_000)
    wait_for(page, "() => document.getElementById('savemsg').textContent.startsWith('taught')")
    assert "taught servo v1: 23 samples, 12 provided" in page.inner_text("#savemsg")
