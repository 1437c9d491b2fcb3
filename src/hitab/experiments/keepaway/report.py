"""The keepaway experiment's report: ``keepaway.md`` beside the dissertation's figures, and its
data (``keepaway/``: every episode as CSV, the summary as JSON, the trained behaviors, the
histogram of episode lengths).

Every number in the markdown is computed here from the measured cells; the sentences that
compare figures choose their words (higher, lower, significant or not) from the figures.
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

from hitab.domains.keepaway.skills import PASS_END_SPEED
from hitab.domains.keepaway.teachers import Thresholds
from hitab.domains.keepaway.training import CONTROL_EPISODES, RELEVANT, TRAIN_SPEED, Trained
from hitab.domains.keepaway.world import Episodes
from hitab.experiments import stats
from hitab.experiments.keepaway.analysis import (
    Row,
    Test,
    against_published,
    row,
    spread,
    welch_tests,
)
from hitab.experiments.keepaway.design import (
    COMPARISONS,
    DISSERTATION_NAMES,
    FULL,
    MAIN,
    PASS_SPEEDS,
    PUBLISHED_A,
    PUBLISHED_COUNTS,
    QUARTER,
    RULES,
    SLOW_PASS,
    SPEEDS,
)
from hitab.experiments.keepaway.run import Measured, Result

LABEL = {t.key: t.label for t in (*MAIN, *RULES.values())}


def _speed(speed: float) -> str:
    return (
        "full speed" if speed == FULL else f"{speed:g} speed" if speed != QUARTER else "1/4 speed"
    )


def _ci(value: float, hw: float, digits: int = 2) -> str:
    if np.isnan(hw):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {hw:.{digits}f}"


def _p(p: float) -> str:
    return "< 1e-300" if p == 0 else f"{p:.2g}"


def _cells(r: Row) -> str:
    return f"{_ci(r.seconds, r.seconds_hw)} | {_ci(r.passes, r.passes_hw)} | {r.taken:.0%}"


def _counts_section(result: Result) -> list[str]:
    b = result.behaviors
    lines = [
        "## Sample counts (beside Tables 6.1 and 6.2)",
        "",
        "Examples in each saved automaton (training seed "
        f"{result.settings['train_seed']}): *total* counts every example, the default "
        '"keep doing this" examples recorded after each change included, *provided* only '
        "the demonstrator's changes and explicit keep-doings. The dissertation's tables give one "
        "number per automaton, the examples of the final model (WaitForBall's 3 is a change, its "
        "default example and the change to Done, so its counts include default examples).",
        "",
        "| decomposition | automaton (dissertation's name) | dissertation | total | provided |"
        + (" other seeds (total) |" if any(b.sweep.values()) else ""),
        "| --- | --- | ---: | ---: | ---: |" + (" --- |" if any(b.sweep.values()) else ""),
    ]
    for d, published in PUBLISHED_COUNTS.items():
        t = b.trained[d]
        for name, n in published.items():
            c = t.counts[name]
            extra = ""
            if any(b.sweep.values()):
                extra = " " + ", ".join(str(o.counts[name].total) for o in b.sweep[d]) + " |"
            lines.append(
                f"| {d} | `{name}` ({DISSERTATION_NAMES[name]}) | {n} | {c.total} | "
                f"{c.provided} |{extra}"
            )
        extra = ""
        if any(b.sweep.values()):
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
    others = ""
    if any(b.sweep.values()):
        others = " Trained with the other seeds, " + (
            f"these went over the dissertation's total: {', '.join(seeds_over)}."
            if seeds_over
            else "every decomposition stayed at or below the dissertation's total."
        )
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
        + others,
        "",
    ]
    return lines


def _main_table(result: Result, group: str, title: str, rules: bool) -> list[str]:
    speeds = [s for s in SPEEDS if any(m.cell.speed == s for m in result.group(group))]
    counts = {s: len(result.cell(group, MAIN[0].key, s).episodes) for s in speeds}
    each = (
        f"{counts[speeds[0]]} episodes per treatment"
        if len(set(counts.values())) == 1
        else ", ".join(f"{n} episodes per treatment at {_speed(s)}" for s, n in counts.items())
    )
    missing = [s for s in SPEEDS if s not in speeds]
    lines = [
        f"## {title}",
        "",
        f"{each} (the first to start, so long episodes are not left out); mean possession time "
        "(the episode's length) and completed passes per episode with 95 % Student-t "
        "intervals, and the share of episodes the takers ended (the others ended with the "
        "ball out of the region)."
        + "".join(f" Not run with the takers at {_speed(s)} (see the settings)." for s in missing),
        "",
        "| keepers | "
        + " | ".join(f"{_speed(s)}: possession (s) | passes | taken" for s in speeds)
        + " |",
        "| --- |" + " ---: | ---: | ---: |" * len(speeds),
    ]
    keys = [t.key for t in MAIN]
    rows = [(k, group) for k in keys] + (
        [("A-rules", "rules"), ("B-rules", "rules")] if rules else []
    )
    for key, g in rows:
        cells = [row(result.cell(g, key, s)) for s in speeds]
        lines.append(f"| {LABEL[key]} | " + " | ".join(_cells(c) for c in cells) + " |")
    lines.append("")
    return lines


def _beside(result: Result, ts: Sequence[Test]) -> list[str]:
    a, p = against_published(result)
    pub = PUBLISHED_A
    rel = "below" if a.seconds < pub["seconds"] else "above"
    by_speed = {(t.a, t.b, t.speed): t for t in ts}
    lines = [
        "## Beside the dissertation",
        "",
        f"- **Decomposition A, takers at 1/4 speed** (line 1420: {pub['seconds']} ± "
        f"{pub['half_width']} s, {pub['passes']} passes per episode): ours held the ball "
        f"{_ci(a.seconds, a.seconds_hw)} s with {_ci(a.passes, a.passes_hw)} passes, "
        f"{abs(a.seconds - pub['seconds']):.1f} s {rel} the published mean (one-sample t-test "
        f"against {pub['seconds']} s: p = {_p(p)}). Why, measured, is under *Findings*.",
    ]
    for speed in SPEEDS:
        t = by_speed[("A", "B", speed)]
        ra, rb = (row(result.cell("main", k, speed)) for k in ("A", "B"))
        verdict = "significantly" if t.significant else "not significantly"
        lines.append(
            f"- **Decomposition B against A, takers at {_speed(speed)}** (line 1469: the "
            f'second experiment "clearly superior"): B {_ci(rb.seconds, rb.seconds_hw)} s, A '
            f"{_ci(ra.seconds, ra.seconds_hw)} s; {LABEL[t.better].split(' (')[0]} is better, "
            f"{verdict} (Welch, Bonferroni-corrected p = {_p(t.p_bonferroni)})."
        )
    lines.append("")
    return lines


def _tests_table(ts: Sequence[Test]) -> list[str]:
    lines = [
        "## Welch tests",
        "",
        f"Two-sided Welch t-tests on possession time, {len(ts)} comparisons "
        f"({len(COMPARISONS)} at each speed), Bonferroni-corrected over all of them; "
        "significant means a corrected p below 0.05.",
        "",
        "| takers | comparison | difference (s) | t | p (corrected) | better | significant |",
        "| --- | --- | ---: | ---: | ---: | --- | --- |",
    ]
    for t in ts:
        lines.append(
            f"| {_speed(t.speed)} | {t.a} vs {t.b} | {t.diff:+.2f} | {t.t:.2f} | "
            f"{_p(t.p_bonferroni)} | {t.better} | {'yes' if t.significant else 'no'} |"
        )
    lines.append("")
    return lines


def _bootstrap_section(result: Result) -> list[str]:
    b = result.behaviors
    lines = [
        "## Bootstrapping, measured",
        "",
        "The top level as it stood after each round of bootstrapping, copied to all three "
        "keepers, against the same demonstrator showing the whole top level to one keeper among "
        "idle teammates, no rounds, until it had recorded as many examples (the lower automata "
        "are the same in both). Each is measured with the takers at the speed it was trained "
        f"at (A: 1/4, B: full), and A also with passes that arrive at {SLOW_PASS} m per cycle "
        "(see *Findings*: with the framework's passes A's receivers cannot stop the ball, so "
        "A's top level has little to coordinate).",
        "",
        "| decomposition | top level | relevant when the teammates are in | top-level examples "
        "| pass end speed | possession (s) | passes | taken |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for d in ("A", "B"):
        speeds = [(TRAIN_SPEED[d], PASS_END_SPEED)] + ([(QUARTER, SLOW_PASS)] if d == "A" else [])
        for speed, es in speeds:
            for r in b.trained[d].rounds:
                m = result.cell("rounds", f"{d}-round{r.round}", speed, pass_end_speed=es)
                relevant = RELEVANT[d][r.round].describe()
                lines.append(
                    f"| {d} | after round {r.round} (trainee {r.trainee}) | {relevant} | "
                    f"{r.counts.total} | {es:g} | {_cells(row(m))} |"
                )
            m = result.cell("no-bootstrap", f"{d}-no-bootstrap", speed, pass_end_speed=es)
            top = list(b.controls[d].counts)[-1]
            lines.append(
                f"| {d} | without bootstrapping | (always: idle teammates) | "
                f"{b.controls[d].counts[top].total} | {es:g} | {_cells(row(m))} |"
            )
    lines.append("")
    for d in ("A", "B"):
        speeds = [(TRAIN_SPEED[d], PASS_END_SPEED)] + ([(QUARTER, SLOW_PASS)] if d == "A" else [])
        for speed, es in speeds:
            last = b.trained[d].rounds[-1].round
            x = result.cell("rounds", f"{d}-round{last}", speed, pass_end_speed=es).episodes
            y = result.cell("no-bootstrap", f"{d}-no-bootstrap", speed, pass_end_speed=es).episodes
            _, p = stats.welch(x.seconds, y.seconds)
            diff = float(np.mean(x.seconds) - np.mean(y.seconds))
            word = "longer" if diff > 0 else "shorter"
            sig = "significant" if p < 1 - stats.CONFIDENCE else "not significant"
            lines.append(
                f"- {d} ({_speed(speed)}, passes arriving at {es:g} m/cycle): the bootstrapped "
                f"top level keeps the ball {abs(diff):.2f} s {word} than the one trained without "
                f"rounds (Welch p = {_p(p)}, {sig}, uncorrected)."
            )
            same = [
                r.round
                for r in b.trained[d].rounds
                if _same_episodes(
                    y,
                    result.cell("rounds", f"{d}-round{r.round}", speed, pass_end_speed=es).episodes,
                )
            ]
            if same:
                lines.append(
                    "  Without rounds the top level played exactly the episodes it played "
                    f"after round {' and after round '.join(map(str, same))} (every episode's "
                    "length, passes and end the same)."
                )
    lines.append("")
    for d in ("A", "B"):
        boot, control = b.trained[d], b.controls[d]
        top = list(boot.counts)[-1]
        n_boot, n_control = boot.counts[top].total, control.counts[top].total
        yb, yc = _yelled(boot), _yelled(control)
        lines.append(
            f"- {d}: the control holds {n_control} top-level examples against the "
            f"bootstrapped {n_boot}"
            + (
                f" (it had up to {CONTROL_EPISODES} episodes, its demonstrator correcting, to "
                f"reach {n_boot})"
                if n_control < n_boot
                else ""
            )
            + f"; {yc} of its examples were recorded while the trainee had been yelled at, "
            f"against {yb} of the bootstrapped top level's"
            + (
                " (among idle teammates nobody passes to the trainee, so what to do when yelled "
                "at cannot be shown)."
                if yc == 0 < yb
                else "."
            )
        )
    lines.append("")
    return lines


def _same_episodes(x: Episodes, y: Episodes) -> bool:
    return len(x) == len(y) and all(
        np.array_equal(getattr(x, k), getattr(y, k)) for k in ("seconds", "passes", "taken")
    )


def _yelled(trained: Trained) -> int:
    """Examples of the top level recorded while ``i-was-yelled-at`` was true."""
    top = list(trained.counts)[-1]
    automata = {a["name"]: a for a in trained.document["automata"]}
    return sum(1 for e in automata[top]["examples"] if e["values"].get("i-was-yelled-at"))


def _ablations(result: Result) -> list[str]:
    q = QUARTER
    a_rules = row(result.cell("rules", "A-rules", q))
    a = row(result.cell("main", "A", q))
    _, p_rules = stats.welch(
        result.cell("main", "A", q).episodes.seconds,
        result.cell("rules", "A-rules", q).episodes.seconds,
    )
    rules_word = (
        "not significantly different"
        if p_rules >= 1 - stats.CONFIDENCE
        else "significantly better"
        if a_rules.seconds > a.seconds
        else "significantly worse"
    )
    lines = [
        "## Findings, and the measurements behind them",
        "",
        "### Decomposition A: the receiver cannot stop the ball",
        "",
        "Decomposition A's keepers have no kick but `pass`: a receiver goes to the ball "
        "(`goto-ball`), stops once it is kickable and waits for a taker. The framework's pass "
        f"brings the ball to the receiver at {PASS_END_SPEED} m per cycle (kickTo's end speed), "
        "the players cannot collide with the ball (line 1389), so the ball rolls past the "
        "stopped receiver and, decaying by 0.94 a cycle, on for some 19 m: out of the region. "
        f"At 1/4 speed {1 - a.taken:.0%} of A's episodes end with the ball out and A completes "
        f"{a.passes:.2f} passes per episode. The demonstrator's own rules run directly are "
        f"{rules_word} ({_ci(a_rules.seconds, a_rules.seconds_hw)} s against "
        f"{_ci(a.seconds, a.seconds_hw)} s, Welch p = {_p(p_rules)}, uncorrected), so what "
        "limits A is measured on the rules as well as on the trained automata. Lowering only "
        "the pass's end speed (an ablation: the "
        "dissertation's pass had kick strength 'proportional to the distance' with friction, "
        "from the UT code, line 1407, but its end speed is not given):",
        "",
        "| pass end speed (m/cycle) | A, rules: possession (s) | passes | taken | A, trained: "
        "possession (s) | passes | taken |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for es in PASS_SPEEDS:
        if es == PASS_END_SPEED:
            rr, tr = a_rules, a
        else:
            rr = row(result.cell("pass-speed", "A-rules", q, pass_end_speed=es))
            tr = row(result.cell("pass-speed", "A", q, pass_end_speed=es))
        lines.append(f"| {es:g} | {_cells(rr)} | {_cells(tr)} |")
    slow = row(result.cell("pass-speed", "A", q, pass_end_speed=SLOW_PASS))
    pub = PUBLISHED_A
    inside = abs(slow.seconds - pub["seconds"]) <= slow.seconds_hw + pub["half_width"]
    lines += [
        "",
        f"With passes arriving at {SLOW_PASS} m per cycle the same trained automata keep the "
        f"ball {_ci(slow.seconds, slow.seconds_hw)} s with {slow.passes:.2f} passes, "
        + (
            "an interval that overlaps the published one"
            if inside
            else "an interval that does not overlap the published one"
        )
        + f" ({pub['seconds']} ± {pub['half_width']} s, {pub['passes']} passes). This is an "
        "explanation, not a result: the main table keeps the framework's pass.",
        "",
    ]
    ot = [row(result.cell("one-touch", "A-one-touch", s)) for s in SPEEDS]
    lines += [
        "Passing as soon as the ball is kickable instead of waiting for a taker within "
        f"{Thresholds().pass_within:g} m (A's rules, one-touch): "
        f"{_ci(ot[0].seconds, ot[0].seconds_hw)} s at full speed, "
        f"{_ci(ot[1].seconds, ot[1].seconds_hw)} s at 1/4 speed, with "
        f"{ot[1].passes:.1f} passes, {ot[1].taken:.0%} of the episodes ended by the takers "
        "(the others by the ball leaving the region).",
        "",
        "### Decomposition B: the demonstrator freezes the ball before letting go",
        "",
        "The framework's HoldBall keeps the ball by kicking it round the body every cycle: a "
        "hold stopped mid-swing lets the ball fly off at the swing's speed, and a flag costs "
        "the parent a cycle to notice. So B's demonstrator goes from `hold` to `freeze` (one "
        "kick that stops the ball) when a taker comes within 4 m, and only then to `done` "
        "(line 1451: 'first freezes the ball, and then if DefenderClose is true, transitions "
        "to Done'). The literal reading, `done` straight from `hold`, measured with the rules "
        "run directly:",
        "",
        "| rules | full speed: possession (s) | passes | taken | 1/4 speed: possession (s) | "
        "passes | taken |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for key, group in (("B-rules", "rules"), ("B-literal", "freeze")):
        cells = [row(result.cell(group, key, s)) for s in SPEEDS]
        lines.append(f"| {LABEL[key]} | " + " | ".join(_cells(c) for c in cells) + " |")
    lines += ["", "### What learning costs", ""]
    for d in ("A", "B"):
        for s in SPEEDS:
            x = result.cell("main", d, s).episodes.seconds
            y = result.cell("rules", f"{d}-rules", s).episodes.seconds
            _, p = stats.welch(x, y)
            lines.append(
                f"- {d} at {_speed(s)}: trained {np.mean(x):.2f} s, its demonstrator's rules "
                f"{np.mean(y):.2f} s (Welch p = {_p(p)}, uncorrected)."
            )
    lines.append("")
    return lines


def _seeds_section(result: Result) -> list[str]:
    b = result.behaviors
    if not any(b.sweep.values()):
        return []
    lines = [
        "## How much depends on the training seed",
        "",
        "Each decomposition trained again with other seeds (the same demonstrators, other "
        "scenes), each measured as in the main table; the mean over seeds of each seed's mean "
        "possession, with a 95 % interval over seeds.",
        "",
        "| decomposition | takers | seeds | mean possession per seed (s) | over seeds (s) |",
        "| --- | --- | --- | --- | ---: |",
    ]
    for d in ("A", "B"):
        seeds = [b.trained[d].seed, *(t.seed for t in b.sweep[d])]
        for s in SPEEDS:
            others = [result.cell("seeds", d, s, variant=f"seed {t.seed}") for t in b.sweep[d]]
            sp = spread(result.cell("main", d, s), others, seeds)
            lines.append(
                f"| {d} | {_speed(s)} | {', '.join(map(str, sp.seeds))} | "
                f"{', '.join(f'{v:.2f}' for v in sp.means)} | {_ci(sp.mean, sp.half_width)} |"
            )
    lines.append("")
    return lines


CHOICES = """## Choices the text leaves open

