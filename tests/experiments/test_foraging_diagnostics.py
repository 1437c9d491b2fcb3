"""Foraging diagnostics: swaps replace exactly what they name; occupancy shares; the report."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.experiments.foraging import SETUPS
from hitab.experiments.foraging.diagnostics import (
    occupancy,
    run_diagnostics,
    summarise_swaps,
    swap_names,
    swap_task,
    swapped,
)
from hitab.learn.c45 import C45
from hitab.runtime.policies import HandCoded


def _world() -> Foraging:
    s = SETUPS["exp2"]
    return Foraging(s.agents, 3, size=s.size, boxes=s.boxes)


def _kinds(h: object, level: int, name: str) -> set[type]:
    rt = h.runtimes[level]  # type: ignore[attr-defined]
    return {
        type(c)
        for node in rt.program.nodes
        if node.automaton.name == name
        for c in node.classifiers
        if c is not None
    }


def test_swap_replaces_only_the_named_automaton(trained: ForagingBehaviors) -> None:
    d = trained.to_dict()
    h = swapped(_world(), "5x5", "goto", d)
    assert _kinds(h, 0, "goto") == {HandCoded}
    assert _kinds(h, 0, "wander") == {C45}
    assert _kinds(h, 1, "control-forage-1") == {C45}
    h = swapped(_world(), "5x5", "control-forage-N", d)
    assert _kinds(h, 2, "control-forage-2") == {HandCoded}
    assert _kinds(h, 1, "control-forage-1") == {C45}
    assert _kinds(h, 0, "goto") == {C45}


def test_swap_trained_and_hand_coded_are_the_plain_teams(trained: ForagingBehaviors) -> None:
    d = trained.to_dict()
    for label, behaviors in (("trained", trained), ("hand-coded", hand_coded_behaviors())):
        w = _world()
        build_hierarchy(w, behaviors, (5,)).run(400)
        assert swap_task("exp2", "5", label, d, steps=400, seed=3) == (label, 3, w.collected)


def test_bad_swap_is_a_clear_error(trained: ForagingBehaviors) -> None:
    assert "join" not in swap_names("flat")  # independent agents never run it
    assert swap_names("5x5")[-2:] == ["control-forage-1", "control-forage-N"]
    with pytest.raises(HitabError, match="cannot swap 'join' in structure 'flat'"):
        swap_task("exp1", "flat", "join", trained.to_dict(), steps=1, seed=0)


def test_occupancy_shares(trained: ForagingBehaviors) -> None:
    o = occupancy("exp2", "5x5", "hand-coded", None, steps=600, seed=1, every=50)
    assert o.times == list(range(50, 601, 50))
    for name in ("commanded", "gathering", "holding", "waiting"):
        values = np.array(getattr(o, name))
        assert values.shape == (12,)
        assert ((values >= 0) & (values <= 1)).all()
    assert all(w <= h for w, h in zip(o.waiting, o.holding, strict=True))
    assert max(o.gathering) > 0  # the default design gathers with goto, and that is counted
    flat = occupancy("exp1", "flat", "trained", trained.to_dict(), steps=100, seed=1, every=50)
    assert flat.commanded == [0.0, 0.0]
    assert flat.gathering == [0.0, 0.0]
    with pytest.raises(HitabError, match="trained behaviors are needed"):
        occupancy("exp1", "flat", "trained", None, steps=1, seed=0, every=1)


def test_swap_statistics_on_known_numbers() -> None:
    rows = summarise_swaps(
        [("trained", 0, 10), ("trained", 1, 12), ("wander", 0, 20), ("wander", 1, 22)],
        ["trained", "wander"],
    )
    assert [r.swap for r in rows] == ["trained", "wander"]
    assert rows[0].mean == 11.0
    assert rows[0].p_adjusted == 1.0
    assert rows[1].t == pytest.approx(10.0 / np.sqrt(2 * 2.0 / 2))
    assert rows[1].p_adjusted < 0.05


def test_report_is_written(trained: ForagingBehaviors, tmp_path: Path) -> None:
    file = tmp_path / "behaviors.json"
    file.write_text(json.dumps(trained.to_dict()))
    report = run_diagnostics(
        behaviors=file,
        out_dir=tmp_path,
        occupancy_steps=40,
        swap_steps=40,
        seeds=2,
        workers=1,
    )
    text = report.read_text()
    assert "| 5x5x5x5 | hand-coded |" in text
    assert "| trained, hand-coded wander |" in text
    data = json.loads((tmp_path / "foraging" / "diagnostics.json").read_text())
    assert len(data["occupancy"]) == 3
    assert next(r["swap"] for r in data["swaps"]) == "trained"


def test_cli_command_writes_the_report(trained: ForagingBehaviors, tmp_path: Path) -> None:
    """`hitab experiment foraging-diagnostics` passes its options on by name."""
    from typer.testing import CliRunner

    from hitab.cli import app

    file = tmp_path / "behaviors.json"
    file.write_text(json.dumps(trained.to_dict()))
    args = ["experiment", "foraging-diagnostics", "--behaviors", str(file), "--out", str(tmp_path)]
    args += ["--occupancy-steps", "30", "--swap-steps", "30", "--seeds", "1", "--workers", "1"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "foraging-diagnostics.md").exists()
    data = json.loads((tmp_path / "foraging" / "diagnostics.json").read_text())
    assert {r["swap"] for r in data["swaps"]} >= {"trained"}


def test_stranded_holders_are_seen_while_their_team_waits() -> None:
    """Two holders of a group at two heavy boxes under ``gather=goto``: the one away from the
    gathering is stranded and the gathering waits for it; the counts of the occupancy rows."""
    from hitab.domains.foraging.design import Design
    from hitab.experiments.foraging.occupancy import _gathering, _stranded

    w = Foraging(5, 0, size=(80.0, 80.0), boxes=(5, 5))
    w.place("box", 0, 15.0, 15.0)
    w.place("box", 1, 65.0, 65.0)
    w.place("agent", 0, 15.0, 17.0)
    w.place("agent", 1, 65.0, 67.0)
    Foraging.VOCABULARY.behaviors["grab-box"].step(w, np.array([0, 1]), ())
    h = build_hierarchy(w, hand_coded_behaviors(Design(gather="goto")), (5,))
    h.run(20)
    ((level, gathering),) = _gathering(h)
    assert (level, gathering.tolist()) == (1, [0])
    started: dict[tuple[int, int], int] = {}
    lasted: list[int] = []
    assert _stranded(h, w, w.waiting(), started, lasted, 20) == (1, True)
    assert started == {(1, 0): 20}
    w.place("box", 0, 40.0, 60.0)  # the boxes are taken away: nobody holds, the team forages
    w.place("box", 1, 60.0, 40.0)
    h.run(2)
    assert _stranded(h, w, w.waiting(), started, lasted, 30) == (0, False)
    assert lasted == [10]


def test_occupancy_under_two_readings_and_kept_swaps(
    trained: ForagingBehaviors, tmp_path: Path
) -> None:
    file = tmp_path / "behaviors.json"
    file.write_text(json.dumps(trained.to_dict()))
    kwargs = {"behaviors": file, "out_dir": tmp_path, "workers": 1, "seeds": 1}
    run_diagnostics(**kwargs, occupancy_steps=40, swap_steps=40)  # type: ignore[arg-type]
    report = run_diagnostics(
        **kwargs,  # type: ignore[arg-type]
        occupancy_steps=300,
        occupancy_setups="exp2",
        occupancy_seeds=2,
        rules="leave=3",
        swaps=False,
    )
    text = report.read_text()
    assert "## Occupancy in exp2" in text
    assert "| 5x5 | trained | default | 2 |" in text
    assert "| 5 | trained | leave=3 | 2 |" in text
    assert "| trained, hand-coded wander |" in text  # the swaps of the first call, kept
    assert "the swaps were kept from the previous report" in text
    data = json.loads((tmp_path / "foraging" / "diagnostics.json").read_text())
    assert len(data["occupancy"]) == 2 * 2 * 2
    o = data["occupancy"][0]
    assert set(o["holding_by_need"]) == {"5", "25"}
    assert len(o["stalled"]) == len(o["stranded"]) == len(o["times"]) == 300
    assert sum(o["by_need"].values()) == o["collected"][-1]
    # A second reading of another design, from its own behaviors file.
    from hitab.domains.foraging.design import Design

    join = ForagingBehaviors(
        trained.agents, trained.level1, trained.upper, trained.counts, False, Design("join")
    )
    other = tmp_path / "join.json"
    other.write_text(json.dumps(join.to_dict()))
    text = run_diagnostics(
        **kwargs,  # type: ignore[arg-type]
        occupancy_steps=50,
        occupancy_setups="exp2",
        rules="leave=3",
        reading_behaviors=other,
        swaps=False,
    ).read_text()
    assert "| 5x5 | trained | gather=join,leave=3 | 1 |" in text
