"""The favors experiments: a seeded smoke run of the whole report at a tiny size, and the
measures the claims rest on."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hitab.experiments.prior import Options
from hitab.experiments.prior.favors import READINGS, Design, final, run, throughput, warmup
from hitab.prior.favors import FavorRuns, FavorSetup

pytestmark = pytest.mark.slow  # a whole report at a tiny size: a few minutes

TINY = Design(
    base=FavorSetup(agents=4, batch=10.0, arrival_gap=10.0),
    exp1_agents=(2, 5),
    exp1_queues=(2, 5),
    exp1_alphas=(-1.0, 0.0, 1.0),
    exp1_steps=2000,
    early=1000,
    exp2_agents=(2, 5),
    exp3_agents=6,
    exp3_noise=(0.25,),
    exp3_steps=3000,
    spike=(1000, 2000),
    exp4_betas=(2.0, 64.0),
    exp4_steps=1000,
    exp5_agents=5,
    exp5_shares=(0.0, 0.4),
    exp5_steps=2000,
    readings=READINGS[:1],
)


def test_the_measures_on_a_made_up_curve() -> None:
    s = FavorSetup(agents=2, steps=1000)
    # Two runs, ten windows of 100 steps; the agents complete 2 x (10, 20, ..., 100) tasks.
    done = np.tile(np.arange(1, 11) * 20, (2, 1))
    zeros = np.zeros_like(done)
    r = FavorRuns(s, 100, done, zeros, zeros, zeros)
    assert throughput(r).tolist() == [55.0, 55.0]
    assert final(r).tolist() == [100.0, 100.0]
    assert warmup(r, smooth=1) == 900  # the first window at 95 % of 100


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("favors")
    lines: list[str] = []
    run(["favors"], Options(out=out, runs=3, seed=1, progress=lines.append), design=TINY)
    assert any(line.startswith("favors 1 of ") for line in lines)
    return out


def test_the_report_marks_every_claim(report: Path) -> None:
    text = (report / "prior-favors.md").read_text()
    summary = json.loads((report / "prior-favors" / "summary.json").read_text())
    ours = summary["claims"]["ours"]
    assert len(ours) >= 14
    assert {c["experiment"] for c in ours} == {"1", "2", "3", "4", "5"}
    for c in ours:
        assert c["text"] in text
        assert c["verdict"] in (True, False, None)
    assert "round robin spikes" in text or "a spike in the curve" in text
    assert "### " + READINGS[0].label in text
    assert summary["tests"] > 10
    for name in ("exp1-10k", "exp1-50k", "exp2", "exp3", "exp4", "exp5", "readings"):
        assert (report / "prior-favors" / f"{name}.png").stat().st_size > 1000


def test_a_second_run_is_the_same(report: Path, tmp_path: Path) -> None:
    run(["favors"], Options(out=tmp_path, runs=3, seed=1), design=TINY)
    a = json.loads((report / "prior-favors" / "summary.json").read_text())["claims"]
    b = json.loads((tmp_path / "prior-favors" / "summary.json").read_text())["claims"]
    assert a == b


def test_the_written_paragraph_is_printed_only_under_the_committed_run() -> None:
    from hitab.experiments.prior import favors_report
    from hitab.experiments.prior.favors import Measured
    from hitab.experiments.prior.favors_discussion import RUN

    seed, runs = RUN
    assert favors_report._discussion(Measured(runs, seed))[0].startswith("**What explains it")
    assert favors_report._discussion(Measured(runs, seed + 1)) == []