- **Thresholds of Figure 6.1** (not in the text): `approach-ball` dashes fast beyond 5 m,
  medium beyond 2.5 m, slow beyond 0.9 m and stops within 0.9 m; `goto-ball` turns when the
  ball is more than 20 degrees off the body; `control-ball` passes once a taker is within 5 m
  (the framework's hand-coded keeper's threshold). B's are the dissertation's (4 m, 6 m).
- **The demonstrators** are rules a human would follow (`hitab.domains.keepaway.teachers`);
  watching the learned automaton, they accept a decision that their rule would make with every
  threshold up to 15 % off, and correct only the transitions the current round teaches.
- **Training**: each lower automaton on one keeper among two idle teammates, one demonstration
  then corrections until two episodes in a row need none, in scenes a demonstrator sets up by
  hand (the ball placed or rolled, the takers put far away or close, the ball taken away to
  show `fail`); A with the takers at 1/4 speed (line 1420), B at full speed (line 1469).
- **Relevant state** (line 1383): the pairs of top-level states the trainee's teammates must be
  in for an example to be recorded, per round (table above, and `docs/keepaway.md`).
- **Freeze** is one-shot (one kick), and B's `freeze-and-hold` freezes the ball again before
  `done` (above).
- **Episodes** start where the referee puts the players (the server's keepaway reset) and end
  when the takers have had the ball for 4 cycles or it leaves the region; the first episodes
  to start are measured, in fields played side by side, all from one test seed.
"""


def _size_section(result: Result) -> list[str]:
    """What size was run, and what the long version's cells cost at each speed."""
    s = result.settings
    long = {FULL: s["long_episodes"], QUARTER: s.get("long_quarter", s["long_episodes"])}
    hand = {v: row(result.cell("main", "hand-coded", v)).seconds for v in SPEEDS}
    cost = {v: sum(m.seconds for m in result.group("main") if m.cell.speed == v) for v in SPEEDS}
    lines = [
        "## Size of this run",
        "",
        f"{s['episodes']} test episodes per treatment (the dissertation's count is 200, line "
        f"1418), {s['seeds']} training seed(s); the long version: "
        + ", ".join(
            f"{n:,} episodes per treatment at {_speed(v)}" if n else f"none at {_speed(v)}"
            for v, n in long.items()
        )
        + f" (the issue asks for 10,000 at both). With the takers at 1/4 speed the hand-coded "
        f"keepers' episodes are {hand[QUARTER] / hand[FULL]:.0f} times as long as at full speed "
        f"({hand[QUARTER]:.1f} s against {hand[FULL]:.1f} s), and the main table's cells took "
        f"{cost[QUARTER]:.0f} s at 1/4 speed against {cost[FULL]:.0f} s at full speed on "
        f"{s['workers']} worker(s).",
    ]
    if long[QUARTER] < long[FULL]:
        done = [m for m in result.group("long") if m.cell.speed == FULL]
        lines[-1] += (
            f" The long version at full speed took {sum(m.seconds for m in done):.0f} s; at 1/4 "
            "speed it was run smaller"
            + ("" if long[QUARTER] else " (not at all)")
            + " so that the whole experiment fits in about an hour on the project's shared "
            "two-core machine."
        )
    lines.append("")
    return lines


def report_markdown(result: Result) -> str:
    """The markdown report."""
    s = result.settings
    ts = welch_tests(result)
    lines = [
        "# Keepaway with behavior bootstrapping (dissertation chapter 6)",
        "",
        f"Generated by `{s['command']}` (`hitab.experiments.keepaway`) in "
        f"{result.seconds / 60:.0f} minutes on {s['workers']} worker process(es); every number "
        f"below is measured by that code (training seed {s['train_seed']}, test seed "
        f"{s['test_seed']}).",
        "",
        "Three keepers keep the ball from two takers in a 20 x 20 m region of a 2-D simulation "
        "of the RoboCup soccer server's keepaway mode ([docs/keepaway.md](../keepaway.md)). "
        "Decomposition A (lines 1393-1428, Figure 6.1) and decomposition B (lines 1436-1478, "
        "Figure 6.2) are trained by scripted demonstrators through training sessions, the "
        "top levels by behavior bootstrapping in the dissertation's order; the baselines are "
        "the keepaway framework's Random, Always Hold and hand-coded keepers.",
        "",
        *_size_section(result),
        *_counts_section(result),
        *_main_table(result, "main", "Possession and passes", rules=True),
        *_beside(result, ts),
        *_tests_table(ts),
    ]
    if result.group("long"):
        lines += _main_table(result, "long", "The long version", rules=False)
    lines += [
        *_bootstrap_section(result),
        *_ablations(result),
        *_seeds_section(result),
        "## Episode lengths",
        "",
        "![episode lengths](keepaway/episode-lengths.png)",
        "",
        CHOICES,
        "## Files",
        "",
        "- `keepaway/episodes.csv.gz`: every measured episode (group, keepers, variant, takers' "
        "speed, pass end speed, field, seconds, passes, taken);",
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
        long = any(m.cell.speed == speed for m in result.group("long"))
        cells = [result.cell("long" if long else "main", t.key, speed) for t in MAIN]
        top = max(float(m.episodes.seconds.max()) for m in cells)
        bins = np.geomspace(0.5, max(top, 1.0) * 1.05, 40)
        for t, m in zip(MAIN, cells, strict=True):
            x = m.episodes.seconds
            ax.hist(
                x, bins=bins, histtype="step", weights=np.full(len(x), 1 / len(x)), label=t.label
            )
        ax.set_xscale("log")
        ax.set_xlabel("episode length (s, log scale)")
        ax.set_title(
            f"takers at {_speed(speed)}, {len(cells[0].episodes)} episodes each", fontsize=9
        )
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
                "pass_end_speed": m.cell.pass_end_speed,
                "measured_in_s": m.seconds,
                **asdict(row(m)),
            }
            for m in result.measured
        ],
        "tests": [{**asdict(t), "significant": t.significant} for t in ts],
        "counts": {
            d: {k: {"total": c.total, "provided": c.provided} for k, c in t.counts.items()}
            for d, t in result.behaviors.trained.items()
        },
        "published": {"A_quarter_speed": PUBLISHED_A, "counts": PUBLISHED_COUNTS},
    }


def _episodes_csv(measured: Sequence[Measured], path: Path) -> None:
    with gzip.open(path, "wt", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                *("group", "keepers", "variant", "taker_speed", "pass_end_speed", "field"),
                *("seconds", "passes", "taken"),
            ]
        )
        for m in measured:
            c, e = m.cell, m.episodes
            for f, s, p, t in zip(e.field, e.seconds, e.passes, e.taken, strict=True):
                cell = (c.group, c.treatment.key, c.variant, c.speed, c.pass_end_speed)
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
