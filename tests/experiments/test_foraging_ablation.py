"""The foraging ablation: every variant runs, verdicts are read against the claims."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hitab.domains.foraging.design import Design
from hitab.errors import HitabError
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
    """A variant per reading of every option of the design and of the world rules, one factor
    at a time from the default, plus the combination without deadlocks."""
    from hitab.domains.foraging.design import GATHER, HELP, UNTIL
    from hitab.domains.foraging.rules import PULL, RADIUS, Rules
    from hitab.experiments.foraging.ablation import NO_DEADLOCK, variants_named

    designs = {v.design for v in VARIANTS}
    assert designs >= {Design(), Design("join"), Design(help="lacking"), Design("join", "lacking")}
    assert VARIANTS[0].design == Design()
    assert VARIANTS[0].rules == Rules()
    fields = {f for v in VARIANTS for _, f in v.fields}
    assert fields == {"exp1-mixed", "exp3-square"}
    one_factor = [v for v in VARIANTS if v.reading.count("=") == 1]
    options = {v.reading.split("=")[0]: set() for v in one_factor}
    for v in one_factor:
        options[v.reading.split("=")[0]].add(v.reading.split("=")[1])
    assert options["gather"] == set(GATHER[1:])
    assert options["help"] == set(HELP[1:])
    assert options["radius"] == set(RADIUS[1:])
    assert options["pull"] == set(PULL[1:])
    assert set(UNTIL[1:]) < options["until"]  # and a timeout
    assert options["leave"]
    assert NO_DEADLOCK.rules.leave > 0
    assert NO_DEADLOCK in VARIANTS
    assert NO_DEADLOCK.design.gather == "join"  # the combination of what removes a deadlock
    chosen = variants_named(["leave=1000", "default"])
    assert [v.name for v in chosen] == ["default", "leave=1000"]
    with pytest.raises(HitabError, match="unknown variant"):
        variants_named(["sideways"])


def test_bonferroni_across_the_table() -> None:
    """The summary table corrects every raw p by the number of tests in the whole table."""
    from hitab.experiments.foraging.analysis import table_tests

    def row(variant: str, setup: str, p: float, diff: float) -> dict[str, object]:
        return {"variant": variant, "setup": setup, "tests": [{"diff": diff, "p": p}]}

    rows = [row("a", "exp2", 0.01, -3.0), row("b", "exp2", 0.02, 4.0), row("a", "exp3", 0.2, 1.0)]
    rows.append({"variant": "old", "setup": "exp2", "tests": [{"verdict": "agrees"}]})  # no p
    table = table_tests(rows)
    assert set(table) == {("a", "exp2", 0), ("b", "exp2", 0), ("a", "exp3", 0)}
    assert table[("a", "exp2", 0)]["p_table"] == pytest.approx(0.03)
    assert table[("a", "exp2", 0)]["verdict"] == "opposite"
    assert table[("b", "exp2", 0)]["verdict"] == "not significant"  # 0.06 after correction
    assert table[("a", "exp3", 0)]["p_table"] == pytest.approx(0.6)


def test_ablation_smoke(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Two variants of exp2, tiny runs: a report with a row per variant; a rerun loads all."""
    from hitab.domains.foraging import training

    real = training.train_behaviors
    monkeypatch.setattr(
        training, "train_behaviors", lambda seed, design=None: real(seed, 0.1, design)
    )
    from hitab.domains.foraging.rules import Rules

    variants = (
        Variant("default", Design()),
        Variant("join", Design("join", "lacking")),
        Variant("leave=3", Design(), rules=Rules(leave=3)),
    )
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
    assert "| default | 2 (short) |" in text
    assert "| join | 2 (short) |" in text
    assert "| leave=3 | 2 (short) |" in text
    assert "two levels significantly better" in text
    assert "3 tests, Bonferroni across this table" in text
    assert "| leave=3 | `gather=goto,help=any` | `radius=0.6sqrt,leave=3,pull=mean` |" in text
    data = json.loads((tmp_path / "foraging-ablation" / "ablation.json").read_text())
    assert [r["design"] for r in data["rows"]] == [v.design.label for v in variants]
    assert data["rows"][2]["rules"] == "radius=0.6sqrt,leave=3,pull=mean"
    assert sum("ablation: run" in line for line in lines) == 3 * 2 * 2
    # The behaviors were trained once per design and kept; the next call reuses them.
    assert (tmp_path / "foraging-ablation" / "behaviors.json").exists()
    assert (tmp_path / "foraging-ablation" / "behaviors.gather-join_help-lacking.json").exists()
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
    assert any("12 runs, 12 loaded" in line for line in lines), lines
    assert sum("reusing the trained behaviors" in line for line in lines) == 2
    assert not any("training the behaviors" in line for line in lines)
    # The stored runs of a named code version make the report again, running nothing.
    from hitab.experiments.runstore import code_digest

    lines.clear()
    kwargs = {"runs": 2, "steps": 40, "workers": 1, "out_dir": tmp_path, "variants": variants}
    run_ablation(["exp2"], **kwargs, log=lines.append, code=code_digest())  # type: ignore[arg-type]
    assert any("12 runs, 12 loaded" in line for line in lines), lines
    assert not any("ablation: run" in line for line in lines)
    rows = json.loads((tmp_path / "foraging-ablation" / "ablation.json").read_text())["rows"]
    assert rows[0]["code"] == code_digest()[:12]
    totals = {t: sum(n) for t, n in ((t, d.values()) for t, d in rows[0]["by_need"].items())}
    assert totals == pytest.approx(rows[0]["means"])
    with pytest.raises(HitabError, match="12 of 12 runs are not in"):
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


