"""The keepaway report's findings: every ablation beside the headline it varies, and the
bootstrapping rounds against the control without them.

An ablation cell has :data:`~hitab.experiments.keepaway.design.ABLATION_EPISODES` episodes on
the worlds of the main cells' first chunk (the same seeds), so it is compared with the first
chunk of the headline cell it varies (:func:`first_chunk`): the same placements, the same
number of episodes. Every sentence's words (longer, significant or not) are chosen from the
figures.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from hitab import stats
from hitab.domains.keepaway.episodes import Episodes
from hitab.domains.keepaway.evaluation import Settings, Summary, summarise
from hitab.domains.keepaway.skills import PASS_END_SPEED
from hitab.domains.keepaway.teachers import Thresholds
from hitab.domains.keepaway.training import CONTROL_EPISODES, RELEVANT, TRAIN_SPEED, Trained
from hitab.experiments.keepaway.analysis import main_cell, row
from hitab.experiments.keepaway.design import (
    CHUNK,
    COLLISIONS,
    FRAMEWORK_PASS_A,
    HELD_PATH,
    NO_NOISE,
    NO_SENSOR_NOISE,
    QUARTER,
    SPEEDS,
    ZERO_PASS_B,
)
from hitab.experiments.keepaway.run import ROUND_CAP, Measured, MissingCellError, Result


def speed_name(speed: float) -> str:
    """ "full speed", "1/4 speed" or the factor."""
    return "full speed" if speed == 1.0 else "1/4 speed" if speed == QUARTER else f"{speed:g}"


def ci(value: float, hw: float, digits: int = 2) -> str:
    """``value ± hw`` (the value alone when there is no interval)."""
    if np.isnan(hw):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {hw:.{digits}f}"


def p_text(p: float) -> str:
    """A p-value in two significant digits (``< 1e-300`` for 0)."""
    return "< 1e-300" if p == 0 else f"{p:.2g}"


def cells_text(r: Summary) -> str:
    """Possession, passes and the share taken, as three table cells."""
    return f"{ci(r.seconds, r.seconds_hw)} | {ci(r.passes, r.passes_hw)} | {r.taken:.0%}"


def measured_or_not(
    title: str, section: Callable[[Result], list[str]], result: Result
) -> list[str]:
    """``section``'s lines, or, in a report of a run under way whose cells it needs are not
    measured yet, its ``title`` and a line saying so."""
    try:
        return section(result)
    except MissingCellError as e:
        if not result.missing:
            raise
        return [title, "", f"Not measured yet in this partial report: {e}.", ""]


def first_chunk(m: Measured) -> Episodes:
    """The episodes of a cell's first chunk (all of them for a cell of one chunk)."""
    return m.episodes.select(slice(0, min(len(m.episodes), CHUNK)))


def versus(x: Episodes, y: Episodes) -> str:
    """``x`` against ``y`` in words: the difference in mean possession and Welch's test."""
    _, p = stats.welch(x.seconds, y.seconds)
    diff = float(np.mean(x.seconds) - np.mean(y.seconds))
    word = "longer" if diff > 0 else "shorter"
    sig = "significant" if p < 1 - stats.CONFIDENCE else "not significant"
    return f"{abs(diff):.2f} s {word} (Welch p = {p_text(p)}, {sig}, uncorrected)"


def _headline(result: Result, key: str, speed: float) -> Episodes:
    """The first chunk of the headline cell of a treatment (a decomposition: training seed)."""
    if key.endswith("-rules"):
        return first_chunk(result.cell("rules", key, speed))
    return first_chunk(main_cell(result, key, speed))


def _variant_table(
    result: Result,
    rows: Sequence[tuple[str, str, str, Settings | None]],
) -> list[str]:
    """A table of (label, group, treatment key, settings or None for the headline) at both
    speeds; each row measured on the first chunk's worlds."""
    lines = [
        "| keepers | setting | "
        + " | ".join(f"{speed_name(s)}: possession (s) | passes | taken" for s in SPEEDS)
        + " |",
        "| --- | --- |" + " ---: | ---: | ---: |" * len(SPEEDS),
    ]
    for label, group, key, settings in rows:
        cells = []
        for s in SPEEDS:
            if settings is None:
                cells.append(summarise(_headline(result, key, s)))
            else:
                cells.append(row(result.cell(group, key, s, settings=settings)))
        what = "headline" if settings is None else settings.label()
        lines.append(f"| {label} | {what} | " + " | ".join(cells_text(c) for c in cells) + " |")
    lines.append("")
    return lines


