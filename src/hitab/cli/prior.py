"""``hitab experiment prior``: chapter 3's tables and figures (the systems before HiTAB),
registered on the command line's ``experiment`` app.

Nothing heavy is imported here: the command imports what it runs when it runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hitab.cli import OutOption, _needs, err, experiment_app, out
from hitab.errors import HitabError


@experiment_app.command("prior")
def experiment_prior(
    table: Annotated[
        list[str] | None,
        typer.Option(
            "--table",
            help=(
                "a table or figure of chapter 3: 3.1-3.3 (CTO), favors, 3.4-3.7, 3.9, 3.10"
                " (lenience) (repeatable)"
            ),
        ),
    ] = None,
    all_: Annotated[bool, typer.Option("--all", help="every table and figure")] = False,
    runs: Annotated[
        int | None,
        typer.Option(help="runs per configuration (default: each table's own)", min=2),
    ] = None,
    seed: Annotated[int, typer.Option(help="the experiment's seed", min=0)] = 0,
    report_only: Annotated[
        bool,
        typer.Option(help="rewrite the reports from the runs stored under --out; run nothing"),
    ] = False,
    out_dir: OutOption = Path("hitab-results/prior"),
) -> None:
    """Regenerate chapter 3's tables: CTO (3.1-3.3), favors (Figs 3.6-3.10), lenience (3.4-3.10)."""
    _needs("experiments", "matplotlib")
    from hitab.experiments.prior import TABLES, Options, run_tables

    if all_ and table:
        raise HitabError("give --table or --all, not both")
    ids = list(TABLES) if all_ else list(dict.fromkeys(table or []))
    if not ids:
        raise HitabError(f"name a table or figure with --table ({', '.join(TABLES)}) or --all")
    command = " ".join(
        [
            "hitab experiment prior",
            *(["--all"] if all_ else [f"--table {i}" for i in ids]),
            *([f"--runs {runs}"] if runs is not None else []),
            f"--seed {seed}",
            f"--out {out_dir}",
        ]
    )
    if report_only and runs is not None:
        raise HitabError("--report-only runs nothing: --runs does not apply")

    def progress(line: str) -> None:
        # One plain line per phase, flushed, so a pipe or a log file shows it as it happens.
        err.print(line, markup=False, soft_wrap=True)
        err.file.flush()

    written = run_tables(
        ids,
        Options(
            out=out_dir,
            runs=runs,
            seed=seed,
            command=command,
            progress=progress,
            report_only=report_only,
        ),
    )
    reports = [p for p in written if p.suffix == ".md"]
    out.print(f"wrote {', '.join(map(str, reports))}", markup=False)
