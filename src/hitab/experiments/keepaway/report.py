"""The keepaway experiment's report: ``keepaway.md`` beside the dissertation's figures, and its
data (``keepaway/``: every episode as CSV, the summary as JSON, the trained behaviors, the
histogram of episode lengths).

Every number in the markdown is computed here (and in :mod:`~hitab.experiments.keepaway.
findings`) from the measured cells; the sentences that compare figures choose their words
(higher, lower, significant or not) from the figures.
"""

from __future__ import annotations

import csv
import gzip
import json
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from hitab.experiments.keepaway.analysis import (
    Row,
    Test,
    against_published,
    main_cell,
    row,
    spread,
    welch_tests,
)
from hitab.experiments.keepaway.design import (
    CHUNK,
    COMPARISONS,
    DISSERTATION_NAMES,
    EPISODES,
    MAIN,
    PREVIOUS,
    PUBLISHED_A,
    PUBLISHED_COUNTS,
    PUBLISHED_ROUNDS,
    QUARTER,
    RULES,
    SPEEDS,
    TRAINED,
)
from hitab.experiments.keepaway.findings import (
    bootstrap_section,
    cells_text,
    ci,
    findings,
    measured_or_not,
    p_text,
    speed_name,
)
from hitab.experiments.keepaway.run import Measured, MissingCellError, Result

LABEL = {t.key: t.label for t in (*MAIN, *RULES.values())}


NOT_YET = "not measured yet"


def _seeds(n: int) -> str:
    return f"{n} seed" + ("" if n == 1 else "s")


def _main_row(result: Result, key: str, speed: float) -> Row | None:
    """A main cell's summary, or None in a report of a run under way that lacks it."""
    try:
        return row(main_cell(result, key, speed))
    except MissingCellError:
        if not result.missing:
            raise
        return None


def _cells_or_not(r: Row | None) -> str:
    """:func:`cells_text`, or three cells saying the cell is not measured yet."""
    return cells_text(r) if r is not None else f"{NOT_YET} | | "


def _main_size(result: Result) -> str:
    """Episodes per main cell: one number, or the range of a run under way."""
    sizes = sorted({len(m.episodes) for m in result.group("main")})
    if len(sizes) == 1:
        return f"{sizes[0]:,}"
    return f"{sizes[0]:,} to {sizes[-1]:,}"


def _partial_lines(result: Result) -> list[str]:
    """In a report of a run under way: what is measured, cell by cell."""
    if not result.partial:
        return []
    main = result.group("main")
    full = sum(not m.partial for m in main)
    n_main = len(main) + sum(c.group == "main" for c in result.missing)
    others = len(result.measured) - len(main)
    n_others = len(result.measured) + len(result.missing) - n_main
    return [
        "**This is a partial report of a run under way** (`--stored-only`: the chunks its run "
        f"store held when it was written). Of the main table's {n_main} cells {len(main)} are "
        f"measured, with {_main_size(result)} episodes each ({full} of them at the planned "
        f"{result.settings['episodes']:,}), and {n_main - len(main)} are not measured yet; of "
        f"the other {n_others} cells {others} are measured. Every figure below is of the "
        "episodes its cell has (the table under 'Size of this run' gives each cell's count), "
        "and each section whose cells are not measured yet says so.",
        "",
    ]


def _cells_table(result: Result) -> list[str]:
    """Every planned cell with the episodes it has, in a report of a run under way."""
    if not result.partial:
        return []
    lines = [
        "| cell | episodes measured | planned | state |",
        "| --- | ---: | ---: | --- |",
    ]
    for m in result.measured:
        planned = max(m.planned, len(m.episodes))
        state = "partial" if m.partial else "complete"
        lines.append(f"| `{m.cell.key}` | {len(m.episodes):,} | {planned:,} | {state} |")
    for c in result.missing:
        n = result.settings["episodes" if c.group == "main" else "ablation_episodes"]
        lines.append(f"| `{c.key}` | 0 | {n:,} | not measured yet |")
    lines.append("")
    return lines


