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
    # The stored runs of a named code version make the report again, running nothing.
    from hitab.errors import HitabError
    from hitab.experiments.runstore import code_digest

    lines.clear()
    kwargs = {"runs": 2, "steps": 40, "workers": 1, "out_dir": tmp_path, "variants": variants}
    run_ablation(["exp2"], **kwargs, log=lines.append, code=code_digest())  # type: ignore[arg-type]
    assert any("8 runs, 8 loaded" in line for line in lines), lines
    assert not any("ablation: run" in line for line in lines)
    rows = json.loads((tmp_path / "foraging-ablation" / "ablation.json").read_text())["rows"]
    assert rows[0]["code"] == code_digest()[:12]
    totals = {t: sum(n) for t, n in ((t, d.values()) for t, d in rows[0]["by_need"].items())}
    assert totals == pytest.approx(rows[0]["means"])
    with pytest.raises(HitabError, match="8 of 8 runs are not in"):
        run_ablation(["exp2"], **kwargs, log=lines.append, code="0" * 64)  # type: ignore[arg-type]
    with pytest.raises(HitabError, match="64 hexadecimal"):
        run_ablation(["exp2"], **kwargs, log=lines.append, code="abc")  # type: ignore[arg-type]


def test_an_ablation_of_one_setup_keeps_the_others_rows(tmp_path: Path) -> None:
    """Rows of setups not run again are kept, each with its own sizes; render rewrites the md."""
    from hitab.experiments.foraging.ablation import _merge, render

    folder = tmp_path / "foraging-ablation"
    folder.mkdir()
    old_row = {
        "variant": "v",
        "design": "d",
        "setup": "exp2",
        "field": "exp2",
        "means": {},
        "half_widths": {},
        "tests": [],
    }
    (folder / "ablation.json").write_text(
        json.dumps(
            {
                "runs": 10,
                "steps": 100,
                "seed": 0,
                "train_seed": 0,
                "seconds": 1.0,
                "loaded_runs": 0,
                "sample_counts": {"d": {}},
                "rows": [old_row],
            }
        )
    )
    new_row = {
        **old_row,
        "setup": "exp1",
        "field": "exp1",
        "runs": 3,
        "steps": 50,
        "seed": 0,
        "code": "abc",
    }
    meta = {"train_seed": 0, "seconds": 2.0, "loaded_runs": 0, "sample_counts": {"e": {}}}
    merged_meta, rows = _merge(folder / "ablation.json", meta, [new_row])
    assert [r["setup"] for r in rows] == ["exp1", "exp2"]
    assert rows[1]["runs"] == 10
    assert rows[1]["steps"] == 100
    assert set(merged_meta["sample_counts"]) == {"d", "e"}
    (folder / "ablation.json").write_text(json.dumps({**merged_meta, "rows": rows}))
    text = render(tmp_path).read_text()
    assert (
        "3 runs of 50 steps per treatment and variant, world seeds from 0, code digest `abc`"
        in text
    )
    assert "10 runs of 100 steps per treatment and variant, world seeds from 0." in text


def test_a_damaged_ablation_file_is_refused(tmp_path: Path) -> None:
    from hitab.errors import HitabError
    from hitab.experiments.foraging.ablation import _merge, render

    bad = tmp_path / "ablation.json"
    bad.write_text("{not json")
    with pytest.raises(HitabError, match="not an ablation"):
        _merge(bad, {"sample_counts": {}}, [])
    with pytest.raises(HitabError, match="no ablation to render"):
        render(tmp_path)
