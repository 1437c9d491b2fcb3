"""Tables 3.1-3.3: the published grids as decoded, the symbols and agreement by hand, and a
seeded smoke run of the whole report at a tiny size."""

from __future__ import annotations

import csv
import gzip
import json
from pathlib import Path

import numpy as np
import pytest

from hitab.experiments.prior import Options
from hitab.experiments.prior.cto import (
    SPEEDS,
    TABLES,
    Variant,
    agreement,
    cells,
    published,
    run,
    symbol,
)
from hitab.prior.cto import Setup

pytestmark = pytest.mark.slow  # a whole report at a tiny size: a few minutes


def test_the_published_grids_as_decoded() -> None:
    t1, t2, t3 = TABLES["3.1"], TABLES["3.2"], TABLES["3.3"]
    assert all(
        len(v) == 5 and set(v) <= set("<=>") for t in TABLES.values() for v in t.published.values()
    )
    assert t1.published[(20, 25.0)] == "<<==="
    assert t1.published[(10, 5.0)] == "<>>>>"
    assert t2.published[(5, 25.0)] == ">>==="
    assert t3.published[(10, 10.0)] == "<===>"
    # Line 518: K-means still superior at the highest speed, 10 cells of 15.
    assert [published(t3, c) for c in cells() if c[2] == SPEEDS[-1]].count(">") == 10


def test_symbols_and_agreement_by_hand() -> None:
    hi, lo = np.array([10.0, 10.2, 9.9, 10.1]), np.array([5.0, 5.1, 4.9, 5.2])
    assert symbol(hi, lo)[0] == ">"
    assert symbol(lo, hi)[0] == "<"
    assert symbol(hi, hi + 1e-3 * np.array([1, -1, 1, -1]))[0] == "="
    t = TABLES["3.1"]
    ours = {c: (published(t, c), 0.0) for c in cells()}
    assert agreement(t, ours).same == 75
    flip = {">": "<", "<": ">", "=": "="}
    opposite = {c: (flip[published(t, c)], 0.0) for c in cells()}
    ag = agreement(t, opposite)
    n_eq = sum(1 for c in cells() if published(t, c) == "=")
    assert (ag.same, ag.opposite) == (n_eq, 75 - n_eq)
    flat = {c: ("=", 1.0) for c in cells()}
    ag = agreement(t, flat)
    assert (ag.same, ag.we_equal, ag.we_differ) == (n_eq, 75 - n_eq, 0)


TINY = Setup(observers=4, targets=6, field=40.0, steps=30, subset_size=2, iterations=20)
VARIANTS = (
    Variant("default", "tiny", TINY, "a smoke test"),
    Variant("box-on-observer", "box on the observer", TINY.replace(box_on_candidate=False), "x"),
)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Path], list[str]]:
    out = tmp_path_factory.mktemp("cto")
    lines: list[str] = []
    opts = Options(
        out=out,
        runs=3,
        seed=4,
        command="hitab experiment prior --table 3.1 ...",
        progress=lines.append,
    )
    written = run(["3.1", "3.2", "3.3"], opts, variants=VARIANTS, subset_sizes=(1, 2, 4))
    return out, written, lines


def test_the_report_is_written(report: tuple[Path, list[Path], list[str]]) -> None:
    out, written, lines = report
    text = (out / "prior-cto.md").read_text()
    for i in ("3.1", "3.2", "3.3"):
        assert f"## Table {i}" in text
    assert "### Our choices (the text does not give them)" in text
    assert "## Sensitivity to our choices" in text
    assert "## Decentralisation" in text
    assert text.count(" of 75** cells agree") == 3
    assert {p.name for p in written} >= {
        "prior-cto.md",
        "means.png",
        "subsets.png",
        "runs.csv.gz",
        "summary.json",
    }
    # The variant is set beside the main grid cut to its runs.
    assert "| tiny* | the first runs only | 2 |" in text
    assert "| box on the observer | x | 2 |" in text
    # K-means does not depend on the mutation box: the variant reuses the main runs.
    assert any("kmeans: the runs of default" in line for line in lines)
    assert any(line.startswith("cto default hill-climbing update rate 5") for line in lines)


def test_the_summary_and_the_runs_agree_with_the_report(
    report: tuple[Path, list[Path], list[str]],
) -> None:
    out, _, _ = report
    summary = json.loads((out / "prior-cto" / "summary.json").read_text())
    text = (out / "prior-cto.md").read_text()
    for i in ("3.1", "3.2", "3.3"):
        s = summary["tables"][i]["default"]
        assert s["same"] + s["opposite"] + s["we_equal"] + s["we_differ"] == 75
        assert f"**{s['same']} of 75** cells agree" in text
    with gzip.open(out / "prior-cto" / "runs.csv.gz", "rt") as fh:
        rows = list(csv.DictReader(fh))
    grid_rows = [r for r in rows if not r["variant"].startswith("subset")]
    # default: 3 planners at 3 runs; the box variant: hill-climbing and combination only
    # (K-means shared), at half the runs (at least 2)
    assert len(grid_rows) == 3 * 75 * 3 + 2 * 75 * 2
    assert summary["variant_runs"] == 2
    assert len(rows) - len(grid_rows) == 3 * 3 * 3  # 3 planners x 3 subset sizes x 3 runs


def test_a_second_run_gives_the_same_grids(
    report: tuple[Path, list[Path], list[str]], tmp_path: Path
) -> None:
    out, _, _ = report
    run(["3.1"], Options(out=tmp_path, runs=3, seed=4), variants=VARIANTS[:1], subset_sizes=())
    a = json.loads((out / "prior-cto" / "summary.json").read_text())["tables"]["3.1"]["default"]
    b = json.loads((tmp_path / "prior-cto" / "summary.json").read_text())["tables"]["3.1"]
    assert a["grid"] == b["default"]["grid"]


def test_the_written_paragraph_is_printed_only_under_the_committed_run() -> None:
    from hitab.experiments.prior import cto_report
    from hitab.experiments.prior.cto import Measured
    from hitab.experiments.prior.cto_discussion import RUN

    seed, runs = RUN
    assert cto_report._discussion(Measured(runs, seed))[0].startswith("**What explains it")
    assert cto_report._discussion(Measured(runs, seed + 1)) == []
    assert cto_report._discussion(Measured(runs + 1, seed)) == []
