"""The favors experiments 1-5 (dissertation section 3.2.1, lines 549-593, Figures 3.6-3.10).

The text gives its results as figures only, so what is reproduced is each claim its prose makes
about them: every claim is turned into a measured comparison over 50 runs (line 553) and marked
reproduced or not (:func:`claims`). Throughput is the tasks completed per agent per 100 steps,
the unit of Figures 3.8 and 3.10. The comparisons are Welch tests on per-run means, significant
when their Bonferroni-corrected p-value (over every test the report makes) is below 0.05.

The same claims are measured again under other readings of the arrival model the text leaves
open (:data:`READINGS`): the floor-wide arrival gap under which line 579's "around time step
12500" is the moment every one of 125 agents has received tasks, and smaller bursts at the
same load.

This module runs and judges; :mod:`hitab.experiments.prior.favors_report` writes the report.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.experiments.prior import Options
from hitab.prior.favors import FavorRuns, FavorSetup, simulate
from hitab.stats import bonferroni, welch

RUNS = 50
"""Runs per configuration (line 553)."""
WINDOW = 100
"""Steps per point of the curves (the unit of Figures 3.8 and 3.10)."""


@dataclass(frozen=True)
class Reading:
    """A reading of the arrival model: the fields of :class:`FavorSetup` it changes."""

    name: str
    label: str
    changes: tuple[tuple[str, object], ...]


READINGS = (
    Reading(
        "floor",
        "100 steps between any two arrivals on the floor (batches of 100)",
        (("gap_of", "floor"),),
    ),
    Reading(
        "bursts-10",
        "each agent: batches of 10 tasks every 10 steps",
        (("arrival_gap", 10.0), ("batch", 10.0)),
    ),
    Reading(
        "single", "each agent: one task a step on average", (("arrival_gap", 1.0), ("batch", 1.0))
    ),
)
"""The other readings of the arrival model the claims are measured under."""


@dataclass(frozen=True)
class Design:
    """Which configurations each experiment runs (our choices where the text gives none)."""

    base: FavorSetup = field(default_factory=FavorSetup)
    exp1_agents: tuple[int, ...] = (2, 64)
    """Figure 3.6's team sizes (line 561)."""
    exp1_queues: tuple[int, ...] = (2, 5, 10)
    exp1_alphas: tuple[float, ...] = (-1.0, 0.0, 1.0, 2.0)
    exp1_steps: int = 50_000
    """Figure 3.6's right column; its left column is the first :attr:`early` steps."""
    early: int = 10_000
    exp2_agents: tuple[int, ...] = (2, 16, 64, 125)
    exp3_agents: int = 125
    exp3_noise: tuple[float, ...] = (0.1, 0.25)
    exp3_steps: int = 50_000
    spike: tuple[int, int] = (10_000, 15_000)
    """Where a spike counts as "around time step 12500" (line 579)."""
    exp4_betas: tuple[float, ...] = (2.0, 8.0, 32.0, 128.0, 512.0)
    exp4_steps: int = 20_000
    exp5_agents: int = 50
    exp5_shares: tuple[float, ...] = (0.0, 0.1, 0.25, 0.5)
    exp5_alphas: tuple[float, ...] = (0.1, 1.0)
    """Line 593's alpha and Figure 3.10's caption's (line 591)."""
    exp5_steps: int = 50_000
    readings: tuple[Reading, ...] = READINGS
    reading_alphas: tuple[float, ...] = (-1.0, 0.0, 1.0)

    def exp1(self, reading: Reading | None = None) -> list[FavorSetup]:
        """Experiment 1's configurations (under another reading: queue 10 and fewer alphas)."""
        b = self._base(reading)
        queues = self.exp1_queues if reading is None else (10,)
        alphas = self.exp1_alphas if reading is None else self.reading_alphas
        return [
            b.replace(agents=a, queue=q, alpha=al, steps=self.exp1_steps)
            for a in self.exp1_agents
            for q in queues
            for al in alphas
        ]

    def exp2(self) -> list[FavorSetup]:
        """Experiment 2: queue 10, alpha 1, by team size."""
        return [
            self.base.replace(agents=a, queue=10, alpha=1.0, steps=self.exp1_steps)
            for a in self.exp2_agents
        ]

    def exp3(self, reading: Reading | None = None) -> list[FavorSetup]:
        """Experiment 3: round robin, random, and round robin with noise (not under another
        reading)."""
        b = self._base(reading).replace(agents=self.exp3_agents, steps=self.exp3_steps)
        out = [b, b.replace(assignment="random")]
        if reading is None:
            out += [b.replace(noise=x) for x in self.exp3_noise]
        return out

    def exp4(self) -> list[FavorSetup]:
        """Experiment 4: beta varied."""
        b = self.base.replace(agents=self.exp3_agents, steps=self.exp4_steps)
        return [b.replace(beta=x) for x in self.exp4_betas]

    def exp5(self) -> list[FavorSetup]:
        """Experiment 5: the share of brokers varied, at both alphas."""
        b = self.base.replace(agents=self.exp5_agents, steps=self.exp5_steps)
        return [b.replace(brokers=s, alpha=a) for a in self.exp5_alphas for s in self.exp5_shares]

    def _base(self, reading: Reading | None) -> FavorSetup:
        return self.base if reading is None else self.base.replace(**dict(reading.changes))

    def all(self) -> list[tuple[str, FavorSetup]]:
        """Every configuration once, labelled by the first experiment that runs it."""
        seen: dict[FavorSetup, str] = {}
        groups: list[tuple[str, list[FavorSetup]]] = [
            ("experiment 1", self.exp1()),
            ("experiment 2", self.exp2()),
            ("experiment 3", self.exp3()),
            ("experiment 4", self.exp4()),
            ("experiment 5", self.exp5()),
        ]
        for r in self.readings:
            groups.append((f"reading {r.name}", self.exp1(r) + self.exp3(r)))
        for name, setups in groups:
            for s in setups:
                seen.setdefault(s, name)
        return [(name, s) for s, name in seen.items()]


