"""The foraging ablation (issue 13, step 4): which reading of the design flips which verdict.

Every setup is run under each *variant*: the default reading (the text's, where it is clear), one
option changed at a time (``gather=join``, ``help=lacking``, a variant field), and the legacy
design (``gather=join,help=lacking``, what this reproduction ran before the options existed).
Each variant's trained behaviors are trained for its design (the scripted teachers are the
same; the controllers' drafts and features follow the design). For every comparison of a setup
the table gives the difference, its Bonferroni-corrected p and the verdict beside the
dissertation's claim, so a reader sees which choice decides which claim.

All runs go to one run store keyed by design and field, so an interrupted ablation resumes, and
the runs of a variant equal to a full experiment's (same seeds, steps and code) are shared.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hitab.domains.foraging.design import LEGACY, Design
from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.errors import HitabError
from hitab.experiments.foraging.analysis import Test, summarise
from hitab.experiments.foraging.runs import RunResult, RunTask, execute_stored, make_tasks
from hitab.experiments.foraging.setups import SETUPS, Claim, Setup
from hitab.experiments.runstore import RunStore, code_digest


@dataclass(frozen=True)
class Variant:
    """One reading of the design: a controllers' design and a field per setup.

    Attributes:
        name: the label in the table.
        design: the controllers' design.
        fields: a variant field by setup name (a setup not named runs on its own field).
    """

    name: str
    design: Design
    fields: tuple[tuple[str, str], ...] = ()

    def setup(self, name: str) -> Setup:
        """The setup ``name`` on this variant's field."""
        return SETUPS[name].on_field(dict(self.fields).get(name))


VARIANTS: tuple[Variant, ...] = (
    Variant("default (the text's reading)", Design()),
    Variant("gather=join", Design(gather="join")),
    Variant("help=lacking", Design(help="lacking")),
    Variant("legacy: gather=join,help=lacking", LEGACY),
    Variant("field exp1-mixed", Design(), (("exp1", "exp1-mixed"),)),
    Variant("field exp3-square", Design(), (("exp3", "exp3-square"),)),
)
"""The variants, the default first; a field variant runs only the setup it names."""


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
    from hitab.domains.foraging.training import train_behaviors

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
                    log(f"training the behaviors for design {v.design.label} ...")
                    trained[v.design] = train_behaviors(train_seed, design=v.design)
                    path = folder / f"behaviors-{v.design.gather}-{v.design.help}.json"
                    path.write_text(json.dumps(trained[v.design].to_dict()) + "\n")
                behaviors = trained[v.design]
            mine = make_tasks(
                setup, runs=runs, steps=steps, seed=seed, behaviors=behaviors, design=v.design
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
    meta, rows = _merge(folder / "ablation.json", meta, rows)
    (folder / "ablation.json").write_text(json.dumps({**meta, "rows": rows}, indent=1) + "\n")
    path = out_dir / "foraging-ablation.md"
    path.write_text("\n".join(to_markdown(meta, rows)) + "\n")
    return path


def _merge(
    path: Path, meta: dict[str, Any], rows: list[dict[str, Any]]
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Keep the rows of an earlier ablation (in ``path``) of the setups this one did not run.

    An ablation of one setup thus adds its table to the report instead of replacing the
    others'. A kept row says its own runs, steps and code digest; rows of a file written before
    rows carried them take them from that file's header.
    """
    if not path.exists():
        return meta, rows
    try:
        old = json.loads(path.read_text())
        old_rows = list(old["rows"])
    except (ValueError, KeyError, TypeError) as e:
        raise HitabError(f"{path}: not an ablation's JSON ({e}); move it away to start over") from e
    if not all(isinstance(r, dict) and isinstance(r.get("setup"), str) for r in old_rows):
        raise HitabError(f"{path}: a row without a setup; move the file away to start over")
    ran = {r["setup"] for r in rows}
    kept = [
        {"runs": old.get("runs"), "steps": old.get("steps"), "seed": old.get("seed", 0), **r}
        for r in old_rows
        if r.get("setup") not in ran
    ]
    order = list(SETUPS)
    merged = sorted(
        kept + rows, key=lambda r: order.index(r["setup"]) if r.get("setup") in order else 99
    )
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
    """`` (5: 90.5, 25: 7.1)``: mean boxes by need, when the row has them."""
    if not by_need:
        return ""
    return " (" + ", ".join(f"{k}: {v:.1f}" for k, v in by_need.items()) + ")"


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


def to_markdown(meta: dict[str, Any], rows: Sequence[dict[str, Any]]) -> list[str]:
    """The ablation report: one table per setup, a row per variant, a column per comparison."""
    lines = [
        "# Box foraging: which reading of the design decides which verdict",
        "",
        "Generated by `hitab experiment foraging-ablation` (`src/hitab/experiments/foraging/"
        "ablation.py`); the readings are listed in [foraging.md](foraging.md#how-the-design-is-"
        "read) and [docs/foraging.md](../foraging.md#how-the-design-is-read).",
        "",
        "- Runs and steps per treatment and variant are given under each setup's heading (the "
        f"dissertation: 100 of 100,000); training seed {meta['train_seed']}. The last "
        f"invocation took {meta['seconds']:.0f} s of wall time and loaded "
        f"{meta['loaded_runs']} runs from the run store; a setup's rows are kept until that "
        "setup is run again.",
        "- Each cell: the difference of the mean boxes collected by the last step (a − b), the "
        "Bonferroni-corrected p of a two-tailed Welch test (over the setup's comparisons), and "
        "the verdict beside the dissertation's claim: *agrees* (significant, its direction), "
        "*opposite* (significant, the other direction), *not significant*. In brackets after "
        "a mean: the mean boxes delivered by need (the agents a box needs).",
        "",
    ]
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
            }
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
            "| variant | means (mean ± 95 % CI) | " + " | ".join(heads) + " |",
            "| --- | --- |" + " --- |" * len(heads),
        ]
        for r in mine:
            means = "; ".join(
                f"{k}: {m:.1f} ± {r['half_widths'][k]:.1f}" + _needs(r.get("by_need", {}).get(k))
                for k, m in r["means"].items()
            )
            cells = [
                f"{t['diff']:+.1f}, p = {t['p_bonferroni']:.2g}: {t['verdict']}" for t in r["tests"]
            ]
            lines.append(f"| {r['variant']} | {means} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


__all__ = ["VARIANTS", "Variant", "render", "run_ablation", "to_markdown", "verdict"]