def _against(result: Result, group: str, key: str, settings: Settings) -> list[str]:
    """One sentence per speed: the ablation against its headline."""
    out = []
    for s in SPEEDS:
        x = result.cell(group, key, s, settings=settings).episodes
        out.append(
            f"- {key} at {speed_name(s)}, {settings.label()}: "
            f"{versus(x, _headline(result, key, s))} than the headline."
        )
    return out


def pass_section(result: Result) -> list[str]:
    """The passes' end speed: A's and B's readings."""
    a0 = summarise(_headline(result, "A", QUARTER))
    a12 = row(result.cell("pass", "A", QUARTER, settings=FRAMEWORK_PASS_A))
    lines = [
        "### The passes' end speed",
        "",
        "Line 1396 (and its footnote, line 1407) says A's Pass used a kick strength that "
        "'accounted for friction and was proportional to the distance between the passer and "
        "receiver', computed as in the UT code. The framework's `getKickSpeedToTravel` "
        "(`player/WorldModelHighLevel.cc`) has one branch with that property: for an end speed "
        "of zero it returns the distance x (1 - ball_decay), the first term of the infinite "
        "series, so the ball comes to rest at the receiver; its other branch (the framework's "
        f"own passes, `directPass`, end speed {PASS_END_SPEED} m per cycle) rounds the cycles of "
        "decay from the end speed back, which is not proportional to the distance. A's "
        "receiver can only stop himself (A has no kick but Pass), so the end speed decides "
        "whether a pass can be kept: the headline uses the zero-end-speed branch, the other "
        "reading is the ablation. B's PassAndYell is the framework's pass (the headline, end "
        f"speed {PASS_END_SPEED}); line 1442 words it 'enough velocity for the ball to stop near "
        "the receiver', read literally in the ablation (end speed 0).",
        "",
        *_variant_table(
            result,
            [
                ("decomposition A (trained)", "main", "A", None),
                ("decomposition A (trained)", "pass", "A", FRAMEWORK_PASS_A),
                ("A, the demonstrator's rules", "rules", "A-rules", None),
                ("A, the demonstrator's rules", "pass", "A-rules", FRAMEWORK_PASS_A),
                ("decomposition B (trained)", "main", "B", None),
                ("decomposition B (trained)", "pass", "B", ZERO_PASS_B),
            ],
        ),
        f"With the framework's pass A keeps the ball {ci(a12.seconds, a12.seconds_hw)} s at "
        f"1/4 speed, {1 - a12.taken:.0%} of its episodes ending with the ball out of the "
        f"region; with the zero-end-speed pass {ci(a0.seconds, a0.seconds_hw)} s, "
        f"{1 - a0.taken:.0%} out.",
        *_against(result, "pass", "A", FRAMEWORK_PASS_A),
        *_against(result, "pass", "B", ZERO_PASS_B),
        "",
    ]
    b_out = [1 - row(result.cell("pass", "B", s, settings=ZERO_PASS_B)).taken for s in SPEEDS]
    b_head = [1 - summarise(_headline(result, "B", s)).taken for s in SPEEDS]
    better = []
    for s in SPEEDS:
        x = result.cell("pass", "B", s, settings=ZERO_PASS_B).episodes.seconds
        y = _headline(result, "B", s).seconds
        _, p = stats.welch(x, y)
        better.append(p < 1 - stats.CONFIDENCE and float(np.mean(x)) > float(np.mean(y)))
    verdict = (
        "B's receiver, who intercepts the ball and freezes it (`get-ball`, `hold-and-pass`), "
        + (
            "keeps it significantly longer with passes that stop by themselves at "
            + " and ".join(speed_name(s) for s, b in zip(SPEEDS, better, strict=True) if b)
            if any(better)
            else "does not keep it significantly longer with passes that stop by themselves"
        )
    )
    lines += [
        verdict
        + ": with B's passes ending at 1.2 m per cycle "
        + ", ".join(
            f"{o:.0%} of B's episodes end with the ball out at {speed_name(s)}"
            for o, s in zip(b_head, SPEEDS, strict=True)
        )
        + ", against "
        + ", ".join(f"{o:.0%}" for o in b_out)
        + " with passes ending at rest.",
        "",
    ]
    return lines


