"""Tables 3.4-3.7: the lenient CCEA's collaboration schemes on four test functions, beside the
published means and standard deviations.

Each row is tested against its published value with Welch's t-test from the summary statistics
(our runs against the published 250). The text's claim, that 10*5+2*rest is significantly better
than every fixed number of collaborators (but 8 on Griewangk), is tested within our runs the same
way. Two variation operators are reported side by side, because the dissertation gives none and
the verdicts depend on it; the ablations below each table change one more reading at a time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hitab import stats
from hitab.errors import HitabError
from hitab.experiments.prior import lenience_published as pub
from hitab.experiments.prior.sections import Claim, Section, fmt_p
from hitab.prior.ccea import (
    LENIENT,
    PROBLEMS,
    SCHEDULES,
    FloatArray,
    Outcome,
    Settings,
    evolve,
)

REPORT = "prior-lenience"
"""The report file these tables go to."""

PROBLEM_OF = {"3.4": "two-peaks", "3.5": "rosenbrock", "3.6": "griewangk", "3.7": "booth"}
"""The test function of each table."""

READINGS: dict[str, Settings] = {
    "bit-flip": Settings(),
    "creep": Settings(mutation="creep"),
}
"""The two variation operators every table reports (see :mod:`hitab.prior.ccea`)."""


@dataclass(frozen=True)
class Ablation:
    """One more reading of the text, run on top of a variation operator.

    Attributes:
        label: the row's name in the report.
        reading: the operator (a key of ``READINGS``).
        settings: the changed settings.
        measure: ``"final"`` (the final best pair, the tables' reading) or ``"best"`` (the best
            joint reward evaluated).
    """

    label: str
    reading: str
    settings: Settings
    measure: str = "final"


ABLATIONS: tuple[Ablation, ...] = (
    Ablation("bit-flip, best reward ever evaluated", "bit-flip", READINGS["bit-flip"], "best"),
    Ablation("creep, best reward ever evaluated", "creep", READINGS["creep"], "best"),
    Ablation("bit-flip, 8,800 evaluations each", "bit-flip", Settings(budget=8800)),
    Ablation("creep, 8,800 evaluations each", "creep", Settings(mutation="creep", budget=8800)),
    Ablation("bit-flip, random collaborators", "bit-flip", Settings(collaborators="random")),
    Ablation(
        "creep, random collaborators", "creep", Settings(mutation="creep", collaborators="random")
    ),
    Ablation("creep, sigma 4 actions", "creep", Settings(mutation="creep", sigma=4.0)),
    Ablation("creep, sigma 64 actions", "creep", Settings(mutation="creep", sigma=64.0)),
)
"""The ablations of every CCEA table; the first two reuse the main runs."""

ALPHA = 1.0 - stats.CONFIDENCE
"""The significance level (line 645: 95 %)."""


Rows = dict[str, dict[str, list[float]]]
"""Collaboration scheme -> measure ("final", "best") -> [mean, sd] over the runs: what a
table keeps of its runs (JSON-able, stored beside the report)."""


def _summary(outcomes: dict[str, Outcome]) -> Rows:
    def ms(v: FloatArray) -> list[float]:
        return [float(v.mean()), float(v.std(ddof=1))]

    return {k: {"final": ms(o.final), "best": ms(o.best)} for k, o in outcomes.items()}


@dataclass(frozen=True)
class Comparison:
    """How 10*5+2*rest fares against each fixed number of collaborators in our runs.

    Welch's test from the means and sds (our runs are summarised so; many samples are constant,
    every run at one peak, where the test on samples and on summaries agree).
    """

    better: tuple[str, ...]
    same: tuple[str, ...]
    worse: tuple[str, ...]

    @classmethod
    def of(cls, rows: Rows, n: int, measure: str = "final") -> Comparison:
        mean, sd = rows[LENIENT.label][measure]
        better: list[str] = []
        same: list[str] = []
        worse: list[str] = []
        for label, row in rows.items():
            if label == LENIENT.label:
                continue
            m, s = row[measure]
            p = stats.welch_summary(mean, sd, n, m, s, n)[1]
            if p < ALPHA:
                (better if mean > m else worse).append(label)
            else:
                same.append(label)
        return cls(tuple(better), tuple(same), tuple(worse))

    def text(self) -> str:
        parts = [f"better than {', '.join(self.better) or 'none'}"]
        if self.same:
            parts.append(f"not different from {', '.join(self.same)}")
        if self.worse:
            parts.append(f"worse than {', '.join(self.worse)}")
        return "; ".join(parts)


def _fmt(x: float, digits: int) -> str:
    return f"{x:.{digits}f}"


def measure_ccea_table(
    table: str,
    *,
    runs: int | None = None,
    seed: int = 0,
    log: Callable[[str], None] = print,
    ablations: tuple[Ablation, ...] = ABLATIONS,
) -> dict[str, Any]:
    """Run one of Tables 3.4-3.7 with its ablations.

    Args:
        table: "3.4", "3.5", "3.6" or "3.7".
        runs: runs per row (default the dissertation's 250).
        seed: the seed; each reading and ablation draws from its own generator made of it.
        log: takes one progress line at a time.
        ablations: the ablations to run below the table.

    Returns:
        what :func:`render_ccea_table` needs, JSON-able: the runs, the wall time, and the mean
        and sd of every row of every reading and ablation.
    """
    if table not in PROBLEM_OF:
        raise HitabError(f"not a CCEA table: {table!r}, expected one of {', '.join(PROBLEM_OF)}")
    n = pub.CCEA_RUNS if runs is None else runs
    if n < 2:
        raise HitabError(f"a CCEA table needs at least 2 runs per row, got {n}")
    start, start_cpu = time.monotonic(), time.process_time()
    problem = PROBLEMS[PROBLEM_OF[table]]
    grid = problem.table()
    code = int(table.replace(".", ""))

    def run(index: int, settings: Settings, what: str) -> Rows:
        rng = np.random.default_rng([seed, code, index])
        out: dict[str, Outcome] = {}
        for sched in SCHEDULES:
            out[sched.label] = evolve(problem, sched, n, rng, settings, grid)
        log(f"table {table} ({problem.name}): {what} done ({time.monotonic() - start:.0f} s)")
        return _summary(out)

    main = {reading: run(i, s, reading) for i, (reading, s) in enumerate(READINGS.items())}
    extra: list[dict[str, Any]] = []
    for i, ab in enumerate(ablations):
        reuse = ab.measure == "best" and ab.settings == READINGS[ab.reading]
        rows = main[ab.reading] if reuse else run(100 + i, ab.settings, ab.label)
        extra.append({"label": ab.label, "measure": ab.measure, "rows": rows})
    return {
        "table": table,
        "runs": n,
        "seconds": time.monotonic() - start,
        "cpu": time.process_time() - start_cpu,
        "readings": main,
        "ablations": extra,
    }


def run_ccea_table(
    table: str,
    *,
    runs: int | None = None,
    seed: int = 0,
    log: Callable[[str], None] = print,
    ablations: tuple[Ablation, ...] = ABLATIONS,
) -> Section:
    """Run one of Tables 3.4-3.7 (:func:`measure_ccea_table`) and report it."""
    data = measure_ccea_table(table, runs=runs, seed=seed, log=log, ablations=ablations)
    return render_ccea_table(data)


def render_ccea_table(data: dict[str, Any]) -> Section:
    """The section of one of Tables 3.4-3.7 from what :func:`measure_ccea_table` kept."""
    table: str = data["table"]
    n: int = data["runs"]
    seconds: float = data["seconds"]
    main: dict[str, Rows] = data["readings"]
    name = PROBLEM_OF[table]
    digits = 3 if name == "two-peaks" else 6
    first, last = pub.CCEA_LINES[table]
    published = pub.CCEA[table]
    head = "| collaborators | published mean (sd) |"
    rule = "|---|---:|"
    for reading in main:
        head += f" {reading} mean (sd) | p |"
        rule += "---:|---:|"
    rows = [head, rule]
    agree = {reading: 0 for reading in main}
    for label, mean, sd in published:
        row = f"| {label} | {_fmt(mean, digits)} ({_fmt(sd, digits)}) |"
        for reading, summary in main.items():
            m, s = summary[label]["final"]
            p = stats.welch_summary(m, s, n, mean, sd, pub.CCEA_RUNS)[1]
            agree[reading] += p >= ALPHA
            row += f" {_fmt(m, digits)} ({_fmt(s, digits)}) | {fmt_p(p)} |"
        rows.append(row)
    exceptions = pub.CCEA_NOT_SIGNIFICANT.get(table, ())
    fixed = [label for label, _, _ in published if label != LENIENT.label]
    expected_better = tuple(x for x in fixed if x not in exceptions)
    claims: list[Claim] = []
    verdict_lines: list[str] = []
    for reading, summary in main.items():
        comp = Comparison.of(summary, n)
        holds = comp.better == expected_better and comp.same == exceptions
        verdict_lines.append(f"- {reading}: 10*5+2*rest is {comp.text()}.")
        claims.append(
            Claim(
                table,
                f"{name}: 10*5+2*rest significantly beats every fixed setting"
                + (f" except {', '.join(exceptions)}" if exceptions else "")
                + f" (line {pub.CCEA_CLAIM_LINES[table]}); {reading} operator",
                holds,
                f"ours: {comp.text()}",
            )
        )
        claims.append(
            Claim(
                table,
                f"{name}: the published means and sds (lines {first}-{last}); {reading} operator",
                agree[reading] == len(published),
                f"{agree[reading]} of {len(published)} rows not significantly different (Welch)",
            )
        )
    labels = [label for label, _, _ in published]
    ab_rows = [
        "| reading | " + " | ".join(labels) + " | lenient vs fixed |",
        "|---|" + "---:|" * (len(labels) + 1),
    ]
    tables = [{"label": f"{r} (the table)", "measure": "final", "rows": main[r]} for r in main]
    for ab in tables + data["ablations"]:
        means = [ab["rows"][label][ab["measure"]][0] for label in labels]
        comp = Comparison.of(ab["rows"], n, ab["measure"])
        cells = " | ".join(_fmt(m, digits) for m in means)
        counts = f"better {len(comp.better)}, same {len(comp.same)}, worse {len(comp.worse)}"
        ab_rows.append(f"| {ab['label']} | {cells} | {counts} |")
    text = f"""## Table {table}: {name} (lines {first}-{last})

{n} runs per row (the dissertation's 250); the performance is the joint reward of the two
populations' final best individuals. p: Welch's test of our row against the published one
(summary statistics, {pub.CCEA_RUNS} published runs).

{chr(10).join(rows)}

10*5+2*rest against every fixed setting in our runs (Welch, p < {ALPHA:.2f}):

{chr(10).join(verdict_lines)}

Ablations (mean of the runs per collaboration scheme; the last column counts the fixed
settings 10*5+2*rest is significantly better than, not different from, and worse than):

{chr(10).join(ab_rows)}

Measured time of this table with its ablations: {data["cpu"]:.0f} s of processor time
({seconds:.0f} s wall)."""
    return Section(table, REPORT, text, tuple(claims), seconds, data["cpu"])
