"""Tables 3.1-3.3 regenerated: K-means, hill-climbing and their combination in cooperative
target observation (dissertation section 3.1.1, lines 420-518).

Every cell of the tables (update rate 5, 10, 20 x range 5-25 x target speed 0.1-0.9, subset
size 12, line 450) is measured for each planner a table compares, over independent runs; two
planners are compared with Welch's two-sample test at the text's 99.995 % level (line 424: the
Bonferroni-corrected level of its many tests). The published grids are here as data, decoded
from lines 456-516 (the OCR's « and < are both ≪, >> is ≫, ~ is ≃). The whole grid is measured
again under other choices of what the text leaves out (:data:`VARIANTS`), and with fewer runs, so
the report shows how much each choice moves the agreement. The decentralisation claims (lines
430-450 and 518: hill-climbing is sensitive to the subset size and best at 12, K-means and the
combination are not) are measured at the defaults of line 432.

This module runs and analyses; :mod:`hitab.experiments.prior.cto_report` writes the report.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.experiments.prior import Options
from hitab.prior.cto import Planner, Setup, simulate
from hitab.stats import welch

UPDATE_RATES = (5, 10, 20)
RANGES = (5.0, 10.0, 15.0, 20.0, 25.0)
SPEEDS = (0.1, 0.25, 0.5, 0.75, 0.9)
LEVEL = 0.99995
"""Each test's confidence level (line 424)."""
RUNS = 50
"""Runs per planner and cell: our choice (the text gives no count; Section 3.2 used 50)."""


