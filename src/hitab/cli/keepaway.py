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
    episodes: Annotated[
        int,
        typer.Option(
            help="test episodes per cell of the main table (up to 1,000, or whole thousands)",
            min=2,
        ),
    ] = 10_000,
    ablation_episodes: Annotated[
        int, typer.Option(help="test episodes per cell of the ablations and rounds", min=2)
    ] = 1_000,
    seeds: Annotated[int, typer.Option(help="training seeds, each in the main table", min=1)] = 5,
    train_seed: Annotated[int, typer.Option(help="training seed of the main results", min=0)] = 0,
    test_seed: Annotated[int, typer.Option(help="seed of the test worlds", min=0)] = 421,
    workers: Annotated[int, typer.Option(help="worker processes per chunk", min=1)] = 1,
    behaviors: Annotated[
        Path | None, typer.Option(help="trained behaviors of an earlier run (no training)")
    ] = None,
    store: Annotated[
        Path, typer.Option(help="the run store: finished chunks, reused when resuming")
    ] = Path("keepaway-runs.jsonl"),
    resume: Annotated[
        bool, typer.Option(help="reuse the chunks the run store holds (same code)")
    ] = True,
    code: Annotated[
        str | None,
        typer.Option(help="code digest of the version that ran the chunks: report them only"),
    ] = None,
    stored_only: Annotated[
        bool,
        typer.Option(
            help="run nothing: report the chunks the store holds (a run under way; the report "
            "says each cell's episodes)"
        ),
    ] = False,
    out_dir: OutOption = Path("hitab-results/keepaway"),
) -> None:
    """Keepaway with behavior bootstrapping (chapter 6): train, measure, write the report."""
    _needs("experiments", "matplotlib")
    from hitab.experiments.keepaway import run_experiment

    run_experiment(
        episodes=episodes,
        ablation_episodes=ablation_episodes,
        seeds=seeds,
        train_seed=train_seed,
        test_seed=test_seed,
        workers=workers,
        behaviors=behaviors,
        store=store,
        resume=resume,
        code=code,
        stored_only=stored_only,
        out_dir=out_dir,
        command=(
            f"hitab experiment keepaway --episodes {episodes} --ablation-episodes "
            f"{ablation_episodes} --seeds {seeds} --train-seed {train_seed} --test-seed "
            f"{test_seed} --workers {workers}"
            + (f" --behaviors {behaviors}" if behaviors is not None else "")
            + f" --store {store}"
            + ("" if resume else " --no-resume")
            + (f" --code {code}" if code is not None else "")
            + (" --stored-only" if stored_only else "")
            + f" --out {out_dir}"
        ),
        console=err,
    )