def _size_section(result: Result) -> list[str]:
    """What size was run, what it cost, and what the run store held."""
    s = result.settings
    main = result.group("main")
    n = min(len(m.episodes) for m in main)
    cost = {v: sum(m.seconds for m in main if m.cell.speed == v) for v in SPEEDS}
    chunks = sum(m.chunks for m in result.measured)
    stored = sum(m.stored for m in result.measured)
    lines = [
        "## Size of this run",
        "",
        f"{_main_size(result)} test episodes per "
        + ("measured " if result.partial else "")
        + "cell of the main table"
        + (
            ""
            if n >= EPISODES
            else f" (**this report is labelled with that size: the full size is {EPISODES:,}**)"
        )
        + f", {s['seeds']} training seed(s) for each decomposition, each measured at that size; "
        f"{s['ablation_episodes']:,} episodes per cell of everything else. A cell is measured in "
        f"chunks of up to {CHUNK:,} episodes (100 fields side by side, each chunk's worlds "
        "seeded from the test seed and the chunk's index, the same for every cell), each kept "
        f"in the run store as it ends: {chunks} chunks in all, {stored} of them read from the "
        f"store `{s['store']}`. The main table's chunks took {cost[QUARTER]:,.0f} s of wall "
        f"clock at 1/4 speed and {cost[1.0]:,.0f} s at full speed on {s['workers']} worker(s) "
        "(when they were run).",
        "",
        *_cells_table(result),
    ]
    return lines


def _changes_section(result: Result) -> list[str]:
    """What changed since the last report, and by how much."""
    lines = [
        "## What changed since the last report",
        "",
        "- **A's pass** ends at rest at the receiver: the framework's `getKickSpeedToTravel` "
        "for an end speed of zero, the kick speed proportional to the distance (lines 1396 "
        "and 1407); the last report used the framework's pass end speed of 1.2 m per cycle, "
        "which A's receiver cannot stop (now an ablation).",
        "- **The sensors' noise**: every player sees the others and the ball as the server's "
        "visual sensor quantises them (distances, directions, distance and direction changes), "
        "read by the framework's world model (line 1391: noise 'in agents' actions and "
        "sensors'); the last report's players saw the true state (now an ablation).",
        "- **The takers' interception** follows the framework: each taker runs to the first "
        "reachable point of the ball's path as his world model predicts it, the world model "
        "taking a ball an opponent holds as at rest; the last report's takers ran at the "
        "ball's true position whenever a keeper had it within kickable distance. The "
        "keepers' world models take a ball a taker holds as at rest too.",
        "- **Ball-player collisions** can be switched on (the server's model; off in the "
        "headline, line 1387); the framework's check that a kick would hit the kicker is "
        "now kept.",
        f"- **Size**: {_main_size(result)} episodes per main cell and "
        f"{result.settings['seeds']} training seeds, against 200 episodes and seed 0 in the "
        "last report's main table.",
        "",
        "The last report's main table (200 episodes per cell) beside this one's:",
        "",
        "| keepers | takers | last report (s) | this report (s) | change (s) |",
        "| --- | --- | ---: | ---: | ---: |",
    ]
    for t in MAIN:
        for s in SPEEDS:
            r = _main_row(result, t.key, s)
            was = PREVIOUS[(t.key, s)]
            now = f"{r.seconds:.2f} | {r.seconds - was:+.2f}" if r is not None else f"{NOT_YET} |"
            lines.append(f"| {t.label} | {speed_name(s)} | {was:.2f} | {now} |")
    lines.append("")
    return lines


