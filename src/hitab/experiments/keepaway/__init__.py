"""Keepaway 3 v 2 with behavior bootstrapping (dissertation chapter 6): trained, then measured.

Decompositions A and B (:mod:`hitab.domains.keepaway.teachers`) are trained by their scripted
demonstrators, the top levels by behavior bootstrapping (:mod:`hitab.domains.keepaway.training`),
with five training seeds, and measured beside the keepaway framework's baselines with the takers
at full and at 1/4 speed: mean possession time and passes per episode with 95 % intervals over
10,000 episodes per cell, Welch's t-tests with Bonferroni's correction, the sample counts and
bootstrapping rounds beside Tables 6.1 and 6.2, a histogram of episode lengths, bootstrapping
measured round by round against the same number of examples recorded without it, and the
ablations that measure every reading of a choice the text leaves open.

Every chunk of episodes is kept in a run store as it ends (:mod:`hitab.experiments.runstore`),
so an interrupted experiment resumes where it stopped; a report of what the store holds can be
written while the run is under way (``stored_only``: it says how many episodes each cell has).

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
from hitab.experiments.keepaway.design import ABLATION_EPISODES, EPISODES, SEEDS, TEST_SEED
from hitab.experiments.keepaway.report import report_markdown, write_report
from hitab.experiments.keepaway.run import (
    Behaviors,
    Measured,
    Result,
    measure_all,
    plan,
    train_all,
)
from hitab.experiments.runstore import RunStore, code_digest


def run_experiment(
    *,
    episodes: int = EPISODES,
    ablation_episodes: int = ABLATION_EPISODES,
    seeds: int = SEEDS,
    train_seed: int = 0,
    test_seed: int = TEST_SEED,
    workers: int = 1,
    behaviors: Path | None = None,
    store: Path | None = None,
    resume: bool = True,
    code: str | None = None,
    stored_only: bool = False,
    out_dir: Path = Path("hitab-results"),
    command: str = "hitab experiment keepaway",
    console: Any = None,
) -> list[Path]:
    """Train (or load) the behaviors, measure every cell (kept in a run store), write the
    report.

    Args:
        episodes: test episodes per cell of the main table (at most one chunk, or whole
            chunks: :func:`~hitab.experiments.keepaway.run.chunks_of`).
        ablation_episodes: test episodes per cell of everything else.
        seeds: training seeds (``train_seed`` and the next ones), each measured in the main
            table.
        train_seed: the training seed of the main results.
        test_seed: the test worlds' seed.
        workers: worker processes per chunk.
        behaviors: trained behaviors written by an earlier run (``keepaway/behaviors.json``, or
            the ``-behaviors.json`` file beside its run store): no training.
        store: the run store (default: ``keepaway-runs.jsonl`` in the working directory; it
            is data to resume from, not part of the report).
        resume: reuse the chunks the store holds.
        code: the code digest of the version that ran the chunks: load them all from the
            store and run none (a report of a run made with other code).
        stored_only: run nothing; report the chunks the store holds (with ``code``, those of
            that version), each cell from its first chunk up to the first missing one (at
            least one main cell needs one). The report says which cells are partial and which
            are not measured yet.
        out_dir: the report's folder (``keepaway.md`` and ``keepaway/``).
        command: the command line, for the report.
        console: a rich console for progress lines (default: a new one on stderr).

    Returns:
        the files written.
    """
    from rich.console import Console

    if episodes < 2 or ablation_episodes < 2 or seeds < 1 or workers < 1:
        raise HitabError(
            f"need episodes >= 2, ablation_episodes >= 2, seeds >= 1 and workers >= 1, got "
            f"{episodes}, {ablation_episodes}, {seeds}, {workers}"
        )
    con = console if console is not None else Console(stderr=True)
    t0 = time.perf_counter()
    trained: Behaviors
    if behaviors is not None:
        try:
            trained = Behaviors.from_dict(json.loads(behaviors.read_text()))
        except (OSError, ValueError) as e:
            raise HitabError(f"cannot read keepaway behaviors {behaviors}: {e}") from None
        con.print(f"loaded the trained behaviors from {behaviors}", markup=False)
    run_store = RunStore(store if store is not None else Path("keepaway-runs.jsonl"))
    if code is None and not stored_only:
        run_store.touch()
    if behaviors is None:
        con.print(f"training (seeds {train_seed}-{train_seed + seeds - 1}) ...", markup=False)
        trained = train_all(train_seed, seeds, progress=lambda s: con.print(s, markup=False))
        # Kept beside the store at once, so that a report of its chunks (--behaviors, --code)
        # can be written while the chunks are still being measured.
        kept = run_store.path.with_name(run_store.path.stem + "-behaviors.json")
        kept.parent.mkdir(parents=True, exist_ok=True)
        kept.write_text(json.dumps(trained.to_dict()) + "\n")
        con.print(f"wrote the trained behaviors to {kept}", markup=False)
    cells = plan(trained)
    con.print(
        f"{len(cells)} cells; run store {run_store.path} ({len(run_store)} chunks stored); "
        f"code {code or code_digest()}",
        markup=False,
    )

    def done(cell: Any, i: int, n: int, wall: float, stored: bool) -> None:
        how = "from the store" if stored else f"in {wall:.0f} s"
        con.print(f"{cell.key}: chunk {i + 1} of {n} {how}", markup=False)

    measured = measure_all(
        cells,
        episodes={"main": episodes, "other": ablation_episodes},
        store=run_store,
        workers=workers,
        seed=test_seed,
        resume=resume,
        code=code,
        stored_only=stored_only,
        done=done,
    )
    have = {m.cell.key for m in measured}
    missing = tuple(c for c, _ in cells if c.key not in have)
    if not any(m.cell.group == "main" for m in measured):
        raise HitabError(f"no chunk of a main cell is in {run_store.path} yet: nothing to report")
    if run_store.refused:
        con.print(f"{run_store.refused} stored chunks refused and run again", markup=False)
    settings = {
        "command": command,
        "episodes": episodes,
        "ablation_episodes": ablation_episodes,
        "seeds": seeds,
        "train_seed": train_seed,
        "test_seed": test_seed,
        "workers": workers,
        "behaviors": str(behaviors) if behaviors is not None else None,
        "store": str(run_store.path),
        "code": code,
        "stored_only": stored_only,
    }
    result = Result(settings, trained, tuple(measured), time.perf_counter() - t0, missing)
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
