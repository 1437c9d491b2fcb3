"""Chapter 3's tables and figures regenerated (``hitab experiment prior``).

:data:`TABLES` maps each table or figure id of the dissertation's chapter 3 to the runner that
measures it and writes its report. Ids of one report share a runner (Tables 3.1-3.3 compare the
same three planners' runs; the lenience tables make one report), so the command calls each
runner once with all the ids asked of it:

- ``"3.1"``, ``"3.2"``, ``"3.3"``: cooperative target observation, K-means against
  hill-climbing against their combination (:mod:`~hitab.experiments.prior.cto`, the report
  ``prior-cto.md``);
- ``"favors"``: the favors experiments 1-5, Figures 3.6-3.10
  (:mod:`~hitab.experiments.prior.favors`, the report ``prior-favors.md``);
- ``"3.4"`` to ``"3.7"``, ``"3.9"``, ``"3.10"``: lenience, the lenient CCEA's collaboration
  schemes and the lenient learners in the coordination games
  (:mod:`~hitab.experiments.prior.lenience`, the report ``prior-lenience.md``).

A runner is called as ``runner(ids, options)`` and returns the files it wrote.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from hitab.errors import HitabError


def _quiet(line: str) -> None:
    del line


@dataclass(frozen=True)
class Options:
    """What every runner is given.

    Attributes:
        out: the folder of the reports (``docs/results`` for the committed ones).
        runs: runs per configuration, or None for each report's own count.
        seed: the experiment's seed.
        command: the command line that asked for it, for the report's header.
        progress: called with one line per phase (the command prints them on stderr).
        report_only: rewrite the reports from the runs stored beside them, running nothing
            (a runner whose report keeps no runs refuses).
    """

    out: Path
    runs: int | None = None
    seed: int = 0
    command: str = "hitab experiment prior --all"
    progress: Callable[[str], None] = field(default=_quiet)
    report_only: bool = False


Runner = Callable[[Sequence[str], Options], list[Path]]


def _cto(ids: Sequence[str], options: Options) -> list[Path]:
    from hitab.experiments.prior.cto import run

    return run(ids, options)


def _favors(ids: Sequence[str], options: Options) -> list[Path]:
    from hitab.experiments.prior.favors import run

    return run(ids, options)


def _lenience(ids: Sequence[str], options: Options) -> list[Path]:
    from hitab.experiments.prior.lenience import run

    return run(ids, options)


TABLES: dict[str, Runner] = {
    "3.1": _cto,
    "3.2": _cto,
    "3.3": _cto,
    "favors": _favors,
    "3.4": _lenience,
    "3.5": _lenience,
    "3.6": _lenience,
    "3.7": _lenience,
    "3.9": _lenience,
    "3.10": _lenience,
}
"""Each table or figure id of chapter 3 and the runner that regenerates it."""


def run_tables(ids: Sequence[str], options: Options) -> list[Path]:
    """Regenerate the reports of ``ids`` (each runner once, with its ids, in registry order).

    Raises:
        HitabError: an id that is not in :data:`TABLES`, or no id at all.
    """
    if not ids:
        raise HitabError(f"name a table or figure: {', '.join(TABLES)}")
    unknown = [i for i in ids if i not in TABLES]
    if unknown:
        raise HitabError(
            f"unknown table or figure {', '.join(map(repr, unknown))}: choose from "
            f"{', '.join(TABLES)}"
        )
    written: list[Path] = []
    done: list[Runner] = []
    for key, runner in TABLES.items():
        if key not in ids or runner in done:
            continue
        done.append(runner)
        mine = [k for k, r in TABLES.items() if r is runner and k in ids]
        written += runner(mine, options)
    return written


__all__ = ["TABLES", "Options", "Runner", "run_tables"]