def _counts_section(result: Result) -> list[str]:
    b = result.behaviors
    others = any(b.sweep.values())
    lines = [
        "## Sample counts and bootstrapping rounds (beside Tables 6.1 and 6.2)",
        "",
        "Examples in each saved automaton (training seed "
        f"{result.settings['train_seed']}): *total* counts every example, the default "
        '"keep doing this" examples recorded after each change included, *provided* only '
        "the demonstrator's changes and explicit keep-doings. The dissertation's tables give one "
        "number per automaton, the examples of the final model (WaitForBall's 3 is a change, its "
        "default example and the change to Done, so its counts include default examples).",
        "",
        "| decomposition | automaton (dissertation's name) | dissertation | total | provided |"
        + (" other seeds (total) |" if others else ""),
        "| --- | --- | ---: | ---: | ---: |" + (" --- |" if others else ""),
    ]
    for d, published in PUBLISHED_COUNTS.items():
        t = b.trained[d]
        for name, n in published.items():
            c = t.counts[name]
            extra = ""
            if others:
                extra = " " + ", ".join(str(o.counts[name].total) for o in b.sweep[d]) + " |"
            lines.append(
                f"| {d} | `{name}` ({DISSERTATION_NAMES[name]}) | {n} | {c.total} | "
                f"{c.provided} |{extra}"
            )
        extra = ""
        if others:
            extra = " " + ", ".join(str(o.total.total) for o in b.sweep[d]) + " |"
        lines.append(
            f"| {d} | **all** | **{sum(published.values())}** | **{t.total.total}** | "
            f"**{t.total.provided}** |{extra}"
        )
    over = [
        f"`{name}` ({b.trained[d].counts[name].total} against {n})"
        for d, published in PUBLISHED_COUNTS.items()
        for name, n in published.items()
        if b.trained[d].counts[name].total > n
    ]
    totals = all(b.trained[d].total.total <= sum(p.values()) for d, p in PUBLISHED_COUNTS.items())
    seeds_over = [
        f"{d} with seed {o.seed} ({o.total.total} against {sum(p.values())})"
        for d, p in PUBLISHED_COUNTS.items()
        for o in b.sweep.get(d, ())
        if o.total.total > sum(p.values())
    ]
    lines += [
        "",
        (
            "Both decompositions used at most the dissertation's number of examples in all. "
            if totals
            else "At least one decomposition used more examples than the dissertation's in all. "
        )
        + (
            f"Automata above their own row: {', '.join(over)}."
            if over
            else "Every automaton is at or below its row."
        )
        + (
            " Trained with the other seeds, "
            + (
                f"these went over the dissertation's total: {', '.join(seeds_over)}."
                if seeds_over
                else "every decomposition stayed at or below the dissertation's total."
            )
            if others
            else ""
        ),
        "",
        "| decomposition | bootstrapping rounds (dissertation) | ours | top-level examples "
        "after each round (training seed) |",
        "| --- | ---: | ---: | --- |",
    ]
    for d in ("A", "B"):
        rounds = b.trained[d].rounds
        lines.append(
            f"| {d} | {PUBLISHED_ROUNDS[d]} (line {1416 if d == 'A' else 1465}) | "
            f"{len(rounds)} | {', '.join(str(r.counts.total) for r in rounds)} |"
        )
    lines.append("")
    return lines


