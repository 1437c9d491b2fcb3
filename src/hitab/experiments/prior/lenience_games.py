"""Tables 3.9 and 3.10: lenient multiagent RL, plain RL, FMQ and the EA in the four coordination
games, beside the published counts.

Our counts are tested against the published ones (their means times their trials: 10 000 runs
for Table 3.9, 30 000 for Table 3.10): Fisher's exact test on the runs that reached an optimum,
and for Table 3.9 a chi-square test of homogeneity on the whole distribution over the nine joint
actions. The constants the text omits are chosen once, here (:data:`PENALTY_K`,
:data:`P_STOCHASTIC`), and the sensitivity to them is run below each table.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hitab import stats
from hitab.errors import HitabError
from hitab.experiments.prior import lenience_published as pub
from hitab.experiments.prior.sections import Claim, Section, fmt_p
from hitab.prior.lmrl import (
    EA,
    FMQ,
    LEARNERS,
    MOVES,
    RL,
    Factory,
    Game,
    climb,
    fully_stochastic,
    partially_stochastic,
    penalty,
    play,
)

REPORT = "prior-lenience"
"""The report file these tables go to."""

PENALTY_K = -100.0
"""Our choice of the Penalty game's miscoordination reward ``k`` (Table 3.8(b) leaves it out):
the harshest value of the range Claus and Boutilier's Penalty game is studied over (0 down to
-100)."""
P_STOCHASTIC = 0.5
"""Our choice of the probability of a stochastic cell's first reward (Table 3.8 leaves it out):
at 0.5 every cell of the fully stochastic game has Climb's reward as its mean, and (b, b) of the
partially stochastic game has "average reward of 7" as line 807 says."""
SENSITIVITY_K = (0.0, -10.0, -30.0, -100.0)
"""The values of ``k`` of the sensitivity runs."""
SENSITIVITY_P = (0.25, 0.75)
"""The probabilities of the sensitivity runs (beside :data:`P_STOCHASTIC`)."""
GAME_NAMES = ("climb", "penalty", "partially-stochastic", "fully-stochastic")
"""The games, in the tables' order."""
ACTION = "abc"
ALPHA = 1.0 - stats.CONFIDENCE

Counts = NDArray[np.int64]


def games(k: float = PENALTY_K, p: float = P_STOCHASTIC) -> dict[str, Game]:
    """The four games of Table 3.8, by name."""
    return {
        "climb": climb(),
        "penalty": penalty(k),
        "partially-stochastic": partially_stochastic(p),
        "fully-stochastic": fully_stochastic(p),
    }


def _optimal(counts: Counts, game: Game) -> int:
    return int((counts * game.optima()).sum())


def _per1000(count: float, runs: int) -> float:
    return 1000.0 * count / runs


class _Clock:
    """Elapsed time and one progress line per finished run."""

    def __init__(self, table: str, log: Callable[[str], None]) -> None:
        self.table = table
        self.log = log
        self.start = time.monotonic()
        self.start_cpu = time.process_time()

    def __call__(self, what: str) -> None:
        self.log(f"table {self.table}: {what} done ({self.seconds():.0f} s)")

    def seconds(self) -> float:
        return time.monotonic() - self.start

    def cpu(self) -> float:
        return time.process_time() - self.start_cpu


def _play(
    game: Game, first: Factory, second: Factory, runs: int, seed: Sequence[int], moves: int
) -> Counts:
    return play(game, first, second, runs, np.random.default_rng(list(seed)), moves)


