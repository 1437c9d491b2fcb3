"""The canvas shows what a demonstrator needs, for any registered world."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from conftest import LiveServer, new_behavior, open_trainer, press_state, stats, wait_for

from hitab.domains import register, unregister

PLUGIN = Path(__file__).resolve().parents[1] / "domains" / "plugin"

SERVO = "left: turn-left\nright: turn-right\nahead: walk-forward"


def pixel(page: Any, x: float, y: float) -> list[int]:
    """The canvas's colour at CSS pixel (x, y), as [r, g, b]."""
    out: list[int] = page.evaluate(
        """([x, y]) => { const c = document.getElementById('world');
          const k = c.width / c.getBoundingClientRect().width;
          return [...c.getContext('2d').getImageData(Math.round(x * k), Math.round(y * k), 1, 1)
            .data].slice(0, 3); }""",
        [x, y],
    )
    return out


def legend(page: Any) -> dict[str, list[int]]:
    """Each legend entry's label and swatch colour."""
    out: dict[str, list[int]] = page.eval_on_selector_all(
        "#legend .entry[data-label]",
        """(es) => Object.fromEntries(es.map((e) => [e.dataset.label,
          getComputedStyle(e.querySelector('.swatch')).backgroundColor
            .match(/\\d+/g).slice(0, 3).map(Number)]))""",
    )
    return out


def agent_xy(page: Any, i: int) -> tuple[float, float]:
    """Where the page drew agent ``i``, in CSS pixels of the canvas."""
    xy: list[float] = page.evaluate(f"() => window.hitabView.agentAt({i})")
    return xy[0], xy[1]


def test_agents_are_oriented_coloured_by_state_with_legend_halo_cones_and_success(
    live_server: LiveServer, page: Any
) -> None:
    """Agents used to be 3-pixel strokes coloured by state with no legend; the servo robot had
    no camera cone; overlapping agents could not be told apart; nothing marked success."""
    open_trainer(page, live_server)
    # Four robots: robot 3 starts where robot 0 does (poses repeat every three robots).
    new_behavior(page, "servo", "servo-look", SERVO, "ball-x\nball-visible", agents=4)
    page.focus("#world")  # keys go to the trainer, not a form field
    press_state(page, "1", "left")
    wait_for(page, "() => window.hitabStats.drawn.legend.includes('left')")
    drawn = stats(page)["drawn"]
    assert drawn["agents"] == 4
    assert drawn["shape"] == "oriented"
    assert drawn["cones"] == 4  # the world declares a camera
    assert drawn["halos"] == 1  # the trainee
    assert drawn["badges"] >= 1  # robots 0 and 3 on one spot
    # The legend names every state shown, and each agent is drawn in its state's colour.
    colours = legend(page)
    assert set(colours) == {"left", "start"}
    assert page.locator("#legend .entry[data-label='start'] .count").inner_text() == "3"
    for i, state in ((0, "left"), (1, "start")):
        x, y = agent_xy(page, i)
        got = pixel(page, x, y)
        assert all(abs(a - b) <= 12 for a, b in zip(got, colours[state], strict=True)), (
            f"agent {i} is drawn {got}, its state {state} is {colours[state]} in the legend"
        )
    text = page.inner_text("#legend")
    assert "camera view: 60°" in text
    assert "within 15 cm of the ball: 0 of 4" in text
    assert "agents on one spot" in text
    # Clicking twice where two robots stand picks one, then the other.
    x, y = agent_xy(page, 0)
    box = page.locator("#world").bounding_box()
    page.mouse.click(box["x"] + x, box["y"] + y)
    wait_for(page, "() => window.hitabStats.lastFrame !== null")
    first = stats(page)["session"]["trainee"]
    page.mouse.click(box["x"] + x, box["y"] + y)
    wait_for(page, f"() => window.hitabStats.session.trainee !== {first}")
    assert {first, stats(page)["session"]["trainee"]} == {0, 3}
    # The world's own measure of success: drag a robot to the ball.
    x, y = agent_xy(page, 1)
    bx, by = page.evaluate("() => window.hitabView.toCanvas(0, 0)")
    page.mouse.move(box["x"] + x, box["y"] + y)
    page.mouse.down()
    page.mouse.move(box["x"] + bx - 4, box["y"] + by, steps=4)
    page.mouse.up()
    wait_for(page, "() => window.hitabStats.drawn.success === 1")
    assert "within 15 cm of the ball: 1 of 4" in page.inner_text("#legend")


@pytest.fixture
def tiny_domain() -> Iterator[None]:
    """The third-party plug-in of tests/domains/plugin, registered in this process."""
    sys.path.insert(0, str(PLUGIN))
    try:
        import tinyworld

        register(tinyworld.DOMAIN)
        yield
    finally:
        unregister("tiny")
        sys.path.remove(str(PLUGIN))
        sys.modules.pop("tinyworld", None)


def test_a_world_registered_by_another_package_is_drawn_too(
    tiny_domain: None, live_server: LiveServer, page: Any
) -> None:
    open_trainer(page, live_server)
    new_behavior(page, "tiny", "tiny-walk", "l: left\nr: right", "x", agents=3)
    page.focus("#world")
    press_state(page, "2", "r")
    wait_for(page, "() => window.hitabStats.drawn.legend.includes('r')")
    drawn = stats(page)["drawn"]
    assert drawn["agents"] == 3
    assert drawn["cones"] == 0  # tiny declares no camera
    assert set(legend(page)) == {"r", "start"}
    assert "camera" not in page.inner_text("#legend")
