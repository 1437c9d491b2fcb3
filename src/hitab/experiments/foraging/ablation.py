"""The foraging ablation: which reading of the design and of the world rules flips which verdict.

Every setup is run under each *variant*: the default reading (the text's, where it is clear,
and the world rules this reproduction chose first), one option changed at a time (the
controllers' ``gather``, ``help`` and ``until``, :mod:`hitab.domains.foraging.design`; the
world's ``radius``, ``leave`` and ``pull``, :mod:`hitab.domains.foraging.rules`; a variant
field), the legacy design (``gather=join,help=lacking``, what this reproduction ran before the
options existed), and the combination of the options that each remove a deadlock
(:data:`NO_DEADLOCK`). Each
variant's behaviors are trained for its design (the scripted teachers are the same; the
controllers' drafts and features follow the design) in the trainer's scenes under the default
rules, and reused from the folder when it holds them
(:func:`~hitab.experiments.foraging.trained.trained_behaviors`); the rules apply to the runs.

For every comparison the report gives the difference, its p and the verdict beside the
dissertation's claim. Its first table has one row per variant and one column per claim, with
the p-values Bonferroni-corrected across that whole table (:func:`table_tests`); the tables per
setup below it correct over the setup's comparisons, as the full experiments do.

All runs go to one run store keyed by design, rules and field, so an interrupted ablation
resumes, and the runs of a variant equal to a full experiment's (same seeds, steps and code)
are shared. An ablation of some variants or setups adds their rows to the report and keeps the
others' (:func:`_merge`), each row saying its own runs, steps and code digest.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hitab.domains.foraging.design import LEGACY, Design
from hitab.domains.foraging.rules import Rules
from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.errors import HitabError
from hitab.experiments.foraging.analysis import Test, need_weighted, summarise, table_tests
from hitab.experiments.foraging.report import experiment_rows
from hitab.experiments.foraging.runs import RunResult, RunTask, execute_stored, make_tasks
from hitab.experiments.foraging.setups import ABLATION_RUNS, SETUPS, Claim, Setup
from hitab.experiments.foraging.trained import trained_behaviors
from hitab.experiments.runstore import RunStore, code_digest


@dataclass(frozen=True)
class Variant:
    """One reading: a controllers' design, the world rules and a field per setup.

    Attributes:
        name: the label in the tables (and how ``--variants`` names it).
        design: the controllers' design.
        fields: a variant field by setup name (a setup not named runs on its own field).
        rules: the world's open rules.
    """

    name: str
    design: Design
    fields: tuple[tuple[str, str], ...] = ()
    rules: Rules = field(default_factory=Rules)

    def setup(self, name: str) -> Setup:
        """The setup ``name`` on this variant's field."""
        return SETUPS[name].on_field(dict(self.fields).get(name))

    @property
    def reading(self) -> str:
        """The options this variant changes (``leave=100,until=enough``; "" for the default)."""
        parts = [self.design.changes, self.rules.changes]
        parts += [f"field={f}" for _, f in self.fields]
        return ",".join(p for p in parts if p)


LEAVE = 1000
"""Steps of trying to walk after which a holder of a box that lacks holders lets go, in the
variant ``leave=1000`` and in :data:`NO_DEADLOCK`. Counted over the whole wait: a trained
``goto`` wiggles at its target (it tries to step on about a third of the steps there), so with
100 a holder waiting at its team's gathering point gives up after some 300 steps, before a team
of 25 has walked to it; with 1,000, after some 3,000."""
SHORT_LEAVE = 100
"""The shorter wait of the variant ``leave=100`` (how long a holder waits matters)."""
TIMEOUT = "2000"
"""The gathering timeout (steps) of the variant ``until=2000``."""
NO_DEADLOCK = Variant("no-deadlock", Design(gather="join"), rules=Rules(leave=LEAVE))
"""The combination of the options that each remove a deadlock, so that none is left:
``gather=join`` (a holder of another box lets go as soon as its controller calls it, so a team
never waits for it) and ``leave=1000`` (a team whose pullers wait for helpers that never come
gives up: the pullers let go, and the controller gathers again). ``leave`` alone frees the
stuck holder too, but only after it has tried to walk for 1,000 steps; ``until`` changes when
a gathering ends, which removes no deadlock."""

