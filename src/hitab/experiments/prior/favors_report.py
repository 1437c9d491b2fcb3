"""The report of the favors experiments (``prior-favors.md``): each claim of the text marked
reproduced or not, the figures of experiments 1-5, and the other readings of the arrival
model."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hitab.experiments.prior.favors import (
    RUNS,
    Claim,
    Design,
    Measured,
    claims,
    final,
    throughput,
    warmup,
)
from hitab.prior.favors import FavorRuns, FavorSetup


def _minutes(s: float) -> str:
    return f"{s / 60:.1f} min" if s >= 60 else f"{s:.0f} s"


def _mark(v: bool | None) -> str:
    return {True: "reproduced", False: "**not reproduced**", None: "not measured"}[v]


def _claims_table(cs: list[Claim]) -> list[str]:
    out = [
        "| exp. | line | the text says | verdict | measured |",
        "| --- | --- | --- | --- | --- |",
    ]
    out += [
        f"| {c.experiment} | {c.lines} | {c.text} | {_mark(c.verdict)} | {c.evidence} |" for c in cs
    ]
    return out


def _choices(d: Design, runs: int, seed: int) -> list[str]:
    b = d.base
    rows = [
        (
            "arrivals",
            f"each agent's mean gap {b.arrival_gap:g} steps (a Poisson process over "
            "the floor), round robin or random",
            '"Poisson with a mean of 100 timesteps" '
            "(line 553); the floor-wide reading is measured below",
        ),
        (
            "tasks per arrival",
            f"Poisson, mean {b.batch:g}",
            "not given; load 1 task per agent "
            "and step, the least at which queues can stay full (line 569); smaller bursts are "
            "measured below",
        ),
        (
            "asking",
            "without repetition, so the agent that takes a task is uniform over those that would",
            "line 553",
        ),
        (
            "own tasks",
            "into the agent's own queue first; arrivals, then one task performed "
            "per agent and step",
            "line 551",
        ),
        ("noise", "the agent a favor was done for does not record its value", "lines 571, 579"),
        (
            "brokers",
            "the first agents by index; a broker without room that would grant passes "
            "the task to an agent that would grant the broker",
            "line 547",
        ),
        (
            "Experiment 1",
            f"Q in {', '.join(map(str, d.exp1_queues))}, alpha in "
            f"{', '.join(f'{a:g}' for a in d.exp1_alphas)}, beta {b.beta:g}",
            '"various" (line 561); beta as in Experiments 3 and 5',
        ),
        (
            "Experiment 2",
            f"{', '.join(map(str, d.exp2_agents))} agents, Q 10, alpha 1, beta {b.beta:g}",
            "line 569 gives Q only",
        ),
        (
            "Experiment 3",
            f"noise {', '.join(f'{x:g}' for x in d.exp3_noise)} with round robin, "
            f"{d.exp3_steps} steps",
            "line 573; the run length is not given",
        ),
        (
            "Experiment 4",
            f"beta in {', '.join(f'{x:g}' for x in d.exp4_betas)}",
            'not given (line 587: "different levels")',
        ),
        (
            "Experiment 5",
            f"brokers {', '.join(f'{x:.0%}' for x in d.exp5_shares)}, alpha "
            f"{' and '.join(f'{a:g}' for a in d.exp5_alphas)}",
            "line 593 says 0.1, Figure 3.10's caption 1: both are run",
        ),
        (
            "runs",
            f"{runs} per configuration, seed {seed} (run r: SeedSequence({seed}, spawn_key=(r,)))",
            "line 553",
        ),
        (
            "significance",
            "Welch's test on per-run means, Bonferroni-corrected over every test "
            "of this report, 0.05",
            "the text gives none for this section",
        ),
    ]
    out = ["| choice | ours | why |", "| --- | --- | --- |"]
    return out + [f"| {a} | {b_} | {c} |" for a, b_, c in rows]


def _plot(ax: Any, r: FavorRuns, label: str, every: int, stop: int | None = None) -> None:
    curve = r.throughput.mean(axis=0) * (100 / r.window)
    k = max(1, every // r.window)
    n = (len(curve) if stop is None else stop // r.window) // k
    y = curve[: n * k].reshape(n, k).mean(axis=1)
    x = [(i + 0.5) * k * r.window for i in range(n)]
    ax.plot(x, y, label=label, lw=1)


def _figures(m: Measured, d: Design, folder: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []

    def save(fig: Any, name: str) -> None:
        path = folder / name
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        written.append(path)

    for horizon, every, name in ((d.early, 100, "exp1-10k.png"), (None, 500, "exp1-50k.png")):
        fig, axes = plt.subplots(
            len(d.exp1_agents), len(d.exp1_queues), figsize=(12, 6), squeeze=False
        )
        for i, a in enumerate(d.exp1_agents):
            for j, q in enumerate(d.exp1_queues):
                ax = axes[i][j]
                for s in d.exp1():
                    if s.agents == a and s.queue == q:
                        _plot(ax, m[s], f"alpha {s.alpha:g}", every, horizon)
                ax.set_title(f"{a} agents, Q = {q}", fontsize=9)
                ax.set_xlabel("step", fontsize=8)
                ax.set_ylabel("tasks / agent / 100 steps", fontsize=8)
                ax.tick_params(labelsize=7)
        axes[0][0].legend(fontsize=7)
        save(fig, name)

    fig, ax = plt.subplots(figsize=(7, 4))
    for s in d.exp2():
        r = m[s]
        y = r.queue_length.mean(axis=0)
        k = 5
        n = len(y) // k
        ax.plot(
            [(i + 0.5) * k * r.window for i in range(n)],
            y[: n * k].reshape(n, k).mean(axis=1),
            label=f"{s.agents} agents",
            lw=1,
        )
    ax.axhline(10, color="grey", lw=0.5)
    ax.set_xlabel("step")
    ax.set_ylabel("mean queue length per agent")
    ax.set_title("Experiment 2 (Figure 3.7): Q = 10, alpha 1")
    ax.legend(fontsize=8)
    save(fig, "exp2.png")

    ex3 = d.exp3()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), squeeze=False)
    for s in ex3[:2]:
        _plot(axes[0][0], m[s], s.assignment, 500)
    axes[0][0].set_title("(a) assignment, no noise", fontsize=9)
    for s in [ex3[0], *ex3[2:]]:
        _plot(axes[0][1], m[s], f"noise {s.noise:g}", 500)
    axes[0][1].set_title("(b) round robin with noise", fontsize=9)
    for ax in axes[0]:
        lo, hi = d.spike
        ax.axvspan(lo, hi, color="grey", alpha=0.15)
        ax.set_xlabel("step")
        ax.set_ylabel("tasks / agent / 100 steps")
        ax.legend(fontsize=8)
    fig.suptitle(f"Experiment 3 (Figure 3.8): {d.exp3_agents} agents, alpha 1, beta 2, Q 10")
    save(fig, "exp3.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    for s in d.exp4():
        _plot(ax, m[s], f"beta {s.beta:g}", 200)
    ax.set_xlabel("step")
    ax.set_ylabel("tasks / agent / 100 steps")
    ax.set_title(f"Experiment 4 (Figure 3.9): {d.exp3_agents} agents, alpha 1, Q 10")
    ax.legend(fontsize=8)
    save(fig, "exp4.png")

    fig, axes = plt.subplots(1, len(d.exp5_alphas), figsize=(12, 4), squeeze=False)
    for j, al in enumerate(d.exp5_alphas):
        for s in d.exp5():
            if s.alpha == al:
                _plot(axes[0][j], m[s], f"brokers {s.brokers:.0%}", 500)
        axes[0][j].set_title(f"alpha {al:g}", fontsize=9)
        axes[0][j].set_xlabel("step")
        axes[0][j].set_ylabel("tasks / agent / 100 steps")
        axes[0][j].legend(fontsize=8)
    fig.suptitle(f"Experiment 5 (Figure 3.10): {d.exp5_agents} agents, beta 2, Q 10")
    save(fig, "exp5.png")

    if d.readings:
        fig, axes = plt.subplots(
            len(d.readings), 2, figsize=(12, 3.2 * len(d.readings)), squeeze=False
        )
        for i, rd in enumerate(d.readings):
            for s in d.exp1(rd):
                if s.alpha >= 0:
                    _plot(axes[i][0], m[s], f"{s.agents} agents, alpha {s.alpha:g}", 500)
            for s in d.exp3(rd):
                _plot(axes[i][1], m[s], s.assignment, 500)
            axes[i][0].set_title(f"{rd.label}: Experiment 1, Q 10", fontsize=8)
            axes[i][1].set_title(f"{rd.label}: Experiment 3", fontsize=8)
            for ax in axes[i]:
                ax.set_ylabel("tasks / agent / 100 steps", fontsize=8)
                ax.tick_params(labelsize=7)
                ax.legend(fontsize=7)
        save(fig, "readings.png")
    return written


def _numbers(m: Measured, setups: list[FavorSetup]) -> list[str]:
    out = [
        "| configuration | first 1,000 steps | whole run | steady state (last tenth) | "
        "warm-up to 95 % by step | tasks lost per agent |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for s in setups:
        r = m[s]
        lost = r.lost.sum(axis=1).mean() / s.agents
        out.append(
            f"| {_label(s)} | {throughput(r, 0, 1000).mean():.1f} | {throughput(r).mean():.1f} "
            f"| {final(r).mean():.1f} | {warmup(r)} | {lost:.0f} |"
        )
    return out


def _label(s: FavorSetup) -> str:
    parts = [f"{s.agents} agents", f"Q {s.queue}", f"alpha {s.alpha:g}", f"beta {s.beta:g}"]
    if s.assignment != "round-robin":
        parts.append(s.assignment)
    if s.noise:
        parts.append(f"noise {s.noise:g}")
    if s.brokers:
        parts.append(f"brokers {s.brokers:.0%}")
    if s.gap_of != "agent" or s.arrival_gap != 100 or s.batch != 100:
        parts.append(f"gap {s.arrival_gap:g} ({s.gap_of}), batch {s.batch:g}")
    return ", ".join(parts)


def _discussion(m: Measured) -> list[str]:
    """The paragraph written for the committed run, under a run of its seed and run count."""
    # Imported here, when the report is written: the paragraph is text, not code the run needs.
    from hitab.experiments.prior.favors_discussion import DISCUSSION, HEADING, RUN

    if (m.seed, m.runs) != RUN:
        return []
    return [f"**{HEADING}.** {DISCUSSION}", ""]


def report_markdown(m: Measured, d: Design, *, command: str, seconds: tuple[float, float]) -> str:
    """The report's text."""
    judged, tests = claims(m, d)
    main = judged[""]
    n_ok = sum(1 for c in main if c.verdict)
    lines = [
        "# Favors: flexible reciprocal altruism (dissertation section 3.2)",
        "",
        f"Generated by `{command}` (`hitab.experiments.prior.favors`) in {_minutes(seconds[0])} "
        f"({_minutes(seconds[1])} of CPU); every number below is measured by that code "
        f"({m.runs} runs per configuration, seed {m.seed}; the dissertation's count is "
        f"{RUNS}).",
        "",
        "Agents with task queues ask one another for favors when their queue is full, and "
        "grant them by Eq. 3.1, beta + (1 + alpha) v >= c + cost, value 3, cost 2 "
        "([`hitab.prior.favors`](../../src/hitab/prior/favors.py)). The text reports "
        "Experiments 1-5 in Figures 3.6-3.10 only, which are not in the text we have: what "
        "is reproduced is every claim its prose makes about them, each turned into a measured "
        "comparison below. Throughput is tasks completed per agent per 100 steps (the unit of "
        "Figures 3.8 and 3.10).",
        "",
        "### Our choices (the text does not give them)",
        "",
        *_choices(d, m.runs, m.seed),
        "",
        "## The text's claims",
        "",
        f"{n_ok} of {len(main)} claims reproduced under our reading; {tests} Welch tests in "
        "all (this table and the readings below), Bonferroni-corrected.",
        "",
        *_claims_table(main),
        "",
        *_discussion(m),
        "## Figures",
        "",
        "- Figure 3.6 (Experiment 1): [the first 10,000 steps](prior-favors/exp1-10k.png), "
        "[all 50,000](prior-favors/exp1-50k.png).",
        "- Figure 3.7 (Experiment 2): [queue length](prior-favors/exp2.png).",
        "- Figure 3.8 (Experiment 3): [assignment and noise](prior-favors/exp3.png) (the "
        "shaded band is where line 579 puts the spike).",
        "- Figure 3.9 (Experiment 4): [beta](prior-favors/exp4.png).",
        "- Figure 3.10 (Experiment 5): [brokers](prior-favors/exp5.png).",
        "",
        "Every configuration's numbers (throughput in tasks per agent per 100 steps):",
        "",
        *_numbers(
            m,
            [
                s
                for _, s in d.all()
                if all(s != x for r in d.readings for x in d.exp1(r) + d.exp3(r))
            ],
        ),
        "",
    ]
    if d.readings:
        lines += [
            "## Other readings of the arrival model",
            "",
            "The claims of Experiments 1 and 3 measured again under each other reading "
            "(Experiment 1 with Q 10 and alpha "
            + ", ".join(f"{a:g}" for a in d.reading_alphas)
            + "; [figure](prior-favors/readings.png)).",
            "",
        ]
        for rd in d.readings:
            cs = judged[rd.name]
            ok = sum(1 for c in cs if c.verdict)
            lines += [f"### {rd.label}", "", f"{ok} of {len(cs)} claims reproduced.", ""]
            lines += [*_claims_table(cs), ""]
            lines += [*_numbers(m, d.exp1(rd) + d.exp3(rd)), ""]
    lines += [
        "## Time",
        "",
        f"The whole report took {_minutes(seconds[0])} ({_minutes(seconds[1])} of CPU) on one "
        "core of the project's shared two-core machine; by experiment (wall / CPU, "
        f"{m.runs} runs each): "
        + "; ".join(f"{k} {_minutes(w)} / {_minutes(c)}" for k, (w, c) in m.seconds.items())
        + ".",
        "",
    ]
    return "\n".join(lines)


def write_report(
    m: Measured, d: Design, out: Path, *, command: str, seconds: tuple[float, float]
) -> list[Path]:
    """Write ``prior-favors.md`` and ``prior-favors/`` (figures, summary) under ``out``."""
    folder = out / "prior-favors"
    folder.mkdir(parents=True, exist_ok=True)
    report = out / "prior-favors.md"
    report.write_text(report_markdown(m, d, command=command, seconds=seconds) + "\n")
    written = [report, *_figures(m, d, folder)]
    judged, tests = claims(m, d)
    summary = folder / "summary.json"
    summary.write_text(
        json.dumps(
            {
                "runs": m.runs,
                "seed": m.seed,
                "tests": tests,
                "claims": {
                    k or "ours": [
                        {
                            "experiment": c.experiment,
                            "lines": c.lines,
                            "text": c.text,
                            "verdict": c.verdict,
                            "evidence": c.evidence,
                        }
                        for c in cs
                    ]
                    for k, cs in judged.items()
                },
            },
            indent=1,
        )
        + "\n"
    )
    return [*written, summary]


__all__ = ["report_markdown", "write_report"]