def _main_table(result: Result) -> list[str]:
    lines = [
        "## Possession and passes (Tables 6.1 and 6.2's decompositions)",
        "",
        f"{_main_size(result)} episodes per cell"
        + (
            " (a run under way: each cell's count is under 'Size of this run')"
            if result.partial
            else ""
        )
        + " (the first to start in each chunk, so long episodes are not "
        "left out); mean possession time (the episode's length) and completed passes per "
        "episode with 95 % Student-t intervals, and the share of episodes the takers ended "
        "(the others ended with the ball out of the region). The decompositions' rows are "
        f"training seed {result.settings['train_seed']}'s; the rows 'over seeds' are the mean "
        "of every training seed's mean possession with a 95 % interval over seeds. The "
        "dissertation published one figure: decomposition A with the takers at 1/4 speed, "
        f"{PUBLISHED_A['seconds']} ± {PUBLISHED_A['half_width']} s and {PUBLISHED_A['passes']} "
        "passes per episode over 200 episodes (line 1420); for B only that it was 'clearly "
        "superior' (line 1469).",
        "",
        "| keepers | "
        + " | ".join(f"{speed_name(s)}: possession (s) | passes | taken" for s in SPEEDS)
        + " | dissertation (1/4 speed) |",
        "| --- |" + " ---: | ---: | ---: |" * len(SPEEDS) + " --- |",
    ]
    published = {
        "A": f"{PUBLISHED_A['seconds']} ± {PUBLISHED_A['half_width']} s, "
        f"{PUBLISHED_A['passes']} passes",
        "B": "'clearly superior' to A (no figure)",
    }
    for t in MAIN:
        cells = [_main_row(result, t.key, s) for s in SPEEDS]
        lines.append(
            f"| {t.label} | "
            + " | ".join(_cells_or_not(c) for c in cells)
            + f" | {published.get(t.key, '')} |"
        )
        if t.key in TRAINED and len(result.behaviors.seeds(t.key)) > 1:
            sp = [spread(result, t.key, s) for s in SPEEDS]
            values = [
                v
                for x in sp
                for v in (
                    ci(x.mean, x.half_width)
                    + (f" ({_seeds(len(x.seeds))})" if result.partial else "")
                    if x.seeds
                    else NOT_YET,
                    "",
                    "",
                )
            ]
            lines.append(
                f"| {t.key}, over {len(result.behaviors.seeds(t.key))} training seeds | "
                + " | ".join(values)
                + " | |"
            )
    for key in ("A-rules", "B-rules"):
        if any(c.group == "rules" and c.treatment.key == key for c in result.missing):
            lines.append(f"| {LABEL[key]} ({NOT_YET}) |" + " |" * (3 * len(SPEEDS) + 1))
            continue
        rules = [row(result.cell("rules", key, s)) for s in SPEEDS]
        lines.append(
            f"| {LABEL[key]} ({rules[0].n:,} episodes) | "
            + " | ".join(cells_text(c) for c in rules)
            + " | |"
        )
    lines.append("")
    return lines


def _beside(result: Result, ts: Sequence[Test]) -> list[str]:
    by_speed = {(t.a, t.b, t.speed): t for t in ts}
    lines = ["## Beside the dissertation", ""]
    if _main_row(result, "A", QUARTER) is None:
        lines.append(f"- **Decomposition A, takers at 1/4 speed**: {NOT_YET}.")
    else:
        lines += _beside_a(result)
    for speed in SPEEDS:
        t = by_speed.get(("A", "B", speed))
        if t is None:
            lines.append(
                f"- **Decomposition B against A, takers at {speed_name(speed)}**: {NOT_YET}."
            )
            continue
        ra, rb = (row(main_cell(result, k, speed)) for k in ("A", "B"))
        verdict = "significantly" if t.significant else "not significantly"
        lines.append(
            f"- **Decomposition B against A, takers at {speed_name(speed)}** (line 1469: the "
            f'second experiment "clearly superior"): B {ci(rb.seconds, rb.seconds_hw)} s, A '
            f"{ci(ra.seconds, ra.seconds_hw)} s; {LABEL[t.better].split(' (')[0]} is better, "
            f"{verdict} (Welch, Bonferroni-corrected p = {p_text(t.p_bonferroni)})."
        )
    lines.append("")
    return lines


def _beside_a(result: Result) -> list[str]:
    """Decomposition A at 1/4 speed against line 1420."""
    a, p = against_published(result)
    pub = PUBLISHED_A
    rel = "below" if a.seconds < pub["seconds"] else "above"
    inside = abs(a.seconds - pub["seconds"]) <= a.seconds_hw + pub["half_width"]
    return [
        f"- **Decomposition A, takers at 1/4 speed** (line 1420: {pub['seconds']} ± "
        f"{pub['half_width']} s, {pub['passes']} passes per episode): ours held the ball "
        f"{ci(a.seconds, a.seconds_hw)} s with {ci(a.passes, a.passes_hw)} passes, "
        f"{abs(a.seconds - pub['seconds']):.1f} s {rel} the published mean (one-sample t-test "
        f"against {pub['seconds']} s: p = {p_text(p)}); the two intervals "
        + ("overlap." if inside else "do not overlap."),
    ]