VARIANTS: tuple[Variant, ...] = (
    Variant("default", Design()),
    Variant("radius=2sqrt", Design(), rules=Rules(radius="2sqrt")),
    Variant("radius=linear", Design(), rules=Rules(radius="linear")),
    Variant(f"leave={LEAVE}", Design(), rules=Rules(leave=LEAVE)),
    Variant(f"leave={SHORT_LEAVE}", Design(), rules=Rules(leave=SHORT_LEAVE)),
    Variant("pull=walkers", Design(), rules=Rules(pull="walkers")),
    Variant("until=enough", Design(until="enough")),
    Variant(f"until={TIMEOUT}", Design(until=TIMEOUT)),
    Variant("gather=join", Design(gather="join")),
    Variant("help=lacking", Design(help="lacking")),
    Variant("legacy", LEGACY),
    NO_DEADLOCK,
    Variant("field=exp1-mixed", Design(), (("exp1", "exp1-mixed"),)),
    Variant("field=exp3-square", Design(), (("exp3", "exp3-square"),)),
)
"""The variants, the default first; a field variant runs only the setup it names."""


def variants_named(names: Sequence[str]) -> tuple[Variant, ...]:
    """The variants called ``names`` (all of them for an empty list), in :data:`VARIANTS`
    order; an unknown name is an error that lists the known ones."""
    known = {v.name: v for v in VARIANTS}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise HitabError(
            f"unknown variant(s) {', '.join(unknown)}, expected some of: {', '.join(known)}"
        )
    return tuple(v for v in VARIANTS if not names or v.name in names)


def _applies(v: Variant, setup: str) -> bool:
    return not v.fields or setup in dict(v.fields)


def verdict(test: Test, claim: Claim) -> str:
    """``agrees``, ``opposite`` (significant the other way) or ``not significant``
    (:meth:`Claim.verdict`)."""
    return claim.verdict(test.diff, test.significant)


def run_ablation(
    setups: Sequence[str],
    *,
    runs: int,
    steps: int,
    workers: int,
    out_dir: Path,
    seed: int = 0,
    train_seed: int = 0,
    variants: Sequence[Variant] = VARIANTS,
    log: Callable[[str], None] = print,
    code: str | None = None,
) -> Path:
    """Run every variant of every setup, write ``foraging-ablation.md`` and its JSON.

    Args:
        code: the code digest (:func:`~hitab.experiments.runstore.code_digest`) of the version
            that ran the ablation: report its stored runs, run nothing (e.g. to add a column to
            the report of runs made by an older commit; every run must be in the store).

    Returns:
        the report's path.
    """
    for name in setups:
        if name not in SETUPS:
            raise HitabError(f"unknown setup {name!r}, expected one of: {', '.join(SETUPS)}")
    folder = out_dir / "foraging-ablation"
    folder.mkdir(parents=True, exist_ok=True)
    store = RunStore(folder / "runs.jsonl")
    store.touch()
    trained: dict[Design, ForagingBehaviors] = {}
    tasks: list[RunTask] = []
    cells: list[tuple[Variant, str, slice]] = []
    for v in variants:
        for name in setups:
            if not _applies(v, name):
                continue
            setup = v.setup(name)
            behaviors = None
            if any(t.behaviors == "trained" for t in setup.treatments):
                if v.design not in trained:
                    trained[v.design] = trained_behaviors(folder, v.design, train_seed, log=log)[0]
                behaviors = trained[v.design]
            mine = make_tasks(
                setup,
                runs=runs,
                steps=steps,
                seed=seed,
                behaviors=behaviors,
                design=v.design,
                rules=v.rules,
            )
            cells.append((v, name, slice(len(tasks), len(tasks) + len(mine))))
            tasks += mine
    t0 = time.perf_counter()
    finished = [0]

    def done(r: RunResult) -> None:
        finished[0] += 1
        log(
            f"ablation: run {finished[0]} done ({r.setup}, {r.treatment}, seed {r.seed}: "
            f"{r.final} boxes, {r.seconds:.1f} s; {time.perf_counter() - t0:.0f} s so far)"
        )

    results, loaded = execute_stored(tasks, store, workers=workers, on_result=done, code=code)
    log(f"ablation: {len(tasks)} runs, {loaded} loaded from {store.path}")
    short = (code or code_digest())[:12]
    rows: list[dict[str, Any]] = []
    for v, name, sl in cells:
        setup = v.setup(name)
        arms, tests = summarise(setup, results[sl])
        by_need = {a.name: _mean_by_need(results[sl], a.name, a.runs) for a in arms}
        rows.append(
            {
                "variant": v.name,
                "design": v.design.label,
                "rules": v.rules.label,
                "setup": name,
                "field": setup.field_name,
                "runs": runs,
                "steps": steps,
                "seed": seed,
                "code": short,
                "means": {a.name: a.final_mean for a in arms},
                "by_need": by_need,
                "half_widths": {a.name: a.final_half_width for a in arms},
                "tests": [
                    {
                        "a": t.a,
                        "b": t.b,
                        "diff": t.diff,
                        "p": t.p,
                        "p_bonferroni": t.p_bonferroni,
                        "verdict": verdict(t, c),
                    }
                    for t, c in zip(tests, setup.claims, strict=True)
                ],
            }
        )
    meta = {
        "train_seed": train_seed,
        "seconds": round(time.perf_counter() - t0, 1),
        "loaded_runs": loaded,
        "sample_counts": {
            d.label: {k: [c.total, c.provided] for k, c in b.counts.items()}
            for d, b in trained.items()
        },
    }
    meta, rows = _merge(folder / "ablation.json", meta, rows, experiment_rows(out_dir, _name))
    (folder / "ablation.json").write_text(json.dumps({**meta, "rows": rows}, indent=1) + "\n")
    path = out_dir / "foraging-ablation.md"
    path.write_text("\n".join(to_markdown(meta, rows)) + "\n")
    return path


