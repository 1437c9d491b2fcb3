"""Docs and page agree: export downloads a file, the page says which
behaviors only controllers can use, and the form lists what the trainee may use at its level."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from conftest import LiveServer, new_behavior, open_trainer, press_state, wait_for

DOCS = Path(__file__).resolve().parents[2] / "docs" / "trainer.md"


def chips(page: Any, group: str) -> list[str]:
    """The palette items of the group whose title starts with ``group``."""
    out: list[str] = page.eval_on_selector_all(
        "#palette .pgroup",
        f"""(gs) => gs.filter((g) => g.querySelector('.ptitle').textContent.startsWith({group!r}))
          .flatMap((g) => [...g.querySelectorAll('.chip')].map((c) => c.textContent))""",
    )
    return out


def palette_for(page: Any, world: str, structure: str) -> None:
    # Emptied first, so that the wait below is for a palette asked for now: the one on show
    # may be of the same world and level but older than the library (the page asks again
    # 200 ms after a save).
    page.evaluate("() => document.getElementById('palette').replaceChildren()")
    page.select_option("#nworld", world)
    if page.is_enabled("#nstructure"):  # a world without controllers is flat, and says so
        page.fill("#nstructure", structure)
    level = 0 if structure == "flat" else len(structure.split("x"))
    who = f"a level-{level} controller" if level else "an agent"
    wait_for(
        page,
        "() => document.getElementById('palette').textContent"
        f".includes({f'What {who} of {world}'!r})",
    )


def test_export_downloads_a_file_and_the_palette_lists_what_the_trainee_may_use(
    live_server: LiveServer, page: Any
) -> None:
    open_trainer(page, live_server)
    new_behavior(page, "foraging", "to-box", "ahead: forward\nturn: rotate-left", "i-can-see-a-box")
    page.focus("#world")
    press_state(page, "1", "ahead")
    page.click("#save")
    page.wait_for_selector("#library td:text-is('to-box')")
    # Export is a download of the hitab.automaton/1 document, not JSON shown in a box.
    with page.expect_download() as got:
        page.click("#library button:text-is('export')")
    download = got.value
    assert download.suggested_filename == "to-box.json"
    doc = json.loads(Path(download.path()).read_text())
    assert doc["format"] == "hitab.automaton/1"
    assert page.locator("pre:has-text('hitab.automaton/1')").count() == 0
    # The palette of an agent: basic behaviors, the library with versions, features, targets,
    # and which built-in automata only controllers can use.
    page.click("#newbox summary")
    palette_for(page, "foraging", "flat")
    assert {"forward", "rotate-left", "grab-box once"} <= set(chips(page, "basic behaviors"))
    assert chips(page, "your automata") == ["to-box v1"]
    assert "distance-to(deposit)" in chips(page, "features")
    assert "deposit" in page.inner_text("#palette")
    note = page.inner_text("#palette .pnote")
    assert "usable only by controllers" in note
    assert "forage" in note
    # A level-1 controller: wrappers of the agents' behaviors, of the built-in (hand-coded)
    # automata and of the user's, with versions; controller features.
    palette_for(page, "foraging", "5")
    assert "forward" in chips(page, "wrappers of basic behaviors")
    assert "forage (agents')" in chips(page, "wrappers of built-in automata")
    assert chips(page, "wrappers of your automata") == ["to-box v1 (agents')"]
    assert "someone-needs-help" in chips(page, "controller features")
    assert page.locator("#palette .pnote").count() == 0
    # Clicking palette items writes the form's lines.
    page.fill("#nstates", "")
    page.fill("#nfeatures", "")
    page.click("#palette .chip[data-insert='forage']")
    page.click("#palette .chip[data-insert='someone-needs-help']")
    assert page.input_value("#nstates") == "forage: forage"
    assert page.input_value("#nfeatures") == "someone-needs-help"
    # Level 2: the level-1 controller automata built into the team are listed as such.
    palette_for(page, "foraging", "5x5")
    assert "control-forage-1 (level-1)" in chips(page, "wrappers of built-in automata")
    # A world without controllers: its palette is an agent's, with no controllers-only note.
    palette_for(page, "servo", "flat")
    assert set(chips(page, "basic behaviors")) == {
        "turn-left",
        "turn-right",
        "walk-forward",
        "stop",
    }
    assert page.locator("#palette .pnote").count() == 0


def test_the_docs_say_what_the_page_does() -> None:
    text = " ".join(DOCS.read_text().split())
    assert "hand-coded chapter-7 behaviors are usable only by controllers" in text
    assert "downloads it as a file" in text
    assert "*takes over* in one step" in text
    assert "the **palette** lists what the trainee may use at its level" in text