@dataclass
class Measured:
    """Every configuration's runs, and the time they took."""

    runs: int
    seed: int
    results: dict[FavorSetup, FavorRuns] = field(default_factory=dict)
    seconds: dict[str, tuple[float, float]] = field(default_factory=dict)
    """Wall and CPU seconds per experiment (or reading)."""

    def __getitem__(self, setup: FavorSetup) -> FavorRuns:
        return self.results[setup]


def measure(
    design: Design, runs: int, seed: int, progress: Callable[[str], None] | None = None
) -> Measured:
    """Run every configuration of ``design``: ``runs`` runs each, one progress line each."""
    say = progress if progress is not None else (lambda line: None)
    out = Measured(runs, seed)
    todo = design.all()
    for i, (group, setup) in enumerate(todo):
        w, c = time.perf_counter(), time.process_time()
        out.results[setup] = simulate(setup, runs, seed, window=WINDOW)
        dw, dc = time.perf_counter() - w, time.process_time() - c
        pw, pc = out.seconds.get(group, (0.0, 0.0))
        out.seconds[group] = (pw + dw, pc + dc)
        say(
            f"favors {i + 1} of {len(todo)} ({group}): {setup.agents} agents, Q {setup.queue}, "
            f"alpha {setup.alpha:g}, beta {setup.beta:g}, {setup.assignment}, noise "
            f"{setup.noise:g}, brokers {setup.brokers:g}, {setup.gap_of} gap "
            f"{setup.arrival_gap:g}, batch {setup.batch:g}: {runs} runs x {setup.steps} steps "
            f"in {dw:.0f} s"
        )
    return out


def throughput(r: FavorRuns, start: int = 0, stop: int | None = None) -> NDArray[np.float64]:
    """Each run's mean throughput (tasks per agent per 100 steps) over steps [start, stop)."""
    a, b = start // r.window, (stop if stop is not None else r.setup.steps) // r.window
    out: NDArray[np.float64] = r.throughput[:, a:b].mean(axis=1) * (100 / r.window)
    return out