def _row_reading(r: Mapping[str, Any]) -> tuple[str, str, str, str]:
    """What a row was run under: (setup, design label, rules label, field); a row written
    before the rules were options ran under the default rules."""
    return (
        r["setup"],
        str(r.get("design")),
        str(r.get("rules", Rules().label)),
        str(r.get("field")),
    )


def _name(setup: str, design: str, rules: str, field_name: str) -> str | None:
    """The name of the variant that reads as given (design and rules labels, field), if any."""
    for v in VARIANTS:
        if _applies(v, setup) and (v.design.label, v.rules.label, v.setup(setup).field_name) == (
            design,
            rules,
            field_name,
        ):
            return v.name
    return None


def _merge(
    path: Path,
    meta: dict[str, Any],
    rows: list[dict[str, Any]],
    experiments: Sequence[dict[str, Any]] = (),
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The rows of the report: this ablation's, those of an earlier one (in ``path``) that this
    one did not run again, and those of the full experiments (``experiments``,
    :func:`~hitab.experiments.foraging.report.experiment_rows`) that have more runs.

    One row per setup and reading (design, rules and field): a new row replaces an earlier one
    of the same reading, and a full experiment's row replaces an ablation row with fewer runs;
    so an ablation of some variants or of one setup adds its rows to the report instead of
    replacing the others'. A kept row says its own runs, steps and code digest (rows of a file
    written before rows carried them take them from that file's header), and is named as the
    variant of the same reading is named now.
    """
    old: dict[str, Any] = {}
    old_rows: list[Any] = []
    if path.exists():
        try:
            old = json.loads(path.read_text())
            old_rows = list(old["rows"])
        except (ValueError, KeyError, TypeError) as e:
            raise HitabError(
                f"{path}: not an ablation's JSON ({e}); move it away to start over"
            ) from e
    if not all(isinstance(r, dict) and isinstance(r.get("setup"), str) for r in old_rows):
        raise HitabError(f"{path}: a row without a setup; move the file away to start over")
    best: dict[tuple[str, str, str, str], dict[str, Any]] = {}
    for r in old_rows:
        reading = _row_reading(r)
        sizes = {"runs": old.get("runs"), "steps": old.get("steps"), "seed": old.get("seed", 0)}
        best[reading] = {**sizes, **r, "variant": _name(*reading) or r.get("variant")}
    for r in rows:
        best[_row_reading(r)] = r
    for r in experiments:
        mine = best.get(_row_reading(r))
        if mine is None or int(mine.get("runs") or 0) < int(r["runs"]):
            best[_row_reading(r)] = r
    order = list(SETUPS)
    rank = {v.name: i for i, v in enumerate(VARIANTS)}

    def place(r: Mapping[str, Any]) -> tuple[int, int]:
        setup = order.index(r["setup"]) if r.get("setup") in order else 99
        return setup, rank.get(str(r.get("variant")), 99)

    merged = sorted(best.values(), key=place)
    counts = {**old.get("sample_counts", {}), **meta["sample_counts"]}
    return {**meta, "sample_counts": counts}, merged


def _mean_by_need(results: Sequence[RunResult], treatment: str, runs: int) -> dict[str, float]:
    """The mean boxes delivered by need over ``treatment``'s ``runs`` runs, by need ascending
    (a need never delivered is absent)."""
    sums: dict[str, float] = {}
    for r in results:
        if r.treatment == treatment:
            for need, n in r.by_need.items():
                sums[need] = sums.get(need, 0.0) + n
    return {need: sums[need] / runs for need in sorted(sums, key=int)}


def _needs(by_need: dict[str, float] | None) -> str:
    """`` (5: 90.5, 25: 7.1; weighted 630)``: mean boxes by need and need-weighted, when the
    row has them."""
    if not by_need:
        return ""
    needs = ", ".join(f"{k}: {v:.1f}" for k, v in by_need.items())
    return f" ({needs}; weighted {need_weighted(by_need):.0f})"


def render(out_dir: Path) -> Path:
    """Rewrite ``foraging-ablation.md`` from ``foraging-ablation/ablation.json`` (no runs)."""
    path = out_dir / "foraging-ablation" / "ablation.json"
    try:
        data = json.loads(path.read_text())
        rows = data.pop("rows")
    except (OSError, ValueError, KeyError, AttributeError) as e:
        raise HitabError(f"{path}: no ablation to render ({e})") from e
    out = out_dir / "foraging-ablation.md"
    out.write_text("\n".join(to_markdown(data, rows)) + "\n")
    return out


def _runs(n: Any) -> str:
    """A row's runs per treatment, ``9 (short)`` below :data:`ABLATION_RUNS`."""
    return f"{n} (short)" if isinstance(n, int) and n < ABLATION_RUNS else str(n)


def _summary_table(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """A row per variant, a column per claim, p Bonferroni-corrected across the table."""
    table = table_tests(rows)
    if not table:
        return []
    claims = sorted({(s, i) for _, s, i in table}, key=lambda c: (list(SETUPS).index(c[0]), c[1]))
    variants = list(dict.fromkeys(v for v, _, _ in table))
    runs = {(str(r["variant"]), r["setup"]): r.get("runs") for r in rows}
    heads = [
        f"{s}: {SETUPS[s].comparisons[i][0]} vs {SETUPS[s].comparisons[i][1]} "
        f"(dissertation: {SETUPS[s].found[i]})"
        for s, i in claims
    ]
    lines = [
        f"## Verdicts per claim ({len(table)} tests, Bonferroni across this table)",
        "",
        "Each cell: the difference of the mean boxes by the last step (a − b), the runs per "
        "treatment, the p of the two-tailed Welch test times the number of tests in this table "
        "(at most 1), and the verdict at that p.",
        "",
        "| variant | " + " | ".join(heads) + " |",
        "| --- |" + " --- |" * len(heads),
    ]
    for v in variants:
        cells = []
        for s, i in claims:
            c = table.get((v, s, i))
            cells.append(
                "—"
                if c is None
                else f"{c['diff']:+.1f} ({_runs(runs.get((v, s)))} runs), p = {c['p_table']:.2g}: "
                f"{c['verdict']}"
            )
        lines.append(f"| {v} | " + " | ".join(cells) + " |")
    return [*lines, ""]


def _variants_table(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """What each variant of the report reads: its design, world rules and fields."""
    seen: dict[str, tuple[str, str, set[str]]] = {}
    for r in rows:
        design, rules = str(r.get("design")), str(r.get("rules", Rules().label))
        entry = seen.setdefault(str(r["variant"]), (design, rules, set()))
        entry[2].add(f"{r['setup']}: {r.get('field')}")
    lines = [
        "## The variants",
        "",
        "| variant | controllers' design | world rules | fields |",
        "| --- | --- | --- | --- |",
    ]
    for name, (design, rules, fields) in seen.items():
        lines.append(f"| {name} | `{design}` | `{rules}` | {', '.join(sorted(fields))} |")
    return [*lines, ""]


def to_markdown(meta: dict[str, Any], rows: Sequence[dict[str, Any]]) -> list[str]:
    """The ablation report: the summary table across every claim, what each variant reads,
    then one table per setup, a row per variant, a column per comparison."""
    lines = [
        "# Box foraging: which reading of the design and the world rules decides which verdict",
        "",
        "Generated by `hitab experiment foraging-ablation` (`src/hitab/experiments/foraging/"
        "ablation.py`); the readings are listed in [foraging.md](foraging.md#how-the-design-is-"
        "read) and [docs/foraging.md](../foraging.md#how-the-design-is-read).",
        "",
        "- Runs and steps per treatment and variant are given in each row and under each "
        f"setup's heading (the dissertation: 100 of 100,000); training seed "
        f"{meta['train_seed']}. The last invocation took {meta['seconds']:.0f} s of wall time "
        f"and loaded {meta['loaded_runs']} runs from the run store; a row is kept until its "
        "setup is run again under the same reading.",
        "- In the tables per setup, each cell: the difference of the mean boxes collected by "
        "the last step (a − b), the Bonferroni-corrected p of a two-tailed Welch test (over the "
        "setup's comparisons), and the verdict beside the dissertation's claim: *agrees* "
        "(significant, its direction), *opposite* (significant, the other direction), *not "
        "significant*. In brackets after a mean: the mean boxes delivered by need (the agents a "
        "box needs) and the need-weighted sum (a box for 25 counts 25).",
        f"- A row of fewer than {ABLATION_RUNS} runs per treatment is marked *short*: a cell "
        "run in part so far, or in an earlier sitting at fewer runs. Its verdict is "
        "provisional; a rerun of its variant and setup at more runs replaces the row.",
        "",
    ]
    lines += _summary_table(rows)
    lines += _variants_table(rows)
    for name in dict.fromkeys(r["setup"] for r in rows):
        mine = [r for r in rows if r["setup"] == name]
        setup = SETUPS[name]
        heads = [
            f"{a} vs {b} (dissertation: {f})"
            for (a, b), f in zip(setup.comparisons, setup.found, strict=True)
        ]
        sizes = sorted(
            {
                (
                    r.get("runs", meta.get("runs")),
                    r.get("steps", meta.get("steps")),
                    r.get("seed", meta.get("seed", 0)),
                    r.get("code", "?"),
                )
                for r in mine
            },
            key=str,
        )
        lines += [
            f"## {name}: {setup.title}",
            "",
            "; ".join(
                f"{n} runs of {st:,} steps per treatment and variant, world seeds from {sd}"
                + (f", code digest `{c}`" if c != "?" else "")
                for n, st, sd, c in sizes
            )
            + ".",
            "",
            "| variant | runs | means (mean ± 95 % CI) | " + " | ".join(heads) + " |",
            "| --- | ---: | --- |" + " --- |" * len(heads),
        ]
        for r in mine:
            means = "; ".join(
                f"{k}: {m:.1f} ± {r['half_widths'][k]:.1f}" + _needs(r.get("by_need", {}).get(k))
                for k, m in r["means"].items()
            )
            cells = [
                f"{t['diff']:+.1f}, p = {t['p_bonferroni']:.2g}: {t['verdict']}" for t in r["tests"]
            ]
            n = r.get("runs", meta.get("runs"))
            lines.append(f"| {r['variant']} | {_runs(n)} | {means} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


__all__ = [
    "LEAVE",
    "NO_DEADLOCK",
    "SHORT_LEAVE",
    "TIMEOUT",
    "VARIANTS",
    "Variant",
    "render",
    "run_ablation",
    "table_tests",
    "to_markdown",
    "variants_named",
    "verdict",
]
