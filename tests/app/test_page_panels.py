"""The panels follow the session, and the examples list can be read and edited."""

from __future__ import annotations

from typing import Any

from conftest import LiveServer, new_behavior, open_trainer, press_state, stats, wait_for


def library_names(page: Any) -> list[str]:
    names: list[str] = page.eval_on_selector_all(
        "#library tr", "(rows) => rows.slice(1).map((r) => r.cells[0].textContent)"
    )
    return [n for n in names if not n.startswith("nothing saved")]


def test_panels_follow_the_session_and_a_session_can_be_reopened(
    live_server: LiveServer, page: Any
) -> None:
    """The library used to list the old world's behaviors until a reload, the status line kept
    old errors after successes, the save-name box kept the previous name, and there was no list
    of sessions to return to."""
    open_trainer(page, live_server)
    first = stats(page)["session"]
    assert first["world"] == "testbed"
    page.focus("#world")
    press_state(page, "1", first["states"][1]["name"])
    page.fill("#savename", "tb-one")
    page.click("#save")
    page.wait_for_selector("#library td:text-is('tb-one')")
    # A new session of another world: its own library at once, its own name in the save box.
    new_behavior(page, "servo", "servo-two", "left: turn-left\nright: turn-right", "ball-x")
    wait_for(
        page,
        "() => !document.querySelector('#library td') || "
        "![...document.querySelectorAll('#library td')].some((td) => td.textContent === 'tb-one')",
    )
    assert "tb-one" not in library_names(page)
    assert page.input_value("#savename") == "servo-two"
    # An error, then a success: the status line no longer shows the error.
    page.click("#save")  # nothing demonstrated yet: refused
    wait_for(page, "() => document.getElementById('status').className === 'error'")
    assert "nothing to save" in page.inner_text("#status")
    page.focus("#world")
    press_state(page, "1", "left")
    wait_for(page, "() => document.getElementById('status').className !== 'error'")
    assert "nothing to save" not in page.inner_text("#status")
    # The list of sessions: the first one is there, and opening it brings it back as it was.
    page.click("#sessionsbox summary")
    page.wait_for_selector(f"#sessions li[data-id='{first['id']}'] button")
    items = page.eval_on_selector_all("#sessions li", "(li) => li.map((l) => l.textContent)")
    assert any("servo-two" in t and "open now" in t for t in items)
    assert any(first["name"] in t and "testbed" in t and "2 examples" in t for t in items)
    page.click(f"#sessions li[data-id='{first['id']}'] button")
    wait_for(page, f"() => window.hitabStats.session.id === {first['id']}")
    back = stats(page)["session"]
    assert back["world"] == "testbed"
    assert back["counts"]["total"] == 2
    page.wait_for_selector("#library td:text-is('tb-one')")
    assert page.input_value("#savename") == first["name"]


def test_examples_list_numbers_scroll_and_legend(live_server: LiveServer, page: Any) -> None:
    """Numbers of three digits were clipped, the list jumped to the bottom after a delete, and
    nothing explained the grey (default) rows."""
    open_trainer(page, live_server)
    page.focus("#world")
    session = stats(page)["session"]
    press_state(page, "1", session["states"][1]["name"])
    for _ in range(118):  # explicit "keep doing this" examples: 120 in all
        page.keyboard.press("k")
    wait_for(page, "() => window.hitabStats.session.counts.total === 120", timeout=60_000)
    # Scrolled to the middle, a delete leaves the list where it was.
    top = page.evaluate(
        "() => { const l = document.getElementById('examples');"
        " l.scrollTop = Math.floor(l.scrollHeight / 2); return l.scrollTop; }"
    )
    # The delete button of the first row in view.
    page.evaluate(
        """() => { const l = document.getElementById('examples');
          const box = l.getBoundingClientRect();
          const li = [...l.children].find((c) => c.getBoundingClientRect().top >= box.top + 5);
          li.querySelector('button').click(); }"""
    )
    wait_for(page, "() => window.hitabStats.session.counts.total === 119")
    after = page.evaluate("() => document.getElementById('examples').scrollTop")
    assert abs(after - top) <= 20, f"the list moved from {top} to {after}"
    # Every number is shown whole, inside the list.
    clipped = page.eval_on_selector_all(
        "#examples li .num",
        """(nums) => {
          const box = document.getElementById('examples').getBoundingClientRect();
          return nums.filter((n) => {
            const r = n.getBoundingClientRect();
            return n.scrollWidth > n.clientWidth + 1 || r.left < box.left - 0.5;
          }).map((n) => n.textContent);
        }""",
    )
    assert clipped == []
    assert page.inner_text("#examples li:nth-child(119) .num") == "119"
    # Grey rows are explained, and they are the defaults.
    legend = page.inner_text("#exlegend")
    assert "grey" in legend
    assert "default" in legend
    classes = page.eval_on_selector_all("#examples li", "(li) => li.map((l) => l.className)")
    assert classes[:2] == ["provided", "default"]