def _tests_table(ts: Sequence[Test]) -> list[str]:
    lines = [
        "## Welch tests",
        "",
        f"Two-sided Welch t-tests on possession time, {len(COMPARISONS) * len(SPEEDS)} "
        f"comparisons ({len(COMPARISONS)} at each speed, the decompositions with the training "
        "seed), Bonferroni-corrected over all of them; significant means a corrected p below "
        "0.05."
        + (
            f" In this partial report {len(ts)} of them have both cells measured."
            if len(ts) < len(COMPARISONS) * len(SPEEDS)
            else ""
        ),
        "",
        "| takers | comparison | difference (s) | t | p (corrected) | better | significant |",
        "| --- | --- | ---: | ---: | ---: | --- | --- |",
    ]
    for t in ts:
        lines.append(
            f"| {speed_name(t.speed)} | {t.a} vs {t.b} | {t.diff:+.2f} | {t.t:.2f} | "
            f"{p_text(t.p_bonferroni)} | {t.better} | {'yes' if t.significant else 'no'} |"
        )
    lines.append("")
    return lines


def _framework_section(result: Result) -> list[str]:
    hand = row(main_cell(result, "hand-coded", 1.0))
    return [
        "## The hand-coded keepers beside the framework's published figures",
        "",
        "Our framework keepers (`HandCodedAgent`) hold the ball "
        f"{ci(hand.seconds, hand.seconds_hw)} s with the takers at full speed. The framework's "
        "papers (Stone, Sutton and Kuhlmann "
        "2005, Adaptive Behavior; Stone, Kuhlmann, Taylor and Liu 2006, RoboCup 2005) report "
        "their benchmark policies' possession times for 3 v 2 on 20 x 20 m, but no stored copy "
        "of either paper's figures could be found, so they are not quoted here (and nothing is "
        "compared with them). What still differs from the framework on the real server: every "
        "player sees every cycle (the server's see messages come every 150 ms); the framework "
        "world model's filters beyond the ball's velocity averaging (confidence, the own "
        "position from flags, the kicker's prediction of his own kick) are left out; the "
        "takers do not prefer the previous cycle's interception point; the framework's "
        "cycle-by-cycle simulation of an intercept is computed in closed form; 'fastest to the "
        "ball' uses the same closed form (`docs/keepaway.md`).",
        "",
    ]


def _seeds_section(result: Result) -> list[str]:
    b = result.behaviors
    if not any(b.sweep.values()):
        return []
    lines = [
        "## How much depends on the training seed",
        "",
        "Each decomposition trained with every seed (the same demonstrators, other scenes), "
        "each measured as in the main table; the mean over seeds of each seed's mean "
        "possession, with a 95 % interval over seeds.",
        "",
        "| decomposition | takers | seeds | mean possession per seed (s) | over seeds (s) |",
        "| --- | --- | --- | --- | ---: |",
    ]
    for d in ("A", "B"):
        for s in SPEEDS:
            sp = spread(result, d, s)
            if not sp.seeds:
                lines.append(f"| {d} | {speed_name(s)} | {NOT_YET} | | |")
                continue
            lines.append(
                f"| {d} | {speed_name(s)} | {', '.join(map(str, sp.seeds))} | "
                f"{', '.join(f'{v:.2f}' for v in sp.means)} | {ci(sp.mean, sp.half_width)} |"
            )
    lines.append("")
    return lines