def final(r: FavorRuns) -> NDArray[np.float64]:
    """Each run's throughput over its last tenth (the steady state)."""
    return throughput(r, r.setup.steps - r.setup.steps // 10)


def warmup(r: FavorRuns, share: float = 0.95, smooth: int = 5) -> int:
    """The first step at which the runs' mean curve (a moving mean of ``smooth`` windows)
    reaches ``share`` of its steady state (:func:`final`); the run's length if never."""
    curve = r.throughput.mean(axis=0)
    k = max(1, min(smooth, len(curve)))
    smoothed = np.convolve(curve, np.ones(k) / k, mode="valid")
    level = share * float(final(r).mean()) * r.window / 100
    hit = np.nonzero(smoothed >= level)[0]
    return int(hit[0] * r.window) if hit.size else r.setup.steps


@dataclass(frozen=True)
class Claim:
    """One claim of the text, as measured."""

    experiment: str
    lines: str
    text: str
    verdict: bool | None
    """True: reproduced; False: not; None: not measurable in this design."""
    evidence: str

    def __post_init__(self) -> None:
        if self.verdict is not None:  # numpy's booleans are not JSON's
            object.__setattr__(self, "verdict", bool(self.verdict))


Sig = Callable[[float], bool]


def _compare(a: NDArray[np.float64], b: NDArray[np.float64], sig: Sig) -> tuple[int, float]:
    """+1 if a's mean is significantly higher, -1 if lower, 0 if not significant; and p."""
    _, p = welch(a, b)
    s = sig(p)
    return (0 if not s else (1 if a.mean() > b.mean() else -1)), p


def _fmt(x: NDArray[np.float64]) -> str:
    return f"{x.mean():.1f}"


def claims_of(m: Measured, design: Design, sig: Sig, reading: Reading | None = None) -> list[Claim]:
    """Every claim of lines 555-593, measured (under ``reading``: those its design runs)."""
    d = design
    out: list[Claim] = []
    ex1 = {(s.agents, s.queue, s.alpha): m[s] for s in d.exp1(reading)}
    queues = sorted({q for _, q, _ in ex1})
    alphas = sorted({a for _, _, a in ex1})
    agents = sorted({a for a, _, _ in ex1})
    warm_alphas = [a for a in alphas if a >= 0]
    if len(queues) > 1:
        rows, ok = [], []
        for a in agents:
            for al in warm_alphas:
                vals = [throughput(ex1[(a, q, al)]) for q in queues]
                cmp = [_compare(vals[i + 1], vals[i], sig)[0] for i in range(len(vals) - 1)]
                ok.append(all(c == 1 for c in cmp))
                rows.append(f"{a} agents, alpha {al:g}: " + " < ".join(_fmt(v) for v in vals))
        out.append(
            Claim(
                "1",
                "555",
                "shorter queue lengths result in fewer tasks being completed",
                all(ok),
                f"mean throughput over the run for Q = {', '.join(map(str, queues))}: "
                + "; ".join(rows),
            )
        )
    q0 = max(queues)
    if len(warm_alphas) > 1:
        rows, ok = [], []
        for a in agents:
            vals = [throughput(ex1[(a, q0, al)], 0, d.early) for al in warm_alphas]
            cmp = [_compare(vals[i + 1], vals[i], sig)[0] for i in range(len(vals) - 1)]
            ok.append(all(c == 1 for c in cmp))
            times = [warmup(ex1[(a, q0, al)]) for al in warm_alphas]
            rows.append(
                f"{a} agents: first {d.early} steps "
                + ", ".join(_fmt(v) for v in vals)
                + " (warm-up to 95 % of the steady state by step "
                + ", ".join(map(str, times))
                + ")"
            )
        out.append(
            Claim(
                "1",
                "557",
                "more altruistic agents (larger alpha) warm up to one another faster; the rate "
                "of warm up increases as alpha increases",
                all(ok),
                f"Q = {q0}, alpha = {', '.join(f'{x:g}' for x in warm_alphas)}: " + "; ".join(rows),
            )
        )
    if -1.0 in alphas:
        rows, ok = [], []
        for a in agents:
            for q in queues:
                r = ex1[(a, q, -1.0)]
                first = throughput(r, 0, 1000)
                c, _ = _compare(final(r), first, sig)
                ok.append(c != 1)
                rows.append(f"{a} agents, Q {q}: {_fmt(first)} -> {_fmt(final(r))}")
        out.append(
            Claim(
                "1",
                "557",
                "agents with alpha = -1 cannot improve",
                all(ok),
                "throughput in the first 1,000 steps -> the last tenth: " + "; ".join(rows),
            )
        )
    if len(agents) > 1 and warm_alphas:
        small, big = agents[0], agents[-1]
        rows, ok_warm, ok_same = [], [], []
        for al in warm_alphas:
            es, eb = (throughput(ex1[(x, q0, al)], 0, d.early) for x in (small, big))
            fs, fb = (final(ex1[(x, q0, al)]) for x in (small, big))
            ok_warm.append(
                _compare(eb, es, sig)[0] == -1
                or warmup(ex1[(big, q0, al)]) > warmup(ex1[(small, q0, al)])
            )
            c, p = _compare(fs, fb, sig)
            ok_same.append(c == 0)
            rows.append(
                f"alpha {al:g}: first {d.early} steps {_fmt(es)} ({small}) vs {_fmt(eb)} ({big}), "
                f"warm-up by step {warmup(ex1[(small, q0, al)])} vs {warmup(ex1[(big, q0, al)])}; "
                f"steady state {_fmt(fs)} vs {_fmt(fb)} (p = {p:.1e})"
            )
        out.append(
            Claim(
                "1",
                "567",
                "as the number of agents increases, an agent takes longer to warm up, and fewer "
                "tasks are completed until the agents have warmed up",
                all(ok_warm),
                f"Q = {q0}: " + "; ".join(rows),
            )
        )
        out.append(
            Claim(
                "1",
                "567",
                "ultimately, the steady state converges to the same values regardless of the "
                "number of agents",
                all(ok_same),
                f"the last tenth of each run, {small} against {big} agents, Q = {q0} (no "
                "significant difference counts as the same)",
            )
        )
    if reading is None:
        out += _exp2(m, d, sig)
    ex3 = d.exp3(reading)
    rr, rnd = m[ex3[0]], m[ex3[1]]
    out.append(_spike(rr, d))
    c, p = _compare(throughput(rr), throughput(rnd), sig)
    out.append(
        Claim(
            "3",
            "579",
            "when tasks are assigned randomly, it takes longer to establish relationships, "
            "resulting in poorer performance than round robin",
            c == 1,
            f"mean throughput over the run: round robin {_fmt(throughput(rr))}, random "
            f"{_fmt(throughput(rnd))} (p = {p:.1e}); warm-up by step {warmup(rr)} and "
            f"{warmup(rnd)}",
        )
    )
    if reading is None:
        out += _noise(m, d, sig)
        out += _exp4(m, d, sig)
        out += _exp5(m, d, sig)
    return out


def _exp2(m: Measured, d: Design, sig: Sig) -> list[Claim]:
    ex = [m[s] for s in d.exp2()]
    early = [r.queue_length[:, : d.early // r.window].mean(axis=1) for r in ex]
    late = [r.queue_length[:, -(r.queue_length.shape[1] // 10) :].mean(axis=1) for r in ex]
    cmp = [_compare(early[i + 1], early[i], sig)[0] for i in range(len(ex) - 1)]
    q = d.base.queue if not ex else ex[0].setup.queue
    full = [float(x.mean()) >= 0.9 * q for x in late]
    sizes = ", ".join(str(r.setup.agents) for r in ex)
    return [
        Claim(
            "2",
            "569",
            "as the number of agents increases, the agents are idle longer (shorter queues)",
            all(c == -1 for c in cmp),
            f"mean queue length per agent over the first {d.early} steps for {sizes} agents: "
            + ", ".join(f"{x.mean():.2f}" for x in early),
        ),
        Claim(
            "2",
            "569",
            "in the steady state, all queues are filled",
            all(full),
            f"mean queue length over the last tenth (of {q}): "
            + ", ".join(f"{x.mean():.2f}" for x in late)
            + " (filled: at least 90 % of Q)",
        ),
    ]


def _spike(rr: FavorRuns, d: Design) -> Claim:
    curve = rr.throughput.mean(axis=0) * (100 / rr.window)
    k = max(1, 500 // rr.window)
    smooth = np.convolve(curve, np.ones(k) / k, mode="same")
    lo, hi = d.spike
    inside = smooth[lo // rr.window : hi // rr.window]
    after = smooth[hi // rr.window :]
    before = smooth[: lo // rr.window]
    if inside.size == 0 or after.size == 0:
        return Claim("3", "579", "round robin spikes around step 12,500", None, "runs too short")
    peak_at = int((lo // rr.window + int(inside.argmax())) * rr.window)
    where = int(smooth.argmax()) * rr.window
    rise = float(inside.max() - max(after.mean(), before.mean() if before.size else -np.inf))
    sd = float(rr.throughput.std(axis=0).mean()) * (100 / rr.window) / np.sqrt(len(rr.throughput))
    spike = rise > 3 * sd and lo <= where < hi
    return Claim(
        "3",
        "579",
        "with round robin, once every agent has received tasks (around step 12,500), all "
        "grant one another a favor: a spike in the curve",
        spike,
        f"round robin's mean curve (a moving mean over 500 steps) is highest at step {where}; "
        f"within {lo}-{hi} it peaks at step {peak_at} with {inside.max():.2f}, against "
        f"{after.mean():.2f} afterwards and {before.mean() if before.size else float('nan'):.2f} "
        f"before (counted as a spike if the band holds the curve's highest point and rises "
        f"more than 3 standard errors, {3 * sd:.2f}, above both)",
    )


def _noise(m: Measured, d: Design, sig: Sig) -> list[Claim]:
    ex3 = d.exp3()
    base, noisy = m[ex3[0]], [m[s] for s in ex3[2:]]
    if not noisy:
        return []
    levels = [base, *noisy]
    means = [throughput(r) for r in levels]
    cmp = [_compare(means[i + 1], means[i], sig)[0] for i in range(len(levels) - 1)]
    fin = [final(r) for r in levels]
    same = [_compare(f, fin[0], sig)[0] == 0 for f in fin[1:]]
    times = [warmup(r) for r in levels]
    label = ", ".join(f"{r.setup.noise:g}" for r in levels)
    return [
        Claim(
            "3",
            "579",
            "as noise increased, system performance decreased",
            all(c == -1 for c in cmp),
            f"mean throughput over the run at noise {label}: " + ", ".join(_fmt(x) for x in means),
        ),
        Claim(
            "3",
            "579",
            "the model overcomes the noise, but takes longer to do so",
            all(same)
            and all(times[i + 1] >= times[i] for i in range(len(times) - 1))
            and times[-1] > times[0],
            f"steady state at noise {label}: "
            + ", ".join(_fmt(x) for x in fin)
            + f"; warm-up by step {', '.join(map(str, times))}",
        ),
    ]


def _exp4(m: Measured, d: Design, sig: Sig) -> list[Claim]:
    ex = [m[s] for s in d.exp4()]
    if len(ex) < 2:
        return []
    start = [throughput(r, 0, min(2000, r.setup.steps)) for r in ex]
    cmp = [_compare(start[i + 1], start[i], sig)[0] for i in range(len(ex) - 1)]
    times = [warmup(r) for r in ex]
    top = ex[-1]
    first = throughput(top, 0, top.window)
    fin = [final(r) for r in ex]
    same = [_compare(f, fin[0], sig)[0] == 0 for f in fin[1:]]
    betas = ", ".join(f"{r.setup.beta:g}" for r in ex)
    return [
        Claim(
            "4",
            "581",
            "as beta increases, agents grant more initial favors and the warm-up period shrinks",
            all(c >= 0 for c in cmp)
            and cmp.count(1) > 0
            and all(times[i + 1] <= times[i] for i in range(len(times) - 1)),
            f"throughput over the first 2,000 steps at beta {betas}: "
            + ", ".join(_fmt(x) for x in start)
            + f"; warm-up by step {', '.join(map(str, times))}",
        ),
        Claim(
            "4",
            "583",
            "for a highly altruistic society (high beta) the throughput is maximal from the "
            "beginning",
            float(first.mean()) >= 0.95 * float(final(top).mean()),
            f"beta {top.setup.beta:g}: {_fmt(first)} in the first 100 steps against a steady "
            f"state of {_fmt(final(top))}",
        ),
        Claim(
            "4",
            "583",
            f"after {d.exp4_steps} steps the curves are statistically the same",
            all(same),
            f"the last tenth at beta {betas}: " + ", ".join(_fmt(x) for x in fin),
        ),
    ]


def _exp5(m: Measured, d: Design, sig: Sig) -> list[Claim]:
    out = []
    per_alpha = {}
    for a in d.exp5_alphas:
        ex = [m[s] for s in d.exp5() if s.alpha == a]
        early = [throughput(r, 0, d.early) for r in ex]
        cmp = [_compare(early[i + 1], early[i], sig)[0] for i in range(len(ex) - 1)]
        times = [warmup(r) for r in ex]
        per_alpha[a] = (
            all(c >= 0 for c in cmp) and cmp.count(1) > 0,
            f"alpha {a:g}, brokers "
            + ", ".join(f"{r.setup.brokers:.0%}" for r in ex)
            + f": first {d.early} steps "
            + ", ".join(_fmt(x) for x in early)
            + f", warm-up by step {', '.join(map(str, times))}",
        )
    text_alpha = d.exp5_alphas[0]
    if text_alpha in per_alpha:
        ok, ev = per_alpha[text_alpha]
        out.append(
            Claim(
                "5",
                "593",
                "increasing the percentage of brokers causes quicker convergence even in a "
                "society that is not very altruistic",
                ok,
                ev,
            )
        )
    if len(d.exp5_alphas) > 1:
        lo, hi = d.exp5_alphas[0], d.exp5_alphas[-1]
        rows, same = [], []
        for share in d.exp5_shares:
            x, y = (
                throughput(m[s], 0, d.early)
                for al in (lo, hi)
                for s in d.exp5()
                if s.alpha == al and s.brokers == share
            )
            c, p = _compare(x, y, sig)
            same.append(c == 0)
            rows.append(f"brokers {share:.0%}: {_fmt(x)} vs {_fmt(y)} (p = {p:.1e})")
        out.append(
            Claim(
                "5",
                "593",
                "changing alpha does not significantly alter the results",
                all(same),
                f"throughput over the first {d.early} steps at alpha {lo:g} vs {hi:g}: "
                + "; ".join(rows),
            )
        )
    return out


def claims(m: Measured, design: Design) -> tuple[dict[str, list[Claim]], int]:
    """Every claim under our reading (key ``""``) and under each other reading, judged with
    Bonferroni's correction over all the tests they make; and the number of tests."""
    count = [0]

    def counting(p: float) -> bool:
        count[0] += 1
        return False

    def measure_all(sig: Sig) -> dict[str, list[Claim]]:
        out = {"": claims_of(m, design, sig)}
        for r in design.readings:
            out[r.name] = claims_of(m, design, sig, r)
        return out

    measure_all(counting)
    tests = count[0]
    return measure_all(lambda p: bonferroni(p, max(1, tests)) < 0.05), tests


def run(ids: Sequence[str], options: Options, *, design: Design | None = None) -> list[Path]:
    """Run the favors experiments and write ``prior-favors.md`` (and its folder)."""
    from hitab.experiments.prior.favors_report import write_report

    del ids  # one report: "favors"
    if options.report_only:
        raise HitabError(
            "the favors report keeps no runs to rewrite it from (they are many MB): run it again"
        )
    runs = options.runs if options.runs is not None else RUNS
    if runs < 2:
        raise HitabError(f"the favors tests need at least 2 runs, got {runs}")
    d = design if design is not None else Design()
    t0, c0 = time.perf_counter(), time.process_time()
    measured = measure(d, runs, options.seed, options.progress)
    seconds = (time.perf_counter() - t0, time.process_time() - c0)
    written = write_report(measured, d, options.out, command=options.command, seconds=seconds)
    for p in written:
        options.progress(f"wrote {p}")
    return written


__all__ = [
    "READINGS",
    "RUNS",
    "WINDOW",
    "Claim",
    "Design",
    "Measured",
    "Reading",
    "claims",
    "claims_of",
    "final",
    "measure",
    "run",
    "throughput",
    "warmup",
]