def _runs(runs: int | None, table: str) -> tuple[int, int]:
    n = 1000 * pub.GAMES_TRIALS[table] if runs is None else runs
    if n < 10:
        raise HitabError(f"table {table} needs at least 10 runs, got {n}")
    return n, max(n // 10, 10)


def run_table_39(
    *,
    runs: int | None = None,
    seed: int = 0,
    log: Callable[[str], None] = print,
    moves: int = MOVES,
) -> Section:
    """Table 3.9 measured (:func:`measure_table_39`) and reported."""
    return render_table_39(measure_table_39(runs=runs, seed=seed, log=log, moves=moves))


def measure_table_39(
    *,
    runs: int | None = None,
    seed: int = 0,
    log: Callable[[str], None] = print,
    moves: int = MOVES,
) -> dict[str, Any]:
    """Table 3.9: two LMRL learners in each game; where their runs converged.

    Args:
        runs: runs per game (default the dissertation's 10 x 1000); the sensitivity runs use a
            tenth as many.
        seed: the seed; each game and sensitivity run draws from its own generator.
        log: takes one progress line at a time.
        moves: moves per run (the dissertation's 7500; fewer only to test the code).

    Returns:
        what :func:`render_table_39` needs, JSON-able: the runs, the wall time, and the counts
        of runs per joint action (3 x 3) of every game and sensitivity run.
    """
    n, n_sens = _runs(runs, "3.9")
    clock = _Clock("3.9", log)
    lmrl = LEARNERS["LMRL"]
    ours: dict[str, Counts] = {}
    for i, (name, game) in enumerate(games().items()):
        ours[name] = _play(game, lmrl, lmrl, n, (seed, 39, i), moves)
        clock(f"LMRL-LMRL {name}")
    sens_k: dict[float, Counts] = {}
    for i, k in enumerate(SENSITIVITY_K):
        sens_k[k] = _play(penalty(k), lmrl, lmrl, n_sens, (seed, 39, 10 + i), moves)
        clock(f"penalty k = {k:g}")
    sens_p: dict[tuple[str, float], Counts] = {}
    for i, p in enumerate(SENSITIVITY_P):
        for j, make in enumerate((partially_stochastic, fully_stochastic)):
            sens_p[(make(p).name, p)] = _play(
                make(p), lmrl, lmrl, n_sens, (seed, 39, 20 + 2 * i + j), moves
            )
            clock(f"{make(p).name} p = {p:g}")
    return {
        "table": "3.9",
        "runs": n,
        "runs_sens": n_sens,
        "seconds": clock.seconds(),
        "cpu": clock.cpu(),
        "ours": {g: c.tolist() for g, c in ours.items()},
        "k": {f"{k:g}": c.tolist() for k, c in sens_k.items()},
        "p": {f"{g}@{p:g}": c.tolist() for (g, p), c in sens_p.items()},
    }


def _counts(rows: list[list[int]]) -> Counts:
    return np.asarray(rows, dtype=np.int64)


def render_table_39(data: dict[str, Any]) -> Section:
    """Table 3.9's section from what :func:`measure_table_39` kept."""
    ours = {g: _counts(c) for g, c in data["ours"].items()}
    sens_k = {float(k): _counts(c) for k, c in data["k"].items()}
    sens_p: dict[tuple[str, float], Counts] = {}
    for key, c in data["p"].items():
        g, p = key.split("@")
        sens_p[(g, float(p))] = _counts(c)
    return _section_39(
        data["runs"], data["runs_sens"], ours, sens_k, sens_p, data["seconds"], data["cpu"]
    )


def _grid(published: list[list[float]], counts: Counts, runs: int, title: str) -> list[str]:
    rows = [f"| {title} | a | b | c |", "|---|---:|---:|---:|"]
    for i in range(3):
        cells = [f"{published[i][j]:g} / {_per1000(counts[i, j], runs):.1f}" for j in range(3)]
        rows.append(f"| {ACTION[i]} | " + " | ".join(cells) + " |")
    return rows


def _section_39(
    n: int,
    n_sens: int,
    ours: dict[str, Counts],
    sens_k: dict[float, Counts],
    sens_p: dict[tuple[str, float], Counts],
    seconds: float,
    cpu: float,
) -> Section:
    trials = pub.GAMES_TRIALS["3.9"]
    n_pub = 1000 * trials
    blocks: list[str] = []
    claims: list[Claim] = []
    rates: dict[str, tuple[int, int, float]] = {}
    for name, game in games().items():
        published = np.rint(np.asarray(pub.T39[name]) * trials).astype(np.int64)
        chi2, p_dist = stats.homogeneity(ours[name], published)
        k_ours, k_pub = _optimal(ours[name], game), _optimal(published, game)
        p_opt = stats.two_proportions(k_ours, n, k_pub, n_pub)
        rates[name] = (k_ours, k_pub, p_opt)
        blocks.append("\n".join(_grid(pub.T39[name], ours[name], n, name)))
        blocks.append(
            f"optimum: published {_per1000(k_pub, n_pub):.1f}, ours {_per1000(k_ours, n):.1f} "
            f"per 1000 (Fisher p = {fmt_p(p_opt)}); the nine cells: chi-square "
            f"{chi2:.1f}, p = {fmt_p(p_dist)}."
        )
        claims.append(
            Claim(
                "3.9",
                f"{name}: where LMRL pairs converge, cell by cell (lines 798-810)",
                p_dist >= ALPHA,
                f"chi-square p = {fmt_p(p_dist)}; optimum {_per1000(k_pub, n_pub):.1f} "
                f"published, {_per1000(k_ours, n):.1f} ours",
            )
        )
    consistent = [
        g for g in ("climb", "penalty", "partially-stochastic") if rates[g][0] >= 0.99 * n
    ]
    claims.insert(
        0,
        Claim(
            "3.9",
            "LMRL 'consistently converged to the global optimum in the Climb, Penalty, and "
            "Partially-Stochastic games' (line 796; read: in at least 99 % of the runs)",
            len(consistent) == 3,
            "; ".join(
                f"{g} {_per1000(rates[g][0], n):.1f}"
                for g in ("climb", "penalty", "partially-stochastic")
            )
            + " per 1000",
        ),
    )
    k_full, _, p_full = rates["fully-stochastic"]
    below = k_full < 0.935 * n and p_full < ALPHA
    claims.insert(
        1,
        Claim(
            "3.9",
            "LMRL finds the fully stochastic game's optimum 'in more than 93.5% of the runs' "
            "(line 796)",
            not below,
            f"ours {100 * k_full / n:.1f} %, Fisher p = {fmt_p(p_full)} against 935.2 per 1000",
        ),
    )
    pen = games()["penalty"]
    k_rows = ["| k | optimum | (b, b) | other |", "|---:|---:|---:|---:|"]
    for k, c in sens_k.items():
        opt = _optimal(c, pen)
        k_rows.append(
            f"| {k:g} | {_per1000(opt, n_sens):.1f} | {_per1000(c[1, 1], n_sens):.1f} | "
            f"{_per1000(n_sens - opt - c[1, 1], n_sens):.1f} |"
        )
    p_rows = ["| game | p | optimum per 1000 |", "|---|---:|---:|"]
    for name in ("partially-stochastic", "fully-stochastic"):
        for p in sorted([*SENSITIVITY_P, P_STOCHASTIC]):
            if p == P_STOCHASTIC:
                c, runs = ours[name], n
            else:
                c, runs = sens_p[(name, p)], n_sens
            g = games(p=p)[name]
            p_rows.append(f"| {name} | {p:g} | {_per1000(_optimal(c, g), runs):.1f} |")
    text = f"""## Table 3.9: LMRL against itself (lines 796-810)

{n} runs per game (the dissertation's 10 trials of 1000); each cell is published / ours, runs
per 1000 converged to that joint action (rows the first agent's action). Penalty k =
{PENALTY_K:g}, stochastic p = {P_STOCHASTIC:g} (our choices).

{(chr(10) * 2).join(blocks)}

Sensitivity to the Penalty game's k ({n_sens} runs each; k = {PENALTY_K:g} is the table's):

{chr(10).join(k_rows)}

Sensitivity to the stochastic games' p ({n_sens} runs each; p = {P_STOCHASTIC:g} is the
table's, {n} runs):

{chr(10).join(p_rows)}

Measured time of this table with its sensitivity runs: {cpu:.0f} s of processor time
({seconds:.0f} s wall)."""
    return Section("3.9", REPORT, text, tuple(claims), seconds, cpu)


VARIANTS: dict[str, dict[str, Factory]] = {
    "RL and FMQ on LMRL's per-action temperatures": {
        "RL": functools.partial(RL, schedule="per-action"),
        "FMQ": functools.partial(FMQ, schedule="per-action"),
    },
    "RL on FMQ's temperature and learning rate (the baseline of FMQ's paper)": {
        "RL": functools.partial(RL, schedule="fmq", lam=0.1),
    },
    "EA's fitness the mean of its plays (not lenient)": {
        "EA": functools.partial(EA, fitness="mean"),
    },
}
"""Ablations of Table 3.10: learners replaced by a variant, in every pair that has them."""


def _pair(p: tuple[str, str]) -> str:
    return f"{p[0]}-{p[1]}"


def run_table_310(
    *,
    runs: int | None = None,
    seed: int = 0,
    log: Callable[[str], None] = print,
    moves: int = MOVES,
) -> Section:
    """Table 3.10 measured (:func:`measure_table_310`) and reported."""
    return render_table_310(measure_table_310(runs=runs, seed=seed, log=log, moves=moves))


def measure_table_310(
    *,
    runs: int | None = None,
    seed: int = 0,
    log: Callable[[str], None] = print,
    moves: int = MOVES,
) -> dict[str, Any]:
    """Table 3.10: every pair of RL, FMQ, LMRL and EA in each game; how many runs reached an
    optimum.

    Args:
        runs: runs per pair and game (default 10 000: a third of the dissertation's 30 x 1000,
            to keep the table to minutes); the ablations use a tenth as many.
        seed: the seed; each pair, game and ablation draws from its own generator.
        log: takes one progress line at a time.
        moves: moves per run (the dissertation's 7500; fewer only to test the code).

    Returns:
        what :func:`render_table_310` needs, JSON-able: the runs, the wall time, and the counts
        of runs per joint action (3 x 3) of every pair, game, ablation and sensitivity run.
    """
    n, n_sens = _runs(10_000 if runs is None else runs, "3.10")
    clock = _Clock("3.10", log)
    main: dict[tuple[str, str], dict[str, Counts]] = {}
    for i, pair in enumerate(pub.PAIRS):
        main[pair] = {}
        for j, (name, game) in enumerate(games().items()):
            a, b = LEARNERS[pair[0]], LEARNERS[pair[1]]
            main[pair][name] = _play(game, a, b, n, (seed, 310, i, j), moves)
            clock(f"{_pair(pair)} {name}")
    variants: dict[str, dict[tuple[str, str], dict[str, Counts]]] = {}
    for v, (label, swap) in enumerate(VARIANTS.items()):
        variants[label] = {}
        for i, pair in enumerate(pub.PAIRS):
            if not set(pair) & set(swap):
                continue
            a, b = (swap.get(x, LEARNERS[x]) for x in pair)
            variants[label][pair] = {
                name: _play(game, a, b, n_sens, (seed, 310, 100 + v, i, j), moves)
                for j, (name, game) in enumerate(games().items())
            }
            clock(f"{label}: {_pair(pair)}")
    sens_k: dict[float, dict[tuple[str, str], Counts]] = {}
    for m, k in enumerate(x for x in SENSITIVITY_K if x != PENALTY_K):
        sens_k[k] = {}
        for i, pair in enumerate(pub.PAIRS):
            a, b = LEARNERS[pair[0]], LEARNERS[pair[1]]
            sens_k[k][pair] = _play(penalty(k), a, b, n_sens, (seed, 310, 200 + m, i), moves)
        clock(f"penalty k = {k:g}, every pair")

    def by_pair(t: dict[tuple[str, str], Any]) -> dict[str, Any]:
        return {_pair(p): v for p, v in t.items()}

    def lists(t: dict[str, Counts]) -> dict[str, list[list[int]]]:
        return {g: c.tolist() for g, c in t.items()}

    return {
        "table": "3.10",
        "runs": n,
        "runs_sens": n_sens,
        "seconds": clock.seconds(),
        "cpu": clock.cpu(),
        "main": by_pair({p: lists(t) for p, t in main.items()}),
        "variants": {
            label: by_pair({p: lists(t) for p, t in table.items()})
            for label, table in variants.items()
        },
        "k": {f"{k:g}": by_pair({p: c.tolist() for p, c in t.items()}) for k, t in sens_k.items()},
    }


def render_table_310(data: dict[str, Any]) -> Section:
    """Table 3.10's section from what :func:`measure_table_310` kept."""
    pairs = {_pair(p): p for p in pub.PAIRS}

    def games_of(t: dict[str, list[list[int]]]) -> dict[str, Counts]:
        return {g: _counts(c) for g, c in t.items()}

    main = {pairs[x]: games_of(t) for x, t in data["main"].items()}
    variants = {
        label: {pairs[x]: games_of(t) for x, t in table.items()}
        for label, table in data["variants"].items()
    }
    sens_k = {float(k): {pairs[x]: _counts(c) for x, c in t.items()} for k, t in data["k"].items()}
    return _section_310(
        data["runs"], data["runs_sens"], main, variants, sens_k, data["seconds"], data["cpu"]
    )


def _claims_310(
    rate: dict[tuple[str, str], dict[str, float]], better: Callable[..., bool]
) -> list[Claim]:
    """The prose claims of lines 888-892, each decided on our rates per 1000."""
    c, pen, part, full = ({p: rate[p][g] for p in pub.PAIRS} for g in GAME_NAMES)
    names = {_pair(p): p for p in pub.PAIRS}

    def show(values: dict[tuple[str, str], float], pairs: Sequence[str]) -> str:
        return ", ".join(f"{x} {values[names[x]]:.1f}" for x in pairs)

    low = sorted(_pair(p) for p in pub.PAIRS if c[p] <= 910.0)
    top4 = sorted(pub.PAIRS, key=lambda p: -c[p])[:4]
    smart = ["FMQ-FMQ", "FMQ-LMRL", "LMRL-LMRL"]
    out = [
        Claim(
            "3.10",
            "Climbing: 'all but three learning teams discovered the optimal action more than "
            "91% of the time' (line 888; the three: RL-RL, RL-LMRL, EA-EA)",
            low == sorted(["RL-RL", "RL-LMRL", "EA-EA"]),
            f"ours at or below 910: {', '.join(low) or 'none'}",
        ),
        Claim(
            "3.10",
            "Climbing: FMQ and LMRL the best learners, also with each other (line 888; read: "
            "their three pairs among the four best)",
            all(names[x] in top4 for x in smart),
            show(c, smart) + f"; the four best: {', '.join(_pair(p) for p in top4)}",
        ),
        Claim(
            "3.10",
            "Climbing: FMQ 'also performed very well when paired with RL', unlike LMRL "
            "(line 888; read: RL-FMQ among the four best and above RL-LMRL)",
            names["RL-FMQ"] in top4 and better("climb", "RL-FMQ", "RL-LMRL"),
            show(c, ["RL-FMQ", "RL-LMRL"]),
        ),
        Claim(
            "3.10",
            "Penalty: 'all teams discovered the optimal strategy more than 98% of time' (line 890)",
            all(v > 980.0 for v in pen.values()),
            "lowest: "
            + show(pen, [min((_pair(p) for p in pub.PAIRS), key=lambda x: pen[names[x]])]),
        ),
        Claim(
            "3.10",
            "Partially stochastic: FMQ and LMRL find the optimum 'in almost all the runs' with "
            "themselves or each other (line 890; read: above 980 per 1000)",
            all(part[names[x]] > 980.0 for x in smart),
            show(part, smart),
        ),
        Claim(
            "3.10",
            "Partially stochastic: 'FMQ also helped RL converge' (line 890; read: RL-FMQ above "
            "RL-RL)",
            better("partially-stochastic", "RL-FMQ", "RL-RL"),
            show(part, ["RL-FMQ", "RL-RL"]),
        ),
        Claim(
            "3.10",
            "Partially stochastic: 'the EA algorithm deteriorated significantly across the "
            "board' (line 890; read: every EA pair below its Climbing rate)",
            all(
                better("climb", x, x, against="partially-stochastic")
                for x in ("RL-EA", "FMQ-EA", "LMRL-EA", "EA-EA")
            ),
            "; ".join(
                f"{x} {c[names[x]]:.1f} -> {part[names[x]]:.1f}"
                for x in ("RL-EA", "FMQ-EA", "LMRL-EA", "EA-EA")
            ),
        ),
        Claim(
            "3.10",
            "Fully stochastic: 'only one pair (LMRL-LMRL) efficiently solved the problem' "
            "(line 892; read: LMRL-LMRL at 900 or more, every other pair below 500)",
            full[names["LMRL-LMRL"]] >= 900.0
            and all(v < 500.0 for p, v in full.items() if _pair(p) != "LMRL-LMRL"),
            "LMRL-LMRL "
            + f"{full[names['LMRL-LMRL']]:.1f}; best other: "
            + show(
                full, [max((x for x in names if x != "LMRL-LMRL"), key=lambda x: full[names[x]])]
            ),
        ),
    ]
    selfish = []
    for learner in ("RL", "FMQ", "LMRL"):
        own = f"{learner}-{learner}"
        others = [x for x in names if learner in x.split("-") and x != own]
        selfish.append(all(better("fully-stochastic", own, x) for x in others))
    out.append(
        Claim(
            "3.10",
            "Fully stochastic: 'every method but EA did best by far when paired with itself' "
            "(line 892; read: RL-RL, FMQ-FMQ, LMRL-LMRL each significantly above every other "
            "pair of that learner)",
            all(selfish),
            show(full, ["RL-RL", "FMQ-FMQ", "LMRL-LMRL"])
            + "; failing: "
            + (
                ", ".join(x for x, ok in zip(("RL", "FMQ", "LMRL"), selfish, strict=True) if not ok)
                or "none"
            ),
        )
    )
    return out


def _section_310(
    n: int,
    n_sens: int,
    main: dict[tuple[str, str], dict[str, Counts]],
    variants: dict[str, dict[tuple[str, str], dict[str, Counts]]],
    sens_k: dict[float, dict[tuple[str, str], Counts]],
    seconds: float,
    cpu: float,
) -> Section:
    n_pub = 1000 * pub.GAMES_TRIALS["3.10"]
    gs = games()
    opt = {p: {g: _optimal(main[p][g], gs[g]) for g in GAME_NAMES} for p in pub.PAIRS}
    rate = {p: {g: _per1000(opt[p][g], n) for g in GAME_NAMES} for p in pub.PAIRS}
    names = {_pair(p): p for p in pub.PAIRS}

    def better(game: str, x: str, y: str, against: str | None = None) -> bool:
        """Whether pair ``x`` in ``game`` is significantly above pair ``y`` in ``against``."""
        kx, ky = opt[names[x]][game], opt[names[y]][against or game]
        return kx > ky and stats.two_proportions(kx, n, ky, n) < ALPHA

    rows = ["| pair | " + " | ".join(GAME_NAMES) + " |", "|---|" + "---:|" * len(GAME_NAMES)]
    agree = 0
    for i, p in enumerate(pub.PAIRS):
        cells = []
        for g in GAME_NAMES:
            published = pub.T310[g][i]
            k_pub = round(published * pub.GAMES_TRIALS["3.10"])
            pv = stats.two_proportions(opt[p][g], n, k_pub, n_pub)
            agree += pv >= ALPHA
            cells.append(f"{published:g} / {rate[p][g]:.1f} (p {fmt_p(pv)})")
        rows.append(f"| {_pair(p)} | " + " | ".join(cells) + " |")
    claims = _claims_310(rate, better)
    n_cells = len(pub.PAIRS) * len(GAME_NAMES)
    claims.insert(
        0,
        Claim(
            "3.10",
            "the published optimum counts, pair by pair and game by game (lines 820-886)",
            agree == n_cells,
            f"{agree} of {n_cells} cells not significantly different (Fisher)",
        ),
    )
    var_blocks = []
    for label, table in variants.items():
        lines = [f"{label} ({n_sens} runs each):", "", "| pair | " + " | ".join(GAME_NAMES) + " |"]
        lines.append("|---|" + "---:|" * len(GAME_NAMES))
        for i, p in enumerate(pub.PAIRS):
            if p not in table:
                continue
            cells = [
                f"{pub.T310[g][i]:g} / {_per1000(_optimal(table[p][g], gs[g]), n_sens):.1f}"
                for g in GAME_NAMES
            ]
            lines.append(f"| {_pair(p)} | " + " | ".join(cells) + " |")
        var_blocks.append("\n".join(lines))
    k_head = "| pair | " + " | ".join(f"k = {k:g}" for k in [*sens_k, PENALTY_K]) + " |"
    k_rows = [k_head, "|---|" + "---:|" * (len(sens_k) + 1)]
    for p in pub.PAIRS:
        cells = [f"{_per1000(_optimal(sens_k[k][p], penalty(k)), n_sens):.1f}" for k in sens_k]
        cells.append(f"{rate[p]['penalty']:.1f}")
        k_rows.append(f"| {_pair(p)} | " + " | ".join(cells) + " |")
    text = f"""## Table 3.10: every pair of learners (lines 812-892)

{n} runs per pair and game (the dissertation averages 30 trials of 1000); each cell is
published / ours, runs per 1000 that converged to an optimum, with Fisher's exact test of our
count against the published one ({n_pub} runs). Penalty k = {PENALTY_K:g}, stochastic
p = {P_STOCHASTIC:g} (our choices).

{chr(10).join(rows)}

Ablations: learners replaced by a variant in every pair that has them (published / ours):

{(chr(10) * 2).join(var_blocks)}

Sensitivity to the Penalty game's k, optimum per 1000 ({n_sens} runs each; the last column is
the table's):

{chr(10).join(k_rows)}

Measured time of this table with its ablations: {cpu:.0f} s of processor time
({seconds:.0f} s wall)."""
    return Section("3.10", REPORT, text, tuple(claims), seconds, cpu)
