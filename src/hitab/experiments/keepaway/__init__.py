"""Keepaway 3 v 2 with behavior bootstrapping (dissertation chapter 6): trained, then measured.

Decompositions A and B (:mod:`hitab.domains.keepaway.teachers`) are trained by their scripted
demonstrators, the top levels by behavior bootstrapping (:mod:`hitab.domains.keepaway.training`),
and measured beside the keepaway framework's baselines with the takers at full and at 1/4
speed: mean possession time and passes per episode with 95 % intervals over 200 episodes (the
dissertation's count) and over 10,000, Welch's t-tests with Bonferroni's correction, the sample
counts beside Tables 6.1 and 6.2, a histogram of episode lengths, bootstrapping measured round
by round against the same number of examples recorded without it, and the ablations that
explain where the results differ from the dissertation's.

The package, by job: :mod:`~hitab.experiments.keepaway.design` (the cells, as data),
:mod:`~hitab.experiments.keepaway.run` (training and measuring),
:mod:`~hitab.experiments.keepaway.analysis` (statistics) and
:mod:`~hitab.experiments.keepaway.report` (the report); :func:`run_experiment` is the command
(``hitab experiment keepaway``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from hitab.errors import HitabError
from hitab.experiments.keepaway.design import (
    EPISODES,
    FULL,
    LONG_EPISODES,
    QUARTER,
    TEST_SEED,
)
from hitab.experiments.keepaway.report import report_markdown, write_report
from hitab.experiments.keepaway.run import (
    Behaviors,
    Measured,
    Result,
    measure_all,
    plan,
    train_all,
)


def run_experiment(
    *,
    episodes: int = EPISODES,
    long_episodes: int = LONG_EPISODES,
    long_quarter: int | None = None,
    seeds: int = 5,
    train_seed: int = 0,
    test_seed: int = TEST_SEED,
    workers: int = 2,
    behaviors: Path | None = None,
    out_dir: Path = Path("hitab-results"),
    command: str = "hitab experiment keepaway",
    console: Any = None,
) -> list[Path]:
    """Train (or load) the behaviors, measure every cell, write the report.

    Args:
        episodes: test episodes per cell.
        long_episodes: episodes per cell of the long version (0: none).
        long_quarter: episodes per cell of the long version with the takers at 1/4 speed,
            where episodes are about ten times as long (None: ``long_episodes``; 0: none).
        seeds: training seeds (``train_seed`` and the next ones; the others are measured
            as a spread).
        train_seed: the training seed of the main results.
        test_seed: the test worlds' seed.
        workers: worker processes per measurement.
        behaviors: trained behaviors written by an earlier run (``keepaway/behaviors.json``):
            no training.
        out_dir: the report's folder (``keepaway.md`` and ``keepaway/``).
        command: the command line, for the report.
        console: a rich console for progress lines (default: a new one on stderr).

    Returns:
        the files written.
    """
    from rich.console import Console

    quarter = long_episodes if long_quarter is None else long_quarter
    if episodes < 2 or min(long_episodes, quarter) < 0 or seeds < 1 or workers < 1:
        raise HitabError(
            f"need episodes >= 2, long_episodes and long_quarter >= 0, seeds >= 1 and "
            f"workers >= 1, got {episodes}, {long_episodes}, {quarter}, {seeds}, {workers}"
        )
    long = {s: n for s, n in ((FULL, long_episodes), (QUARTER, quarter)) if n > 0}
    con = console if console is not None else Console(stderr=True)
    t0 = time.perf_counter()
    if behaviors is not None:
        try:
            trained = Behaviors.from_dict(json.loads(behaviors.read_text()))
        except (OSError, ValueError) as e:
            raise HitabError(f"cannot read keepaway behaviors {behaviors}: {e}") from None
        con.print(f"loaded the trained behaviors from {behaviors}", markup=False)
    else:
        con.print(f"training (seeds {train_seed}-{train_seed + seeds - 1}) ...", markup=False)
        trained = train_all(train_seed, seeds, progress=lambda s: con.print(s, markup=False))
    cells = plan(trained, long=long)

    def done(m: Measured, i: int, n: int) -> None:
        c = m.cell
        e = m.episodes
        con.print(
            f"cell {i + 1} of {n} ({c.key}): {len(e)} episodes, {e.seconds.mean():.2f} s "
            f"mean, in {m.seconds:.0f} s",
            markup=False,
        )

    measured = measure_all(
        cells,
        episodes=episodes,
        long_episodes=long,
        workers=workers,
        seed=test_seed,
        done=done,
    )
    settings = {
        "command": command,
        "episodes": episodes,
        "long_episodes": long_episodes,
        "long_quarter": quarter,
        "seeds": seeds,
        "train_seed": train_seed,
        "test_seed": test_seed,
        "workers": workers,
        "behaviors": str(behaviors) if behaviors is not None else None,
    }
    result = Result(settings, trained, tuple(measured), time.perf_counter() - t0)
    written = write_report(result, out_dir)
    for path in written:
        con.print(f"wrote {path}", markup=False)
    return written


__all__ = [
    "Behaviors",
    "Measured",
    "Result",
    "measure_all",
    "plan",
    "report_markdown",
    "run_experiment",
    "train_all",
    "write_report",
]
