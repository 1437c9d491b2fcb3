"""The ``hitab`` command line (Typer).

Every user error (a malformed file, an unknown name) is printed as one ``error:`` line on stderr
with exit code 1, never as a traceback.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

from hitab.errors import HitabError

if TYPE_CHECKING:
    from hitab.model.automaton import Automaton, Catalog

app = typer.Typer(
    name="hitab",
    help="Train agent behaviors by demonstration (HiTAB).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
err = Console(stderr=True, highlight=False)
out = Console(highlight=False, soft_wrap=True)


def _load(path: Path) -> tuple[Automaton, Catalog, str]:
    from hitab.model.document import loads, parse, world_of
    from hitab.worlds import get_world

    try:
        data = path.read_bytes()
    except OSError as e:
        raise HitabError(f"cannot read {path}: {e.strerror or e}") from None
    doc = loads(data)
    world_name = world_of(doc)
    world = get_world(world_name)
    main, catalog = parse(doc, world.vocabulary())
    return main, catalog, world_name


@app.command()
def show(file: Annotated[Path, typer.Argument(help="an automaton JSON file")]) -> None:
    """Print an automaton as states, a text state graph and readable transition rules."""
    from hitab.render import describe

    main, catalog, world = _load(file)
    out.print(f"world: {world}", markup=False)
    for dep in catalog.dependencies(main):
        out.print(describe(dep, catalog), markup=False)
        out.print("", markup=False)
    out.print(describe(main, catalog), markup=False)


@app.command()
def check(file: Annotated[Path, typer.Argument(help="an automaton JSON file")]) -> None:
    """Validate an automaton file: structure, references, bindings, recursion, learnability."""
    main, catalog, world = _load(file)
    automata = [*catalog.dependencies(main), main]
    for a in automata:
        catalog.learn(a)
    n_ex = sum(len(a.examples) for a in automata)
    out.print(
        f"ok: {main.name} for world {world} ({len(automata)} automata, {n_ex} examples)",
        markup=False,
    )


@app.command()
def demo(
    agents: Annotated[int, typer.Option(help="agents in the team")] = 500,
    steps: Annotated[int, typer.Option(help="timesteps to run the team")] = 300,
    seed: Annotated[int, typer.Option(help="world seed")] = 0,
    save: Annotated[Path | None, typer.Option(help="write the learned automaton here")] = None,
) -> None:
    """Headless demo: demonstrate a behavior with a scripted teacher, learn it, run a team."""
    from hitab.demo import run_demo

    run_demo(agents=agents, steps=steps, seed=seed, save=save, console=out)


def main() -> None:
    """Entry point: run the app, turning user errors into one-line messages."""
    try:
        app()
    except HitabError as e:
        err.print(f"error: {e}", markup=False)
        sys.exit(1)


if __name__ == "__main__":
    main()