def variant_runs(runs: int) -> int:
    """The runs per planner and cell of the sensitivity variants: half the main grid's (at
    least 2), so the variants cost less than the main grid; the report compares each with the
    main grid cut to the same count."""
    return max(2, runs // 2)


SUBSET_SIZES = (1, 2, 3, 4, 6, 8, 12, 24)
"""The subset sizes of the decentralisation check: every divisor of the default 24 observers."""

Cell = tuple[int, float, float]
"""(update rate, range, target speed)."""


@dataclass(frozen=True)
class Table:
    """One of Tables 3.1-3.3: planner ``a`` against planner ``b``; ``>`` (≫) means ``a`` is
    significantly better, ``<`` (≪) ``b``, ``=`` (≃) no significant difference."""

    id: str
    lines: str
    a: Planner
    b: Planner
    published: dict[tuple[int, float], str]
    """Each (update rate, range) row's five symbols, slowest target first."""


def _grid(text: str) -> dict[tuple[int, float], str]:
    rows = [r.split() for r in text.strip().splitlines()]
    return {
        (int(r[0]), float(rng)): sym for r in rows for rng, sym in zip(RANGES, r[1:], strict=True)
    }


TABLES = {
    "3.1": Table(
        "3.1",
        "456-476",
        Planner.KMEANS,
        Planner.HILL,
        _grid(
            """
            5  <<>>> <=>>> <<>>> <<=>> <<<<<
            10 <>>>> <=>>> <=>>> <=>>> <<<<<
            20 =>>>> =>>>> =>>>> =>>>> <<===
            """
        ),
    ),
    "3.2": Table(
        "3.2",
        "478-496",
        Planner.HILL,
        Planner.COMBINED,
        _grid(
            """
            5  >=<<< ==<<< =<<<< ==<<< >>===
            10 ><<<< =<<<< =<<<< =<<<< =====
            20 <<<<< <<<<< <<<<< <<<<< =====
            """
        ),
    ),
    "3.3": Table(
        "3.3",
        "498-516",
        Planner.KMEANS,
        Planner.COMBINED,
        _grid(
            """
            5  <<=>> <<<=> <<<=> <<<<= <<<<<
            10 <<=>> <===> <===> <<<== <<<<<
            20 <<=>> <==>> <==>> <<=>> <<===
            """
        ),
    ),
}
"""The published grids (line ranges in the dissertation's text)."""


@dataclass(frozen=True)
class Variant:
    """A set of choices under which the whole grid is measured."""

    name: str
    label: str
    setup: Setup
    why: str


VARIANTS = (
    Variant("default", "our choice", Setup(), "the defaults of hitab.prior.cto.Setup"),
    Variant(
        "field-300",
        "field 300 x 300",
        Setup(field=300.0),
        "a sparser field: the observers' circles cover a quarter of what they do on 150",
    ),
    Variant(
        "team-12",
        "12 observers, 24 targets",
        Setup(observers=12, targets=24),
        "half the team: a subset of 12 is then the whole team (centralised)",
    ),
    Variant(
        "box-on-observer",
        "mutation box on the observer",
        Setup(box_on_candidate=False),
        "the other reading of line 372: the box is centred on the observer, not its candidate",
    ),
)
"""The choices the grids are measured under; the first is the report's main one."""

_HILL_ONLY = ("iterations", "box_start", "box_shrink", "box_min", "box_on_candidate")


def cell_setup(base: Setup, cell: Cell) -> Setup:
    """``base`` at one cell of the tables."""
    ur, rng, speed = cell
    return base.replace(update_rate=ur, sensor_range=rng, target_speed=speed)


def cells() -> list[Cell]:
    """Every cell of the tables, row by row."""
    return [(ur, r, s) for ur in UPDATE_RATES for r in RANGES for s in SPEEDS]


def symbol(a: NDArray[np.float64], b: NDArray[np.float64]) -> tuple[str, float]:
    """The table symbol of two samples of a cell and Welch's p-value: ``>`` when ``a``'s mean
    is significantly higher at :data:`LEVEL`, ``<`` when ``b``'s is, ``=`` otherwise."""
    with warnings.catch_warnings():
        # Cells where nearly every run observes every target: scipy warns that the variance
        # lost precision; the test there is far from significant either way.
        warnings.simplefilter("ignore", RuntimeWarning)
        _, p = welch(a, b)
    if not p < 1 - LEVEL:
        return "=", p
    return (">" if a.mean() > b.mean() else "<"), p


@dataclass
class Measured:
    """The runs measured: each run's mean targets observed, by (variant, planner, cell)."""

    runs: int
    seed: int
    variant_runs: int = 0
    """Runs per planner and cell of the variants after the first (0: as many as ``runs``)."""
    values: dict[tuple[str, Planner, Cell], NDArray[np.float64]] = field(default_factory=dict)
    subsets: dict[tuple[Planner, int], NDArray[np.float64]] = field(default_factory=dict)
    seconds: dict[tuple[str, Planner], tuple[float, float]] = field(default_factory=dict)
    """Wall and CPU seconds of each variant's planner over the whole grid."""
    shared: dict[tuple[str, Planner], str] = field(default_factory=dict)
    """Planners whose runs a variant took from another (its choices do not touch them)."""

    def values_of(self, variant: str, planner: Planner, cell: Cell) -> NDArray[np.float64]:
        """The runs of one cell."""
        got = self.values.get((variant, planner, cell))
        if got is None:
            got = self.values[(self.shared[(variant, planner)], planner, cell)]
        return got


def planners_of(ids: Sequence[str]) -> list[Planner]:
    """The planners the tables ``ids`` compare, in a fixed order."""
    wanted = {p for i in ids for p in (TABLES[i].a, TABLES[i].b)}
    return [p for p in Planner if p in wanted]


def _same_for(planner: Planner, a: Setup, b: Setup) -> bool:
    if planner is not Planner.KMEANS:
        return a == b
    neutral = {k: getattr(Setup(), k) for k in _HILL_ONLY}
    return a.replace(**neutral) == b.replace(**neutral)


def measure(
    ids: Sequence[str],
    runs: int,
    seed: int,
    *,
    variants: Sequence[Variant] = VARIANTS,
    subset_sizes: Sequence[int] = SUBSET_SIZES,
    progress: Callable[[str], None] | None = None,
    runs_of_variants: int | None = None,
) -> Measured:
    """Measure every cell of the tables ``ids`` under each variant, and the subset sizes.

    Args:
        ids: table ids (keys of :data:`TABLES`).
        runs: runs per planner and cell.
        seed: the seed of every run (:func:`hitab.prior.cto.simulate`).
        variants: the choices to measure under (the first is the main one).
        subset_sizes: the subset sizes of the decentralisation check at the main variant's
            defaults (empty: no check).
        progress: called with one line per phase, or None.
        runs_of_variants: runs per planner and cell of the variants after the first (None:
            :func:`variant_runs` of ``runs``).
    """
    say = progress if progress is not None else (lambda line: None)
    others = variant_runs(runs) if runs_of_variants is None else runs_of_variants
    out = Measured(runs, seed, others)
    planners = planners_of(ids)
    for v in variants:
        for planner in planners:
            twin = next(
                (
                    w.name
                    for w in variants
                    if w.name != v.name
                    and (w.name, planner) in out.seconds
                    and (w.name, planner) not in out.shared
                    and _same_for(planner, w.setup, v.setup)
                ),
                None,
            )
            if twin is not None:
                out.shared[(v.name, planner)] = twin
                say(f"cto {v.name} {planner.value}: the runs of {twin} (same choices)")
                continue
            wall, cpu = time.perf_counter(), time.process_time()
            n = runs if v is variants[0] else others
            for ur in UPDATE_RATES:
                w0 = time.perf_counter()
                for r in RANGES:
                    for s in SPEEDS:
                        c = (ur, r, s)
                        out.values[(v.name, planner, c)] = simulate(
                            cell_setup(v.setup, c), planner, n, seed
                        )
                say(
                    f"cto {v.name} {planner.value} update rate {ur}: "
                    f"{len(RANGES) * len(SPEEDS)} cells x {n} runs in "
                    f"{time.perf_counter() - w0:.0f} s"
                )
            out.seconds[(v.name, planner)] = (
                time.perf_counter() - wall,
                time.process_time() - cpu,
            )
    main = variants[0].setup
    for planner in (Planner.HILL, Planner.KMEANS, Planner.COMBINED):
        if not subset_sizes:
            break
        w0 = time.perf_counter()
        for size in subset_sizes:
            if main.observers % size:
                raise HitabError(f"subset size {size} does not divide {main.observers} observers")
            out.subsets[(planner, size)] = simulate(
                main.replace(subset_size=size), planner, runs, seed
            )
        say(
            f"cto subsets {planner.value}: sizes {', '.join(map(str, subset_sizes))} in "
            f"{time.perf_counter() - w0:.0f} s"
        )
    return out


def grid(
    measured: Measured, table: Table, variant: str, runs: int | None = None
) -> dict[Cell, tuple[str, float]]:
    """Our symbol and p-value of every cell of one table: the first ``runs`` runs, or as many
    as both planners have (a variant may take one planner's runs from the main grid, which
    has more)."""
    out = {}
    for c in cells():
        a, b = measured.values_of(variant, table.a, c), measured.values_of(variant, table.b, c)
        n = runs if runs is not None else min(len(a), len(b))
        out[c] = symbol(a[:n], b[:n])
    return out


def published(table: Table, cell: Cell) -> str:
    """The published symbol of one cell."""
    ur, r, s = cell
    return table.published[(ur, r)][SPEEDS.index(s)]


@dataclass(frozen=True)
class Agreement:
    """How one of our grids compares with the published one."""

    same: int
    opposite: int
    """Cells where one grid says ≫ and the other ≪."""
    we_equal: int
    """Cells the text calls significant and we do not."""
    we_differ: int
    """Cells the text calls ≃ and we call significant."""

    @property
    def total(self) -> int:
        return self.same + self.opposite + self.we_equal + self.we_differ


def agreement(table: Table, ours: dict[Cell, tuple[str, float]]) -> Agreement:
    """Count the cells by how our symbol relates to the published one."""
    same = opposite = we_equal = we_differ = 0
    for c, (sym, _) in ours.items():
        pub = published(table, c)
        if sym == pub:
            same += 1
        elif "=" not in (sym, pub):
            opposite += 1
        elif sym == "=":
            we_equal += 1
        else:
            we_differ += 1
    return Agreement(same, opposite, we_equal, we_differ)


def run(
    ids: Sequence[str],
    options: Options,
    *,
    variants: Sequence[Variant] = VARIANTS,
    subset_sizes: Sequence[int] = SUBSET_SIZES,
) -> list[Path]:
    """Measure the tables ``ids`` and write ``prior-cto.md`` (and its folder) to
    ``options.out``; ``variants`` and ``subset_sizes`` as :func:`measure`'s."""
    from hitab.experiments.prior.cto_report import load, write_report

    if options.report_only:
        measured, stored_ids, command, seconds = load(options.out)
        missing = [i for i in ids if i not in stored_ids]
        if missing:
            raise HitabError(
                f"the stored runs under {options.out} are of Tables {', '.join(stored_ids)}, "
                f"not {', '.join(missing)}"
            )
        present = {k[0] for k in measured.values} | {k[0] for k in measured.shared}
        known = [v for v in variants if v.name in present]
        written = write_report(ids, measured, known, options.out, command=command, seconds=seconds)
        for p in written:
            options.progress(f"rewrote {p}")
        return written
    runs = options.runs if options.runs is not None else RUNS
    if runs < 2:
        raise HitabError(f"the tables' Welch tests need at least 2 runs, got {runs}")
    t0, c0 = time.perf_counter(), time.process_time()
    measured = measure(
        ids,
        runs,
        options.seed,
        variants=variants,
        subset_sizes=subset_sizes,
        progress=options.progress,
    )
    seconds = (time.perf_counter() - t0, time.process_time() - c0)
    written = write_report(
        ids, measured, variants, options.out, command=options.command, seconds=seconds
    )
    for p in written:
        options.progress(f"wrote {p}")
    return written


__all__ = [
    "LEVEL",
    "RANGES",
    "RUNS",
    "SPEEDS",
    "SUBSET_SIZES",
    "TABLES",
    "UPDATE_RATES",
    "VARIANTS",
    "Agreement",
    "Measured",
    "Table",
    "Variant",
    "agreement",
    "cell_setup",
    "cells",
    "grid",
    "measure",
    "planners_of",
    "published",
    "run",
    "symbol",
    "variant_runs",
]