CHOICES = """## Choices the text leaves open

- **Thresholds of Figure 6.1** (not in the text): `approach-ball` dashes fast beyond 5 m,
  medium beyond 2.5 m, slow beyond 0.9 m and stops within 0.9 m; `goto-ball` turns when the
  ball is more than 20 degrees off the body; `control-ball` passes once a taker is within 5 m
  (the framework's hand-coded keeper's threshold). B's are the dissertation's (4 m, 6 m).
- **The passes' end speed**: A's pass stops the ball at the receiver (the framework's
  zero-end-speed branch, the only one proportional to the distance, lines 1396 and 1407); B's
  PassAndYell is the framework's pass (end speed 1.2). The other readings are ablations.
- **The noise** is the server's (line 1391), what applies with a 360-degree view.
- **The demonstrators** are rules a human would follow (`hitab.domains.keepaway.teachers`);
  watching the learned automaton, they accept a decision that their rule would make with every
  threshold up to 15 % off, and correct only the transitions the current round teaches.
- **Training**: each lower automaton on one keeper among two idle teammates, one demonstration
  then corrections until two episodes in a row need none, in scenes a demonstrator sets up by
  hand (the ball placed or rolled, the takers put far away or close, the ball taken away to
  show `fail`); A with the takers at 1/4 speed (line 1420), B at full speed (line 1469).
- **Relevant state** (line 1383): the pairs of top-level states the trainee's teammates must be
  in for an example to be recorded, per round (`docs/keepaway.md`).
- **Freeze** is one-shot (one kick), and B's `freeze-and-hold` freezes the ball again before
  `done` (above).
- **Episodes** start where the referee puts the players (the server's keepaway reset) and end
  when the takers have had the ball for 4 cycles or it leaves the region; the first episodes
  to start are measured, in fields played side by side.
"""


def report_markdown(result: Result) -> str:
    """The markdown report."""
    s = result.settings
    ts = welch_tests(result)
    lines = [
        "# Keepaway with behavior bootstrapping (dissertation chapter 6)",
        "",
        f"Generated by `{s['command']}` (`hitab.experiments.keepaway`) "
        + (
            "from the chunks in its run store, running none"
            + (f" (measured by the code of digest `{s['code'][:12]}`)" if s.get("code") else "")
            if s.get("stored_only")
            else f"in {result.seconds / 60:.0f} minutes on {s['workers']} worker process(es)"
        )
        + f"; every number below is measured by that code (training seed {s['train_seed']}, "
        f"test seed {s['test_seed']}).",
        "",
        "Three keepers keep the ball from two takers in a 20 x 20 m region of a 2-D simulation "
        "of the RoboCup soccer server's keepaway mode, with the server's noise of actions and "
        "sensors ([docs/keepaway.md](../keepaway.md)). Decomposition A (lines 1393-1428, "
        "Figure 6.1) and decomposition B (lines 1436-1478, Figure 6.2) are trained by scripted "
        "demonstrators through training sessions, the top levels by behavior bootstrapping in "
        "the dissertation's order; the baselines are the keepaway framework's Random, Always "
        "Hold and hand-coded keepers.",
        "",
        *_partial_lines(result),
        *_size_section(result),
        *_changes_section(result),
        *_counts_section(result),
        *_main_table(result),
        *_beside(result, ts),
        *_tests_table(ts),
        *measured_or_not(
            "## The hand-coded keepers beside the framework's published figures",
            _framework_section,
            result,
        ),
        *measured_or_not("## Bootstrapping, measured", bootstrap_section, result),
        *findings(result),
        *_seeds_section(result),
        "## Episode lengths",
        "",
        "![episode lengths](keepaway/episode-lengths.png)",
        "",
        CHOICES,
        "## Files",
        "",
        "- `keepaway/episodes.csv.gz`: every measured episode (group, keepers, variant, takers' "
        "speed, settings, field, seconds, passes, taken);",
        "- `keepaway/summary.json`: every cell's summary, the tests, the sample counts;",
        "- `keepaway/behaviors.json`: the trained automata (each a `hitab.automaton/1` "
        "document, with the top level after every round and the controls), which "
        "`--behaviors` reuses;",
        "- `keepaway/episode-lengths.png`: the histogram above.",
        "",
    ]
    return "\n".join(lines)