ABLATED = (
    ("hand-coded (framework)", "hand-coded"),
    ("decomposition A (trained)", "A"),
    ("decomposition B (trained)", "B"),
)
"""The keepers the noise and collision ablations vary: (label, treatment key)."""


def _rows(group: str, variants: Sequence[Settings]) -> list[tuple[str, str, str, Settings | None]]:
    """For each of :data:`ABLATED`: its headline, then its cells of ``group`` with
    ``variants``."""
    rows: list[tuple[str, str, str, Settings | None]] = []
    for label, key in ABLATED:
        rows.append((label, "main", key, None))
        rows += [(label, group, key, v) for v in variants]
    return rows


def noise_section(result: Result) -> list[str]:
    """The server's noise: all of it, the actions' only, none."""
    rows = _rows("noise", (NO_SENSOR_NOISE, NO_NOISE))
    lines = [
        "### The server's noise",
        "",
        "Line 1391: the simulator 'injects random noise in agents' actions and sensors'. The "
        "headline has the server's noise: kicks (kick_rand), turns and movement of players "
        "(player_rand) and of the ball (ball_rand), and the quantisation of what players see "
        "(distances, directions and their changes; `docs/keepaway.md` lists each parameter "
        "with its default and source). Removing the sensors' quantisation only, and every "
        "noise:",
        "",
        *_variant_table(result, rows),
    ]
    for _, key in ABLATED:
        lines += _against(result, "noise", key, NO_SENSOR_NOISE)
        lines += _against(result, "noise", key, NO_NOISE)
    lines.append("")
    return lines


def takers_section(result: Result) -> list[str]:
    """The takers' view of a held ball."""
    lines = [
        "### The takers' view of a held ball",
        "",
        "The framework's takers intercept the ball's predicted path "
        "(`predictCommandToInterceptBall`), predicted from the ball's velocity as their world "
        "model has it; that world model sets the velocity to zero while an opponent has the "
        "ball within kickable distance (`WorldModelUpdate.cc` `calculateStateBall`), so the "
        "takers run at a held ball where it is. The ablation predicts the held ball's true "
        "path instead (HoldBall swings it round the holder every cycle):",
        "",
        *_variant_table(
            result,
            [
                ("hand-coded (framework)", "main", "hand-coded", None),
                ("hand-coded (framework)", "takers", "hand-coded", HELD_PATH),
                ("Always Hold", "main", "hold", None),
                ("Always Hold", "takers", "hold", HELD_PATH),
            ],
        ),
        *_against(result, "takers", "hand-coded", HELD_PATH),
        *_against(result, "takers", "hold", HELD_PATH),
        "",
    ]
    return lines


def collisions_section(result: Result) -> list[str]:
    """The server's ball-player collisions."""
    rows = _rows("collisions", (COLLISIONS,))
    lines = [
        "### Ball-player collisions",
        "",
        "The dissertation's agents 'cannot collide with the ball' (line 1387): the headline "
        "has no ball-player collisions. The server's model (`Stadium::collisions`: a ball "
        "inside a player and the player are both moved apart from their midpoint, and both "
        "velocities multiplied by -0.1), switched on:",
        "",
        *_variant_table(result, rows),
    ]
    for _, key in ABLATED:
        lines += _against(result, "collisions", key, COLLISIONS)
    lines.append("")
    return lines


