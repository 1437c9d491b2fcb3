"""The box-foraging experiments (dissertation section 7.4): ``hitab experiment foraging``,
``foraging-ablation`` and ``foraging-diagnostics``, registered on the command line's
``experiment`` app (``hitab train foraging`` is the generic ``train`` command).

Nothing heavy is imported here: each command imports what it runs when it runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hitab.cli import OutOption, WorkersOption, err, experiment_app, out
from hitab.errors import HitabError


@experiment_app.command("foraging")
def experiment_foraging(
    ctx: typer.Context,
    setup: Annotated[str, typer.Option(help="exp1, exp2 or exp3 (section 7.4)")] = "exp1",
    runs: Annotated[int, typer.Option(help="runs per treatment", min=1)] = 100,
    steps: Annotated[int, typer.Option(help="timesteps per run", min=1)] = 100_000,
    workers: WorkersOption = 0,
    dask: Annotated[
        str | None, typer.Option(help="scheduler address of a Dask cluster, tcp://host:port")
    ] = None,
    out_dir: OutOption = Path("hitab-results/foraging"),
    seed: Annotated[int, typer.Option(help="world seed of the first run", min=0)] = 0,
    train_seed: Annotated[int, typer.Option(help="seed of the scripted teachers", min=0)] = 0,
    behaviors: Annotated[
        Path | None,
        typer.Option(
            help="trained behaviors saved by an earlier run (default: the ones OUT/foraging "
            "holds for the design and train seed, else trained and kept there)"
        ),
    ] = None,
    retrain: Annotated[
        bool, typer.Option(help="train the behaviors even if OUT/foraging holds them")
    ] = False,
    store: Annotated[
        Path | None,
        typer.Option(help="run store, kept as runs finish (default OUT/foraging/SETUP-runs.jsonl)"),
    ] = None,
    resume: Annotated[
        bool, typer.Option(help="reuse the runs already in the store (same settings and code)")
    ] = True,
    design: Annotated[
        str,
        typer.Option(
            help="the controllers' design, e.g. gather=join,help=lacking (docs/foraging.md)"
        ),
    ] = "default",
    field: Annotated[
        str | None, typer.Option(help="a variant field of the setup: exp1-mixed, exp3-square")
    ] = None,
    rules: Annotated[
        str,
        typer.Option(
            help="the world's open rules, e.g. radius=2sqrt,leave=100,pull=walkers "
            "(docs/foraging.md)"
        ),
    ] = "default",
) -> None:
    """Box foraging with agent hierarchies (Figures 7.7-7.9): run a setup, write the report."""
    from hitab.domains.foraging.design import Design
    from hitab.domains.foraging.rules import Rules
    from hitab.experiments.foraging import run_setup

    # The options are run_setup's parameters, by name: one list, in the signature above.
    params = {**ctx.params, "design": Design.parse(design), "rules": Rules.parse(rules)}
    out.print(f"wrote {run_setup(**params, console=err)}", markup=False)


@experiment_app.command("foraging-ablation")
def experiment_foraging_ablation(
    setups: Annotated[str, typer.Option(help="comma-separated setups")] = "exp1,exp2,exp3",
    runs: Annotated[int, typer.Option(help="runs per treatment and variant", min=1)] = 30,
    steps: Annotated[int, typer.Option(help="timesteps per run", min=1)] = 100_000,
    workers: WorkersOption = 0,
    out_dir: OutOption = Path("hitab-results/foraging"),
    seed: Annotated[int, typer.Option(help="world seed of the first run", min=0)] = 0,
    train_seed: Annotated[int, typer.Option(help="seed of the scripted teachers", min=0)] = 0,
    from_code: Annotated[
        str | None,
        typer.Option(help="report the stored runs of the code with this digest; run nothing"),
    ] = None,
    variants: Annotated[
        str,
        typer.Option(help="comma-separated variants to run (default: all; docs/foraging.md)"),
    ] = "",
) -> None:
    """Which reading of the foraging design and world rules decides which verdict."""
    from hitab.experiments.foraging import default_workers
    from hitab.experiments.foraging.ablation import run_ablation, variants_named

    names = [s.strip() for s in setups.split(",") if s.strip()]
    chosen = variants_named([v.strip() for v in variants.split(",") if v.strip()])
    path = run_ablation(
        names,
        runs=runs,
        steps=steps,
        workers=workers or default_workers(),
        out_dir=out_dir,
        seed=seed,
        train_seed=train_seed,
        log=lambda line: err.print(line, markup=False),
        code=from_code,
        variants=chosen,
    )
    out.print(f"wrote {path}", markup=False)


@experiment_app.command("foraging-diagnostics")
def experiment_foraging_diagnostics(
    ctx: typer.Context,
    behaviors: Annotated[
        Path, typer.Option(help="trained behaviors (behaviors.json of a foraging run)")
    ] = Path("docs/results/foraging/behaviors.json"),
    occupancy_steps: Annotated[
        int, typer.Option(help="steps of each occupancy run", min=1)
    ] = 20_000,
    occupancy_setups: Annotated[
        str, typer.Option(help="comma-separated setups whose occupancy is sampled")
    ] = "exp3",
    occupancy_seeds: Annotated[
        int, typer.Option(help="world seeds (from 0) per occupancy row", min=1)
    ] = 1,
    rules: Annotated[
        str,
        typer.Option(help="world rules of a second reading to sample, e.g. leave=1000"),
    ] = "",
    reading_behaviors: Annotated[
        Path | None,
        typer.Option(help="trained behaviors of the second reading (another design)"),
    ] = None,
    swap_setup: Annotated[str, typer.Option(help="setup of the swaps")] = "exp1",
    swap_structure: Annotated[str, typer.Option(help="structure of the swaps")] = "flat",
    swap_steps: Annotated[int, typer.Option(help="steps of each swap run", min=1)] = 20_000,
    seeds: Annotated[int, typer.Option(help="world seeds per swap", min=1)] = 5,
    swaps: Annotated[
        bool, typer.Option(help="run the swaps (--no-swaps: keep the folder's previous ones)")
    ] = True,
    workers: WorkersOption = 0,
    out_dir: OutOption = Path("hitab-results/foraging"),
) -> None:
    """Why the foraging results come out as they do: occupancy and deadlocks, swaps."""
    from hitab.experiments.foraging import SETUPS
    from hitab.experiments.foraging.diagnostics import run_diagnostics

    if swap_setup not in SETUPS:
        raise HitabError(f"unknown setup {swap_setup!r}, expected one of: {', '.join(SETUPS)}")
    if not behaviors.exists():
        raise HitabError(f"no trained behaviors at {behaviors} (run hitab experiment foraging)")
    # The options are run_diagnostics' parameters, by name.
    out.print(f"wrote {run_diagnostics(**ctx.params, console=err)}", markup=False)
