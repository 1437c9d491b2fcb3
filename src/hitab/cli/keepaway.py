"""The keepaway experiment (dissertation chapter 6): ``hitab experiment keepaway``, registered on
the command line's ``experiment`` app (``hitab train keepaway`` is the generic ``train``
command).

Nothing heavy is imported here: each command imports what it runs when it runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hitab.cli import OutOption, _needs, err, experiment_app


@experiment_app.command("keepaway")
def experiment_keepaway(
    episodes: Annotated[int, typer.Option(help="test episodes per treatment", min=2)] = 200,
    long_episodes: Annotated[
        int,
        typer.Option("--long", help="episodes per treatment of the long version (0: none)", min=0),
    ] = 10_000,
    long_quarter: Annotated[
        int | None,
        typer.Option(
            help="episodes per treatment of the long version with the takers at 1/4 speed "
            "(default: --long; 0: none)",
            min=0,
        ),
    ] = None,
    seeds: Annotated[int, typer.Option(help="training seeds (the spread is reported)", min=1)] = 5,
    train_seed: Annotated[int, typer.Option(help="training seed of the main results", min=0)] = 0,
    test_seed: Annotated[int, typer.Option(help="seed of the test worlds", min=0)] = 421,
    workers: Annotated[int, typer.Option(help="worker processes per measurement", min=1)] = 2,
    behaviors: Annotated[
        Path | None, typer.Option(help="trained behaviors of an earlier run (no training)")
    ] = None,
    out_dir: OutOption = Path("hitab-results/keepaway"),
) -> None:
    """Keepaway with behavior bootstrapping (chapter 6): train, measure, write the report."""
    _needs("experiments", "matplotlib")
    from hitab.experiments.keepaway import run_experiment

    run_experiment(
        episodes=episodes,
        long_episodes=long_episodes,
        long_quarter=long_quarter,
        seeds=seeds,
        train_seed=train_seed,
        test_seed=test_seed,
        workers=workers,
        behaviors=behaviors,
        out_dir=out_dir,
        command=(
            f"hitab experiment keepaway --episodes {episodes} --long {long_episodes}"
            + (f" --long-quarter {long_quarter}" if long_quarter is not None else "")
            + f" --seeds {seeds} --train-seed {train_seed} --test-seed {test_seed} "
            f"--workers {workers}"
            + (f" --behaviors {behaviors}" if behaviors is not None else "")
            + f" --out {out_dir}"
        ),
        console=err,
    )