def _histogram(result: Result, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0), sharey=True)
    for ax, speed in zip(axes, SPEEDS, strict=True):
        have = [t for t in MAIN if _main_row(result, t.key, speed) is not None]
        cells = [main_cell(result, t.key, speed) for t in have]
        if not cells:
            ax.set_title(f"takers at {speed_name(speed)}: {NOT_YET}", fontsize=9)
            continue
        top = max(float(m.episodes.seconds.max()) for m in cells)
        bins = np.geomspace(0.5, max(top, 1.0) * 1.05, 40)
        for t, m in zip(have, cells, strict=True):
            x = m.episodes.seconds
            ax.hist(
                x, bins=bins, histtype="step", weights=np.full(len(x), 1 / len(x)), label=t.label
            )
        ax.set_xscale("log")
        ax.set_xlabel("episode length (s, log scale)")
        sizes = sorted({len(m.episodes) for m in cells})
        each = f"{sizes[0]:,}" if len(sizes) == 1 else f"{sizes[0]:,} to {sizes[-1]:,}"
        ax.set_title(f"takers at {speed_name(speed)}, {each} episodes each", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("fraction of episodes")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _finite(obj: Any) -> Any:
    """JSON-able: NaN and infinities (an interval of one value, a test without spread) as
    None."""
    if isinstance(obj, float):
        return obj if np.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    return obj


def _summary(result: Result) -> dict[str, Any]:
    ts = welch_tests(result)
    return {
        "settings": dict(result.settings),
        "seconds": result.seconds,
        "cells": [
            {
                "group": m.cell.group,
                "keepers": m.cell.treatment.key,
                "label": m.cell.treatment.label,
                "variant": m.cell.variant,
                "taker_speed": m.cell.speed,
                "settings": m.cell.settings.to_dict(),
                "measured_in_s": m.seconds,
                "chunks": m.chunks,
                "episodes_planned": max(m.planned, len(m.episodes)),
                "chunks_from_store": m.stored,
                **asdict(row(m)),
            }
            for m in result.measured
        ],
        "not_measured": [c.key for c in result.missing],
        "tests": [{**asdict(t), "significant": t.significant} for t in ts],
        "counts": {
            d: {
                f"seed {t.seed}": {
                    k: {"total": c.total, "provided": c.provided} for k, c in t.counts.items()
                }
                for t in result.behaviors.seeds(d)
            }
            for d in result.behaviors.trained
        },
        "published": {"A_quarter_speed": PUBLISHED_A, "counts": PUBLISHED_COUNTS},
    }


def _episodes_csv(measured: Sequence[Measured], path: Path) -> None:
    with gzip.open(path, "wt", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                *("group", "keepers", "variant", "taker_speed", "settings", "field"),
                *("seconds", "passes", "taken"),
            ]
        )
        for m in measured:
            c, e = m.cell, m.episodes
            cell = (c.group, c.treatment.key, c.variant, c.speed, c.settings.label())
            for f, s, p, t in zip(e.field, e.seconds, e.passes, e.taken, strict=True):
                w.writerow([*cell, int(f), f"{s:.1f}", int(p), int(t)])


def write_report(result: Result, out: Path) -> list[Path]:
    """Write ``keepaway.md`` and ``keepaway/`` under ``out``; return the files written."""
    folder = out / "keepaway"
    folder.mkdir(parents=True, exist_ok=True)
    md = out / "keepaway.md"
    md.write_text(report_markdown(result))
    summary = folder / "summary.json"
    summary.write_text(json.dumps(_finite(_summary(result)), indent=1, allow_nan=False) + "\n")
    behaviors = folder / "behaviors.json"
    behaviors.write_text(json.dumps(result.behaviors.to_dict()) + "\n")
    episodes = folder / "episodes.csv.gz"
    _episodes_csv(result.measured, episodes)
    png = folder / "episode-lengths.png"
    _histogram(result, png)
    return [md, summary, behaviors, episodes, png]


__all__ = ["report_markdown", "write_report"]
