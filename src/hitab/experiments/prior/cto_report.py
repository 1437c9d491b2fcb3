"""The report of Tables 3.1-3.3 (``prior-cto.md``): published grids beside ours, the text's
claims, the sensitivity to our choices, the decentralisation check, figures and the runs."""

from __future__ import annotations

import csv
import gzip
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hitab.errors import HitabError
from hitab.experiments.prior.cto import (
    LEVEL,
    RANGES,
    RUNS,
    SPEEDS,
    TABLES,
    UPDATE_RATES,
    Agreement,
    Measured,
    Table,
    Variant,
    agreement,
    cells,
    grid,
    published,
)
from hitab.prior.cto import Planner, Setup
from hitab.stats import half_width, welch

SHOW = {">": "≫", "<": "≪", "=": "≃"}
NAMES = {Planner.KMEANS: "K-means", Planner.HILL: "hill-climbing", Planner.COMBINED: "combination"}


def _minutes(s: float) -> str:
    return f"{s / 60:.1f} min" if s >= 60 else f"{s:.0f} s"


def _choices(setup: Setup, runs: int, seed: int, few: int) -> list[str]:
    why_runs = (
        "the count of section 3.2 (line 553)"
        if runs == RUNS
        else f"fewer than the default {RUNS} (the count of section 3.2, line 553), to fit the "
        "machine's time; fewer still are measured below"
    )
    rows = [
        (
            "observers N",
            f"{setup.observers}",
            "N < M (line 352); 12 divides it, so a subset "
            "of 12 (line 450) is a proper subset and the sizes 1-24 can all be tried",
        ),
        ("targets M", f"{setup.targets}", "two per observer"),
        (
            "field",
            f"{setup.field:g} x {setup.field:g}",
            "ten default ranges wide; a sparser field is a variant below",
        ),
        ("run length", f"{setup.steps} steps", "15 re-draws of each target's destination"),
        (
            "runs",
            f"{runs} per planner and cell ({few} in the sensitivity variants)",
            why_runs,
        ),
        (
            "observer speed",
            f"{setup.observer_speed:g} a step",
            "observers are faster "
            "(line 352); target speeds 0.1-0.9 are fractions of it, as in MASON's CTO demo "
            "(eclab/mason, sim/app/cto: targets 0.5, observers twice that)",
        ),
        (
            "K-means step",
            f"alpha = {setup.kmeans_step:g}",
            "the value of MASON's CTO demo (KMeansEngine.ALFA); line 412 gives none",
        ),
        (
            "K-means stop",
            f"no centre moves {setup.kmeans_tolerance:g} or more "
            f"(at most {setup.kmeans_iterations} iterations)",
            'line 416: "until no more significant progress is made"',
        ),
        (
            "mutation box",
            "centred on the moved observer's candidate destination, clipped to "
            "the field, side x 0.99 each iteration",
            'line 372 says "centered at the observer"; the other reading is a variant below',
        ),
        (
            "subsets",
            "by index (observers 0-11, 12-23)",
            "static and independent of location (line 350)",
        ),
        ("start", "observers and targets uniform in the field", "not stated"),
        ("observed", "distance <= R, counted once per target, after each step's moves", "line 424"),
        (
            "seeds",
            f"run r of a planner: SeedSequence({seed}, spawn_key=(planner, r))",
            "independent samples for the Welch tests",
        ),
    ]
    out = ["| choice | ours | why |", "| --- | --- | --- |"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return out


def _grid_table(table: Table, ours: dict[Any, tuple[str, float]]) -> list[str]:
    head = "| update rate | range | " + " | ".join(f"{s:g}" for s in SPEEDS) + " |"
    out = [head, "| ---: | ---: |" + " :---: |" * len(SPEEDS)]
    for ur in UPDATE_RATES:
        for r in RANGES:
            marks = []
            for s in SPEEDS:
                pub, mine = published(table, (ur, r, s)), ours[(ur, r, s)][0]
                ok = "✓" if pub == mine else "✗"
                marks.append(f"{SHOW[pub]} / {SHOW[mine]} {ok}")
            out.append(f"| {ur} | {r:g} | " + " | ".join(marks) + " |")
    return out


def _diff_table(measured: Measured, table: Table, variant: str) -> list[str]:
    head = "| update rate | range | " + " | ".join(f"{s:g}" for s in SPEEDS) + " |"
    out = [head, "| ---: | ---: |" + " ---: |" * len(SPEEDS)]
    for ur in UPDATE_RATES:
        for r in RANGES:
            vals = []
            for s in SPEEDS:
                a = measured.values_of(variant, table.a, (ur, r, s))
                b = measured.values_of(variant, table.b, (ur, r, s))
                vals.append(f"{a.mean() - b.mean():+.2f}")
            out.append(f"| {ur} | {r:g} | " + " | ".join(vals) + " |")
    return out


def _agree_line(ag: Agreement) -> str:
    return (
        f"**{ag.same} of {ag.total}** cells agree; {ag.opposite} are opposite (≫ against ≪), "
        f"in {ag.we_equal} the text finds a significant difference and we do not, in "
        f"{ag.we_differ} we find one where the text does not."
    )


def _table_section(measured: Measured, table: Table, variant: str) -> list[str]:
    ours = grid(measured, table, variant)
    a, b = NAMES[table.a], NAMES[table.b]
    lines = [
        f"## Table 3.{table.id[-1]}: {a} (≫) against {b} (≪)",
        "",
        f"Each cell: the published symbol (lines {table.lines}) / ours, ✓ when they are the "
        f"same. ≫: {a} observes significantly more targets, ≪: {b} does, ≃: no significant "
        f"difference (Welch, {LEVEL * 100:.3f} % level).",
        "",
        *_grid_table(table, ours),
        "",
        _agree_line(agreement(table, ours)),
        "",
        f"Mean targets observed, {a} minus {b} (of {measured.runs} runs each):",
        "",
        *_diff_table(measured, table, variant),
        "",
    ]
    return lines


def _marginals(measured: Measured, planner: Planner, variant: str) -> dict[str, list[float]]:
    def mean_where(pick: Any) -> float:
        return float(
            np.mean([measured.values_of(variant, planner, c).mean() for c in cells() if pick(c)])
        )

    return {
        "range": [mean_where(lambda c, r=r: c[1] == r) for r in RANGES],
        "speed": [mean_where(lambda c, s=s: c[2] == s) for s in SPEEDS],
        "update rate": [mean_where(lambda c, u=u: c[0] == u) for u in UPDATE_RATES],
    }


def _verdict(ok: bool) -> str:
    return "**reproduced**" if ok else "**not reproduced**"


def _claims(measured: Measured, ids: Sequence[str], variant: str) -> list[str]:
    out = ["## The text's claims", ""]
    planners = {p for i in ids for p in (TABLES[i].a, TABLES[i].b)}
    both = [p for p in (Planner.KMEANS, Planner.HILL) if p in planners]
    if both:
        trends = []
        ok = True
        for p in both:
            m = _marginals(measured, p, variant)
            up_r = all(np.diff(m["range"]) > 0)
            down_s = all(np.diff(m["speed"]) < 0)
            down_u = all(np.diff(m["update rate"]) < 0)
            ok &= up_r and down_s and down_u
            trends.append(
                f"{NAMES[p]}: by range {', '.join(f'{x:.1f}' for x in m['range'])}; by speed "
                f"{', '.join(f'{x:.1f}' for x in m['speed'])}; by update rate "
                f"{', '.join(f'{x:.1f}' for x in m['update rate'])}"
            )
        out += [
            f'- Lines 430 and 434: both planners "perform best at large ranges, small target '
            f'speeds, and small update rates": {_verdict(ok)} (mean targets observed over the '
            f"other two factors; {'; '.join(trends)}).",
        ]
    if "3.1" in ids:
        g = grid(measured, TABLES["3.1"], variant)
        slow = [g[c][0] for c in cells() if c[2] in SPEEDS[:2]]
        fast = [g[c][0] for c in cells() if c[2] in SPEEDS[-2:]]
        ok = slow.count("<") > slow.count(">") and fast.count(">") > fast.count("<")
        out.append(
            f'- Line 450 (Table 3.1): "hill climbing performs better with slower-moving targets '
            f'while K-means performs better with faster moving targets": {_verdict(ok)} (at '
            f"speeds 0.1 and 0.25 hill-climbing wins {slow.count('<')} cells and K-means "
            f"{slow.count('>')} of {len(slow)}; at 0.75 and 0.9 K-means wins "
            f"{fast.count('>')} and hill-climbing {fast.count('<')} of {len(fast)})."
        )
    if "3.2" in ids:
        g = grid(measured, TABLES["3.2"], variant)
        hc = [c for c in cells() if g[c][0] == ">"]
        odd = [c for c in hc if c[1] != RANGES[0] and c[2] != SPEEDS[0]]
        comb = sum(1 for c in cells() if g[c][0] == "<")
        ok = len(odd) == 0 and comb + len([c for c in cells() if g[c][0] == "="]) >= 0.9 * 75
        out.append(
            f'- Line 518 (Table 3.2): the combination "performs better than or equal to '
            f"hill-climbing almost everywhere, except for very small radii or very low target "
            f'speeds": {_verdict(ok)} (the combination is better in {comb} cells, '
            f"hill-climbing in {len(hc)}, of which {len(odd)} at a range above 5 and a speed "
            f"above 0.1; the published grid itself has hill-climbing better at range 25, "
            f"update rate 5, speeds 0.1 and 0.25)."
        )
    if "3.3" in ids:
        g = grid(measured, TABLES["3.3"], variant)
        top = [g[c][0] for c in cells() if c[2] == SPEEDS[-1]]
        ok = top.count(">") > len(top) / 2
        out.append(
            f'- Line 518 (Table 3.3): "K-means is still superior at very high target '
            f'speeds": {_verdict(ok)} (at speed 0.9 K-means is better in {top.count(">")} of '
            f"{len(top)} cells, the combination in {top.count('<')}; published: 10 of 15)."
        )
    return [*out, ""]


def _subsets(measured: Measured, runs: int) -> list[str]:
    if not measured.subsets:
        return []
    sizes = sorted({s for _, s in measured.subsets})
    planners = [p for p in Planner if (p, sizes[0]) in measured.subsets]
    out = [
        "## Decentralisation (lines 430-450, 518)",
        "",
        f"Mean targets observed at the defaults of line 432 (range 15, speed 0.5, update rate "
        f"10) by subset size (1: fully decentralised, the whole team: centralised), with 95 % "
        f"Student-t intervals over {runs} runs ([figure](prior-cto/subsets.png)).",
        "",
        "| subset size | " + " | ".join(NAMES[p] for p in planners) + " |",
        "| ---: |" + " ---: |" * len(planners),
    ]
    for s in sizes:
        vals = [measured.subsets[(p, s)] for p in planners]
        out.append(
            f"| {s} | "
            + " | ".join(f"{v.mean():.2f} ± {float(half_width(v)):.2f}" for v in vals)
            + " |"
        )
    out.append("")
    for p in planners:
        means = {s: measured.subsets[(p, s)].mean() for s in sizes}
        best = max(means, key=lambda s: means[s])
        worst = min(means, key=lambda s: means[s])
        _, pval = welch(measured.subsets[(p, best)], measured.subsets[(p, worst)])
        sig = pval < 1 - LEVEL
        spread = means[best] - means[worst]
        if p is Planner.HILL:
            out.append(
                f'- Hill-climbing "was sensitive to subset size" and size 12 "yielded the '
                f'best results" (lines 430, 450): sensitive {_verdict(sig)} (best size '
                f"{best}, worst {worst}, {spread:.2f} targets apart, Welch p = {pval:.1e}); "
                f"best at 12 {_verdict(best == 12)}."
            )
        else:
            out.append(
                f'- {NAMES[p]}: "almost identical performance regardless of subset size" '
                f"(line {448 if p is Planner.KMEANS else 518}): {_verdict(not sig)} "
                f"(best size {best}, worst {worst}, "
                f"{spread:.2f} targets apart, Welch p = {pval:.1e})."
            )
    return [*out, ""]


def _sensitivity(measured: Measured, ids: Sequence[str], variants: Sequence[Variant]) -> list[str]:
    few = measured.variant_runs or measured.runs
    out = [
        "## Sensitivity to our choices",
        "",
        "The whole grid measured again under other choices, each changing one thing from "
        f"ours, at {few} runs per planner and cell; the cells that agree with the published "
        "grid out of 75, and (in brackets) the opposite ones. Fewer runs alone make fewer "
        "cells significant, so each variant is to be read against our choices cut to the same "
        f"{few} runs (the row marked *).",
        "",
        "| choices | what changes | runs | " + " | ".join(f"Table {i}" for i in ids) + " | all |",
        "| --- | --- | ---: |" + " ---: |" * (len(ids) + 1),
    ]
    main = variants[0].name
    rows: list[tuple[str, str, str, int | None]] = [
        (variants[0].label, variants[0].why, variants[0].name, None)
    ]
    if few < measured.runs and len(variants) > 1:
        rows.append((f"{variants[0].label}*", "the first runs only", main, few))
    rows += [(v.label, v.why, v.name, None) for v in variants[1:]]
    for label, why, name, n in rows:
        ags = [agreement(TABLES[i], grid(measured, TABLES[i], name, runs=n)) for i in ids]
        total = sum(a.same for a in ags)
        count = n if n is not None else (measured.runs if name == main else few)
        out.append(
            f"| {label} | {why} | {count} | "
            + " | ".join(f"{a.same} ({a.opposite})" for a in ags)
            + f" | {total} of {75 * len(ids)} |"
        )
    counts = [n for n in (10, 20, 30) if n < measured.runs] + [measured.runs]
    out += [
        "",
        "With fewer runs (the first n of ours; our choices otherwise): cells that agree, "
        "(opposite), and cells ≃ in our grid.",
        "",
        "| runs | " + " | ".join(f"Table {i}" for i in ids) + " |",
        "| ---: |" + " ---: |" * len(ids),
    ]
    for n in counts:
        cols = []
        for i in ids:
            g = grid(measured, TABLES[i], main, runs=n)
            a = agreement(TABLES[i], g)
            eq = sum(1 for c in g if g[c][0] == "=")
            cols.append(f"{a.same} ({a.opposite}), {eq} ≃")
        out.append(f"| {n} | " + " | ".join(cols) + " |")
    out += [
        "",
        "Where the agreement is, by range: cells that agree out of 15 (three update rates x "
        "five speeds), per table and choices.",
        "",
        "| choices | table | " + " | ".join(f"range {r:g}" for r in RANGES) + " |",
        "| --- | --- |" + " ---: |" * len(RANGES),
    ]
    for v in variants:
        for i in ids:
            g = grid(measured, TABLES[i], v.name)
            per = [
                sum(1 for c in cells() if c[1] == r and g[c][0] == published(TABLES[i], c))
                for r in RANGES
            ]
            out.append(f"| {v.label} | {i} | " + " | ".join(map(str, per)) + " |")
    planners = [p for p in Planner if any((main, p, c) in measured.values for c in cells())]
    out += [
        "",
        "How close each set of choices comes to observing every target: the share of targets "
        "observed at the smallest and largest range (update rate 10, speed 0.5).",
        "",
        "| choices | " + " | ".join(f"{NAMES[p]}, range 5 / 25" for p in planners) + " |",
        "| --- |" + " ---: |" * len(planners),
    ]
    for v in variants:
        m = v.setup.targets
        shares = []
        for p in planners:
            lo = measured.values_of(v.name, p, (10, RANGES[0], 0.5)).mean() / m
            hi = measured.values_of(v.name, p, (10, RANGES[-1], 0.5)).mean() / m
            shares.append(f"{lo:.0%} / {hi:.0%}")
        out.append(f"| {v.label} | " + " | ".join(shares) + " |")
    return [*out, ""]


def _time(
    measured: Measured,
    ids: Sequence[str],
    variants: Sequence[Variant],
    seconds: tuple[float, float],
) -> list[str]:
    main = variants[0].name
    out = [
        "## Time",
        "",
        f"The whole report took {_minutes(seconds[0])} ({_minutes(seconds[1])} of CPU) on one "
        f"core of the project's shared two-core machine. Each table alone, with our choices, "
        f"needs its two planners' grids ({measured.runs} runs a cell):",
        "",
        "| table | wall | CPU |",
        "| --- | ---: | ---: |",
    ]
    for i in ids:
        t = TABLES[i]
        w = sum(measured.seconds.get((main, p), (math.nan, math.nan))[0] for p in (t.a, t.b))
        c = sum(measured.seconds.get((main, p), (math.nan, math.nan))[1] for p in (t.a, t.b))
        out.append(f"| {i} | {_minutes(w)} | {_minutes(c)} |")
    out += [
        "",
        "Per planner (our choices, the whole grid): "
        + "; ".join(
            f"{NAMES[p]} {_minutes(measured.seconds[(main, p)][1])} of CPU"
            for p in Planner
            if (main, p) in measured.seconds
        )
        + ". The wall time is longer than the CPU time where other jobs shared the machine.",
        "",
    ]
    return out


def _discussion(measured: Measured) -> list[str]:
    """The paragraph written for the committed run, under a run of its seed and run count."""
    from hitab.experiments.prior.cto_discussion import DISCUSSION, HEADING, RUN

    if (measured.seed, measured.runs) != RUN:
        return []
    return [f"**{HEADING}.** {DISCUSSION}", ""]


def report_markdown(
    ids: Sequence[str],
    measured: Measured,
    variants: Sequence[Variant],
    *,
    command: str,
    seconds: tuple[float, float],
) -> str:
    """The report's text."""
    main = variants[0]
    s = main.setup
    lines = [
        "# Cooperative target observation: Tables 3.1-3.3 (dissertation section 3.1)",
        "",
        f"Generated by `{command}` (`hitab.experiments.prior.cto`) in {_minutes(seconds[0])} "
        f"({_minutes(seconds[1])} of CPU); every number below is measured by that code "
        f"(seed {measured.seed}, {measured.runs} runs per planner and cell). The runs are in "
        "[prior-cto/runs.csv.gz](prior-cto/runs.csv.gz).",
        "",
        f"{s.observers} observers keep as many of {s.targets} wandering targets as they can "
        "within their observation range in a bounded field ([`hitab.prior.cto`]"
        "(../../src/hitab/prior/cto.py)). Every update-rate steps they plan new destinations "
        f"in subsets of {s.subset_size} with K-means, hill-climbing (1000 iterations, a "
        "shrinking mutation box, lexicographic acceptance, greedy assignment) or K-means "
        "followed by "
        "hill-climbing ([`hitab.prior.planners`](../../src/hitab/prior/planners.py)). The "
        "measure is the mean over the run of the targets within range of an observer "
        "(line 424). From the text: targets' destinations in a box a quarter of the field "
        "around them, re-drawn on arrival or after 100 steps (line 360); the planners (lines "
        "366-418); subsets of 12 (line 450); the grid of update rates, ranges and speeds "
        "(Tables 3.1-3.3); Welch's tests at the 99.995 % level (line 424).",
        "",
        "Agreement with the published grids, cell by cell: "
        + "; ".join(
            f"Table {i} {agreement(TABLES[i], grid(measured, TABLES[i], main.name)).same} of 75"
            for i in ids
        )
        + " (details and the opposite cells below; the grids under other choices in "
        "*Sensitivity*).",
        "",
        "### Our choices (the text does not give them)",
        "",
        *_choices(s, measured.runs, measured.seed, measured.variant_runs or measured.runs),
        "",
        "Figure: [mean targets observed in every cell](prior-cto/means.png).",
        "",
    ]
    for i in ids:
        lines += _table_section(measured, TABLES[i], main.name)
    lines += _claims(measured, ids, main.name)
    lines += _discussion(measured)
    lines += _sensitivity(measured, ids, variants)
    lines += _subsets(measured, measured.runs)
    lines += _time(measured, ids, variants, seconds)
    return "\n".join(lines)


def _means_figure(measured: Measured, variant: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    planners = [p for p in Planner if any((variant, p, c) in measured.values for c in cells())]
    fig, axes = plt.subplots(
        len(UPDATE_RATES), len(RANGES), figsize=(14, 8), sharex=True, squeeze=False
    )
    for i, ur in enumerate(UPDATE_RATES):
        for j, r in enumerate(RANGES):
            ax = axes[i][j]
            for p in planners:
                vals = [measured.values_of(variant, p, (ur, r, s)) for s in SPEEDS]
                ax.errorbar(
                    SPEEDS,
                    [v.mean() for v in vals],
                    yerr=[float(half_width(v)) for v in vals],
                    label=NAMES[p],
                    marker="o",
                    ms=3,
                    capsize=2,
                )
            ax.set_title(f"update rate {ur}, range {r:g}", fontsize=8)
            ax.tick_params(labelsize=7)
            if i == len(UPDATE_RATES) - 1:
                ax.set_xlabel("target speed", fontsize=8)
            if j == 0:
                ax.set_ylabel("targets observed", fontsize=8)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _subsets_figure(measured: Measured, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = sorted({s for _, s in measured.subsets})
    fig, ax = plt.subplots(figsize=(6, 4))
    for p in Planner:
        if (p, sizes[0]) not in measured.subsets:
            continue
        vals = [measured.subsets[(p, s)] for s in sizes]
        ax.errorbar(
            sizes,
            [v.mean() for v in vals],
            yerr=[float(half_width(v)) for v in vals],
            label=NAMES[p],
            marker="o",
            capsize=3,
        )
    ax.set_xscale("log", base=2)
    ax.set_xticks(sizes, [str(s) for s in sizes])
    ax.set_xlabel("subset size")
    ax.set_ylabel("targets observed")
    ax.set_title("range 15, speed 0.5, update rate 10")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _runs_csv(measured: Measured, path: Path) -> None:
    with gzip.open(path, "wt", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["variant", "planner", "update_rate", "range", "speed", "run", "observed"])
        for (v, p, (ur, r, s)), vals in sorted(
            measured.values.items(), key=lambda kv: (kv[0][0], kv[0][1].value, kv[0][2])
        ):
            for k, x in enumerate(vals):
                w.writerow([v, p.value, ur, f"{r:g}", f"{s:g}", k, f"{x:.4f}"])
        for (p, size), vals in sorted(measured.subsets.items(), key=lambda kv: kv[0][0].value):
            for k, x in enumerate(vals):
                w.writerow([f"subset-{size}", p.value, 10, 15, 0.5, k, f"{x:.4f}"])


def _summary(
    ids: Sequence[str],
    measured: Measured,
    variants: Sequence[Variant],
    command: str,
    seconds: tuple[float, float],
) -> dict[str, Any]:
    out: dict[str, Any] = {
        "command": command,
        "ids": list(ids),
        "runs": measured.runs,
        "variant_runs": measured.variant_runs,
        "seed": measured.seed,
        "variants": [v.name for v in variants],
        "seconds": list(seconds),
        "planner_seconds": {f"{v}/{p.value}": list(t) for (v, p), t in measured.seconds.items()},
        "shared": {f"{v}/{p.value}": w for (v, p), w in measured.shared.items()},
        "tables": {},
    }
    for i in ids:
        t = TABLES[i]
        per = {}
        for v in variants:
            g = grid(measured, t, v.name)
            a = agreement(t, g)
            per[v.name] = {
                "same": a.same,
                "opposite": a.opposite,
                "we_equal": a.we_equal,
                "we_differ": a.we_differ,
                "grid": {
                    f"{ur}/{r:g}": "".join(g[(ur, r, s)][0] for s in SPEEDS)
                    for ur in UPDATE_RATES
                    for r in RANGES
                },
            }
        out["tables"][i] = per
    return out


def load(out: Path) -> tuple[Measured, list[str], str, tuple[float, float]]:
    """The runs a report under ``out`` was written from (``prior-cto/runs.csv.gz`` and
    ``summary.json``): the measurements, the table ids, the command and its seconds.

    Raises:
        HitabError: the files are missing or not a report's.
    """
    folder = out / "prior-cto"
    try:
        summary = json.loads((folder / "summary.json").read_text())
        with gzip.open(folder / "runs.csv.gz", "rt", newline="") as fh:
            rows = list(csv.DictReader(fh))
        planner = {p.value: p for p in Planner}
        m = Measured(
            int(summary["runs"]), int(summary["seed"]), int(summary.get("variant_runs", 0))
        )
        grouped: dict[Any, list[tuple[int, float]]] = {}
        for row in rows:
            p = planner[row["planner"]]
            k, x = int(row["run"]), float(row["observed"])
            if row["variant"].startswith("subset-"):
                key: Any = ("subset", p, int(row["variant"].removeprefix("subset-")))
            else:
                cell = (int(row["update_rate"]), float(row["range"]), float(row["speed"]))
                key = ("grid", row["variant"], p, cell)
            grouped.setdefault(key, []).append((k, x))
        for key, vals in grouped.items():
            arr = np.array([x for _, x in sorted(vals)])
            if key[0] == "subset":
                m.subsets[(key[1], key[2])] = arr
            else:
                m.values[(key[1], key[2], key[3])] = arr
        for k, t in summary["planner_seconds"].items():
            v, p = k.split("/")
            m.seconds[(v, planner[p])] = (float(t[0]), float(t[1]))
        for k, w in summary["shared"].items():
            v, p = k.split("/")
            m.shared[(v, planner[p])] = w
        secs = (float(summary["seconds"][0]), float(summary["seconds"][1]))
        return m, list(summary["ids"]), str(summary["command"]), secs
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        raise HitabError(f"no CTO report's runs to rewrite under {folder}: {e}") from None


def write_report(
    ids: Sequence[str],
    measured: Measured,
    variants: Sequence[Variant],
    out: Path,
    *,
    command: str,
    seconds: tuple[float, float],
) -> list[Path]:
    """Write ``prior-cto.md`` and ``prior-cto/`` (figures, runs, summary) under ``out``."""
    folder = out / "prior-cto"
    folder.mkdir(parents=True, exist_ok=True)
    report = out / "prior-cto.md"
    report.write_text(
        report_markdown(ids, measured, variants, command=command, seconds=seconds) + "\n"
    )
    written = [report]
    means = folder / "means.png"
    _means_figure(measured, variants[0].name, means)
    written.append(means)
    if measured.subsets:
        subsets = folder / "subsets.png"
        _subsets_figure(measured, subsets)
        written.append(subsets)
    runs = folder / "runs.csv.gz"
    _runs_csv(measured, runs)
    summary = folder / "summary.json"
    summary.write_text(
        json.dumps(_summary(ids, measured, variants, command, seconds), indent=1) + "\n"
    )
    return [*written, runs, summary]


__all__ = ["load", "report_markdown", "write_report"]