def test_full_experiments_stand_in_the_ablation_with_all_their_runs(tmp_path: Path) -> None:
    """A reading run at full length replaces the ablation's row of that reading when it has
    more runs; a new ablation row replaces an old one of the same reading."""
    from hitab.experiments.foraging.ablation import _merge

    def row(variant: str, runs: int, design: str = "gather=goto,help=any") -> dict[str, object]:
        return {"variant": variant, "design": design, "setup": "exp2", "field": "exp2",
                "runs": runs, "tests": []}  # fmt: skip

    path = tmp_path / "ablation.json"
    old = [
        row("default (the text's reading)", 10),
        row("legacy: old name", 10, "gather=join,help=lacking"),
    ]
    path.write_text(json.dumps({"rows": old, "sample_counts": {}}))
    meta = {"sample_counts": {}}
    _, rows = _merge(path, meta, [row("default", 30)], [row("default", 100)])
    assert [(r["variant"], r["runs"]) for r in rows] == [("default", 100), ("legacy", 10)]
    _, rows = _merge(path, meta, [row("default", 30)], [row("default", 20)])
    assert [(r["variant"], r["runs"]) for r in rows] == [("default", 30), ("legacy", 10)]


def test_a_damaged_ablation_file_is_refused(tmp_path: Path) -> None:
    from hitab.experiments.foraging.ablation import _merge, render

    bad = tmp_path / "ablation.json"
    bad.write_text("{not json")
    with pytest.raises(HitabError, match="not an ablation"):
        _merge(bad, {"sample_counts": {}}, [])
    with pytest.raises(HitabError, match="no ablation to render"):
        render(tmp_path)


def test_rows_short_of_the_ablations_runs_are_marked(tmp_path: Path) -> None:
    """A row of fewer than ABLATION_RUNS runs says *short* in both tables of the ablation and
    in the main report's ablation column; a row of ABLATION_RUNS does not."""
    from hitab.experiments.foraging.ablation import to_markdown
    from hitab.experiments.foraging.report import _ablation_verdicts
    from hitab.experiments.foraging.setups import ABLATION_RUNS

    def row(variant: str, runs: int) -> dict[str, object]:
        test = {"a": "two", "b": "one", "diff": -5.0, "p": 0.001, "p_bonferroni": 0.001,
                "verdict": "opposite"}  # fmt: skip
        return {"variant": variant, "design": "gather=goto,help=any", "setup": "exp2",
                "field": "exp2", "runs": runs, "steps": 100, "seed": 0, "code": "abc",
                "means": {"one": 10.0, "two": 5.0}, "half_widths": {"one": 1.0, "two": 1.0},
                "tests": [test]}  # fmt: skip

    rows = [row("default", ABLATION_RUNS), row("leave=1000", ABLATION_RUNS - 21)]
    meta = {"train_seed": 0, "seconds": 1.0, "loaded_runs": 0, "sample_counts": {}}
    text = "\n".join(to_markdown(meta, rows))
    assert f"| leave=1000 | {ABLATION_RUNS - 21} (short) |" in text
    assert f"| default | {ABLATION_RUNS} |" in text
    assert f"({ABLATION_RUNS - 21} (short) runs)" in text
    assert f"({ABLATION_RUNS} runs)" in text
    path = tmp_path / "ablation.json"
    path.write_text(json.dumps({**meta, "rows": rows}))
    verdicts, damage = _ablation_verdicts(path)
    assert damage == ""
    assert verdicts[("exp2", 0)] == [
        ("default", "opposite"),
        (f"leave=1000 ({ABLATION_RUNS - 21} runs, short)", "opposite"),
    ]
