"""The page fits from 1024 x 700 up."""

from __future__ import annotations

from typing import Any

import pytest
from conftest import LiveServer, open_trainer, wait_for

FITS = """() => {
  const W = document.documentElement.clientWidth, H = window.innerHeight;
  const box = (id) => document.getElementById(id).getBoundingClientRect();
  const canvas = box('world'), right = box('right');
  const legend = document.getElementById('legend') ? box('legend') : { bottom: 0 };
  const panel = document.getElementById('right');
  return {
    sideways: document.documentElement.scrollWidth - W,
    rightCut: right.right - W,
    rightScrolls: panel.scrollWidth - panel.clientWidth,
    canvasBottom: canvas.bottom - H, legendBottom: legend.bottom - H,
    overlap: canvas.right - right.left, canvasSide: canvas.width, rightWidth: right.width,
  };
}"""


def fits(page: Any, size: tuple[int, int]) -> None:
    page.wait_for_timeout(200)  # a resize settles the canvas
    got = page.evaluate(FITS)
    assert got["sideways"] <= 0, got
    assert got["rightCut"] <= 0, got
    assert got["rightScrolls"] <= 0, got
    assert got["canvasBottom"] <= 0, got
    assert got["legendBottom"] <= 0, got
    assert got["overlap"] <= 0, got
    assert got["rightWidth"] >= 380, got
    assert got["canvasSide"] >= 0.5 * (size[1] - 100), got


@pytest.mark.parametrize("size", [(1024, 700), (1280, 800), (1920, 1080)])
def test_the_page_fits_the_window(
    live_server: LiveServer, browser: Any, size: tuple[int, int]
) -> None:
    context = browser.new_context(viewport={"width": size[0], "height": size[1]})
    page = context.new_page()
    try:
        open_trainer(page, live_server)
        wait_for(page, "() => window.hitabStats.lastFrame !== null")
        fits(page, size)
        page.click("#newbox summary")  # the widest panel open
        page.select_option("#nworld", "foraging")
        page.fill("#nstructure", "5x5")
        wait_for(page, "() => document.querySelector('#palette .chip') !== null")
        fits(page, size)
        for selector in ("#graph", "#examples", "#library", "#palette", "#nstates"):
            right = page.evaluate(
                f"() => document.querySelector({selector!r}).getBoundingClientRect().right"
            )
            assert right <= size[0], f"{selector} reaches x={right}"
    finally:
        context.close()