def choices_section(result: Result) -> list[str]:
    """A's one-touch passing, B's literal freeze-and-hold, and what learning costs."""
    ot = [row(result.cell("one-touch", "A-one-touch", s)) for s in SPEEDS]
    lines = [
        "### Decomposition A passing at once",
        "",
        "Passing as soon as the ball is kickable instead of waiting for a taker within "
        f"{Thresholds().pass_within:g} m (A's rules, one-touch): "
        + ", ".join(
            f"{ci(r.seconds, r.seconds_hw)} s with {r.passes:.1f} passes at {speed_name(s)}"
            for r, s in zip(ot, SPEEDS, strict=True)
        )
        + "; "
        + ", ".join(
            f"{r.taken:.0%} of the episodes ended by the takers at {speed_name(s)}"
            for r, s in zip(ot, SPEEDS, strict=True)
        )
        + ".",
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
        "| rules | "
        + " | ".join(f"{speed_name(s)}: possession (s) | passes | taken" for s in SPEEDS)
        + " |",
        "| --- |" + " ---: | ---: | ---: |" * len(SPEEDS),
    ]
    for key, group, label in (
        ("B-rules", "rules", "B, the demonstrator's rules run directly"),
        ("B-literal", "freeze", "B's rules, freeze-and-hold done straight from hold"),
    ):
        cells = [row(result.cell(group, key, s)) for s in SPEEDS]
        lines.append(f"| {label} | " + " | ".join(cells_text(c) for c in cells) + " |")
    lines += ["", "### What learning costs", ""]
    for d in ("A", "B"):
        for s in SPEEDS:
            x = _headline(result, d, s)
            y = first_chunk(result.cell("rules", f"{d}-rules", s))
            lines.append(
                f"- {d} at {speed_name(s)}: trained {np.mean(x.seconds):.2f} s, its "
                f"demonstrator's rules {np.mean(y.seconds):.2f} s: the trained automata keep "
                f"the ball {versus(x, y)}."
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


def bootstrap_section(result: Result) -> list[str]:
    """The top level after each round against the control without rounds."""
    b = result.behaviors
    lines = [
        "## Bootstrapping, measured",
        "",
        "The top level as it stood after each round of bootstrapping, copied to all three "
        "keepers, against the same demonstrator showing the whole top level to one keeper among "
        "idle teammates, no rounds, until it had recorded as many examples (the lower automata "
        "are the same in both). Each is measured with the takers at the speed it was trained "
        f"at (A: 1/4, B: full); an episode is cut after {ROUND_CAP:.0f} s (a top level after "
        "an early round may keep the ball from slow takers indefinitely), and the share cut is "
        "given (where it is not 0 the mean is a lower bound).",
        "",
        "| decomposition | top level | relevant when the teammates are in | top-level examples "
        "| possession (s) | passes | taken | cut |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for d in ("A", "B"):
        speed = TRAIN_SPEED[d]
        for r in b.trained[d].rounds:
            m = result.cell("rounds", f"{d}-round{r.round}", speed)
            relevant = RELEVANT[d][r.round].describe()
            lines.append(
                f"| {d} | after round {r.round} (trainee {r.trainee}) | {relevant} | "
                f"{r.counts.total} | {cells_text(row(m))} | {row(m).cut:.0%} |"
            )
        m = result.cell("no-bootstrap", f"{d}-no-bootstrap", speed)
        top = list(b.controls[d].counts)[-1]
        lines.append(
            f"| {d} | without bootstrapping | (always: idle teammates) | "
            f"{b.controls[d].counts[top].total} | {cells_text(row(m))} | {row(m).cut:.0%} |"
        )
    lines.append("")
    for d in ("A", "B"):
        speed = TRAIN_SPEED[d]
        last = b.trained[d].rounds[-1].round
        x = result.cell("rounds", f"{d}-round{last}", speed).episodes
        y = result.cell("no-bootstrap", f"{d}-no-bootstrap", speed).episodes
        lines.append(
            f"- {d} ({speed_name(speed)}): the bootstrapped top level keeps the ball "
            f"{versus(x, y)} than the one trained without rounds."
        )
        same = [
            r.round
            for r in b.trained[d].rounds
            if _same_episodes(y, result.cell("rounds", f"{d}-round{r.round}", speed).episodes)
        ]
        if same:
            lines.append(
                "  Without rounds the top level played exactly the episodes it played after "
                f"round {' and after round '.join(map(str, same))} (every episode's length, "
                "passes and end the same)."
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


def findings(result: Result) -> list[str]:
    """Every ablation, in the report's order."""
    return [
        "## Findings: every reading of an open choice, measured",
        "",
        f"Each ablation below has {result.settings['ablation_episodes']:,} episodes and is "
        f"compared with the first chunk (up to {CHUNK:,} episodes) of the headline cell it "
        f"varies; with {CHUNK:,} episodes both are played on the same worlds (the same seed and "
        "fields, so the same placements).",
        "",
        *measured_or_not("### The passes' end speed", pass_section, result),
        *measured_or_not("### The server's noise", noise_section, result),
        *measured_or_not("### The takers' view of a held ball", takers_section, result),
        *measured_or_not("### Ball-player collisions", collisions_section, result),
        *measured_or_not("### Decomposition A passing at once", choices_section, result),
    ]


__all__ = [
    "bootstrap_section",
    "cells_text",
    "ci",
    "findings",
    "first_chunk",
    "measured_or_not",
    "p_text",
    "speed_name",
    "versus",
]
