"""The foraging ablation: every variant runs, verdicts are read against the claims."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hitab.domains.foraging.design import Design
from hitab.experiments.foraging.ablation import VARIANTS, Variant, run_ablation, verdict
from hitab.experiments.foraging.analysis import Test as WelchTest
from hitab.experiments.foraging.setups import Claim


def test_verdicts_read_the_claims() -> None:
    def t(diff: float, significant: bool) -> WelchTest:
        return WelchTest("a", "b", diff, 0.0, 0.01, 0.02, significant)

    a_sig, b_unknown = Claim("a", True), Claim("b", None)
    assert verdict(t(3.0, True), a_sig) == "agrees"
    assert verdict(t(-3.0, True), a_sig) == "opposite"
    assert verdict(t(3.0, False), a_sig) == "not significant"
    assert verdict(t(-1.0, False), b_unknown) == "agrees (direction)"
    assert verdict(t(1.0, False), b_unknown) == "not significant"
    assert verdict(t(1.0, True), b_unknown) == "opposite"


def test_variants_cover_every_option() -> None:
    designs = {v.design for v in VARIANTS}
    assert designs >= {Design(), Design("join"), Design(help="lacking"), Design("join", "lacking")}
    assert VARIANTS[0].design == Design()
    fields = {f for v in VARIANTS for _, f in v.fields}
    assert fields == {"exp1-mixed", "exp3-square"}


def test_ablation_smoke(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Two variants of exp2, tiny runs: a report with a row per variant; a rerun loads all."""
    from hitab.domains.foraging import training

    real = training.train_behaviors
    monkeypatch.setattr(
        training, "train_behaviors", lambda seed, design=None: real(seed, 0.1, design)
    )
    variants = (Variant("default", Design()), Variant("join", Design("join", "lacking")))
    lines: list[str] = []
    path = run_ablation(
        ["exp2"],
        runs=2,
        steps=40,
        workers=1,
        out_dir=tmp_path,
        variants=variants,
        log=lines.append,
    )
    text = path.read_text()
    assert "| default |" in text
    assert "| join |" in text
    assert "two levels significantly better" in text
    data = json.loads((tmp_path / "foraging-ablation" / "ablation.json").read_text())
    assert [r["design"] for r in data["rows"]] == [v.design.label for v in variants]
    assert sum("ablation: run" in line for line in lines) == 2 * 2 * 2
    lines.clear()
    run_ablation(
        ["exp2"],
        runs=2,
        steps=40,
        workers=1,
        out_dir=tmp_path,
        variants=variants,
        log=lines.append,
    )
    assert any("8 runs, 8 loaded" in line for line in lines), lines
