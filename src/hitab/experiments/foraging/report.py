"""The foraging experiments' reports: per-set-up JSON, CSVs and figure, and the markdown report
that sets every comparison beside the dissertation's finding.

A setup run under the default reading writes ``foraging/<setup>.json`` (and ``-runs.csv``,
``-curves.csv``, ``.png``); under another reading of the design, the rules or the field, the
same files with the reading in the name (:func:`stem`, e.g. ``exp2.leave-100``). The report has
every reading found side by side: one column pair per reading in the claims table, one section
per setup and reading.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from hitab.domains.foraging.design import LEGACY, Design
from hitab.domains.foraging.rules import Rules
from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.domains.foraging.training import sample_counts_table
from hitab.errors import HitabError
from hitab.experiments.foraging.analysis import need_weighted, summarise, table_tests
from hitab.experiments.foraging.reading import design_section
from hitab.experiments.foraging.runs import RunResult
from hitab.experiments.foraging.setups import (
    ABLATION_RUNS,
    DEFAULT_RUNS,
    DEFAULT_STEPS,
    SETUPS,
    Setup,
)
from hitab.experiments.foraging.trained import slug
from hitab.experiments.runstore import code_digest

_BEFORE_VARIANTS = {"exp3": "exp3-square"}
"""The field of a setup's summaries written before the field variants (none: its own)."""
DEFAULT_READING = "default"
"""The label of the default reading (the text's design, the default rules, the setup's field)."""


def reading_label(setup: Setup, design: Design, rules: Rules) -> str:
    """What a run of ``setup`` (maybe on a variant field) reads differently from the default:
    ``gather=join,leave=100,field=exp3-square``, or ``"default"``."""
    parts = [design.changes, rules.changes]
    if setup.field_name and setup.field_name != SETUPS[setup.name].field_name:
        parts.append(f"field={setup.field_name}")
    return ",".join(p for p in parts if p) or DEFAULT_READING


def stem(setup: Setup, design: Design, rules: Rules) -> str:
    """The file stem of a setup's results under a reading: ``exp2``, ``exp2.leave-100``."""
    label = reading_label(setup, design, rules)
    return setup.name if label == DEFAULT_READING else f"{setup.name}.{slug(label)}"


def write_setup(
    setup: Setup,
    results: Sequence[RunResult],
    out: Path,
    *,
    behaviors: ForagingBehaviors | None,
    workers: str,
    seconds: float,
    loaded: int = 0,
    design: Design | None = None,
    rules: Rules | None = None,
) -> list[Path]:
    """Write a setup's per-run CSV, figure and summary under ``out/foraging/``.

    ``setup`` may be on a variant field; ``design`` is the controllers' design the runs used and
    ``rules`` the world's rules; the files are named by :func:`stem`.

    Returns:
        the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "foraging"
    folder.mkdir(parents=True, exist_ok=True)
    the_design, the_rules = design or Design(), rules or Rules()
    name = stem(setup, the_design, the_rules)
    arms, tests = summarise(setup, results)
    runs_csv = folder / f"{name}-runs.csv"
    with runs_csv.open("w", newline="") as fh:
        w = csv.writer(fh)
        needs = sorted({k for r in results for k in r.by_need}, key=int)
        w.writerow(
            ["setup", "treatment", "run", "seed", "steps", "collected", "seconds"]
            + [f"collected_need_{k}" for k in needs]
        )
        for r in sorted(results, key=lambda r: (r.treatment, r.run)):
            w.writerow(
                [r.setup, r.treatment, r.run, r.seed, r.steps, r.final, f"{r.seconds:.2f}"]
                + [r.by_need.get(k, 0) for k in needs]
            )
    curves_csv = folder / f"{name}-curves.csv"
    with curves_csv.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["treatment", "t", "mean", "ci_low", "ci_high"])
        for a in arms:
            for t, m, h in zip(a.times, a.mean, a.half_width, strict=True):
                w.writerow([a.name, t, f"{m:.4f}", f"{m - h:.4f}", f"{m + h:.4f}"])
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    for a in arms:
        mean, hw = np.array(a.mean), np.array(a.half_width)
        ax.plot(a.times, mean, label=a.name)
        ax.fill_between(a.times, mean - hw, mean + hw, alpha=0.25)
    ax.set_xlabel("timestep")
    ax.set_ylabel("boxes collected (mean, 95% CI)")
    label = reading_label(setup, the_design, the_rules)
    under = "" if label == DEFAULT_READING else f" (under {label})"
    ax.set_title(f"{setup.name}: {setup.title}{under}", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    png = folder / f"{name}.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    summary = {
        "setup": setup.name,
        "field": setup.field_name,
        "seed": min(r.seed - r.run for r in results),
        "code": code_digest()[:12],
        "design": the_design.to_dict(),
        "rules": the_rules.to_dict(),
        "runs": arms[0].runs,
        "steps": results[0].steps,
        "executor": workers,
        "seconds": round(seconds, 1),
        "loaded_runs": loaded,
        "arms": [asdict(a) for a in arms],
        "tests": [asdict(t) for t in tests],
        "mean_run_seconds": {
            a.name: round(float(np.mean([r.seconds for r in results if r.treatment == a.name])), 2)
            for a in arms
        },
        "sample_counts": sample_counts_table(behaviors) if behaviors is not None else [],
    }
    js = folder / f"{name}.json"
    js.write_text(json.dumps(summary, indent=1) + "\n")
    return [runs_csv, curves_csv, png, js]


def _by_need(runs_csv: Path) -> dict[str, dict[str, float]]:
    """Mean boxes collected per need, by treatment, from a per-run CSV (empty if missing)."""
    if not runs_csv.exists():
        return {}
    with runs_csv.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    out: dict[str, dict[str, float]] = {}
    for name in dict.fromkeys(r["treatment"] for r in rows):
        mine = [r for r in rows if r["treatment"] == name]
        cols = [c for c in mine[0] if c.startswith("collected_need_")]
        out[name] = {
            c.removeprefix("collected_need_"): float(np.mean([float(r[c]) for r in mine]))
            for c in cols
        }
    return out


def _first_seed(runs_csv: Path) -> int | None:
    """The world seed of run 0, from a per-run CSV (None if it has no runs)."""
    if not runs_csv.exists():
        return None
    with runs_csv.open(newline="") as fh:
        seeds = {int(r["seed"]) - int(r["run"]) for r in csv.DictReader(fh)}
    return min(seeds) if seeds else None


def _verdict(test: dict[str, Any]) -> str:
    if not test["significant"]:
        return "no significant difference"
    better = test["a"] if test["diff"] > 0 else test["b"]
    return f"**{better}** significantly better"


def _ablation_verdicts(path: Path) -> tuple[dict[tuple[str, int], list[tuple[str, str]]], str]:
    """(variant, verdict) of every ablation row, by (setup, comparison index), and why none
    could be read from an existing file ("" when it was read or does not exist). A row with raw
    p-values has the verdict of the ablation's summary table (Bonferroni across that table,
    :func:`~hitab.experiments.foraging.analysis.table_tests`); an older row its own. A row of
    fewer than :data:`~hitab.experiments.foraging.setups.ABLATION_RUNS` runs is named with its
    runs and *short*."""
    out: dict[tuple[str, int], list[tuple[str, str]]] = {}
    if not path.exists():
        return out, ""
    try:
        rows = json.loads(path.read_text())["rows"]
        table = table_tests(rows)
        for r in rows:
            for i, t in enumerate(r["tests"]):
                cell = table.get((r["variant"], r["setup"], i))
                verdict = cell["verdict"] if cell is not None else t["verdict"]
                n = r.get("runs")
                short = isinstance(n, int) and n < ABLATION_RUNS
                name = f"{r['variant']} ({n} runs, short)" if short else str(r["variant"])
                out.setdefault((r["setup"], i), []).append((name, verdict))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        return {}, f"{type(e).__name__}: {e}"
    return out, ""


def _reading(s: dict[str, Any]) -> tuple[Setup, Design, Rules, str]:
    """The setup (on its field), design, rules and reading label of a summary."""
    # A summary without a field was written before the field variants existed, when exp3's
    # field was the 225 x 225 one that is now the variant exp3-square; one without a design
    # before the design options existed, under the legacy design.
    field = s["field"] if "field" in s else _BEFORE_VARIANTS.get(s["setup"])
    setup = SETUPS[s["setup"]].on_field(field)
    design = Design.from_dict(s["design"]) if "design" in s else LEGACY
    rules = Rules.from_dict(s.get("rules", {}))
    return setup, design, rules, reading_label(setup, design, rules)


def _claims_section(summaries: Sequence[dict[str, Any]], ablation: Path) -> list[str]:
    """One row per claim of the dissertation: its finding, the verdict here under each reading
    run at full length (side by side), and the verdicts of the ablation's variants."""
    variants, damage = _ablation_verdicts(ablation)
    by_reading: dict[str, dict[str, dict[str, Any]]] = {}
    for s in summaries:
        by_reading.setdefault(_reading(s)[3], {})[s["setup"]] = s
    readings = sorted(by_reading, key=lambda r: r != DEFAULT_READING)  # the default first
    heads = "".join(f" here, {r} | verdict |" for r in readings)
    lines = [
        "## The dissertation's claims, here",
        "",
        "Each comparison of each setup: what the dissertation found, what this report measures "
        "under each reading run (a - b, Bonferroni-corrected p, runs and steps per treatment) "
        "and the verdict: *agrees* (significant, the dissertation's direction), *opposite* "
        "(significant, the other direction), *not significant*; a claim whose significance the "
        "dissertation does not state agrees with a difference of its direction. The last "
        "column gives the verdicts of the same comparison under each reading of the design and "
        "of the world rules in the ablation ([foraging-ablation.md](foraging-ablation.md), "
        "fewer runs per cell, Bonferroni across its table).",
        "",
        f"| setup | a vs b | dissertation |{heads} under the ablation's readings |",
        "| --- | --- | --- |" + " --- | --- |" * len(readings) + " --- |",
    ]
    for name, setup in SETUPS.items():
        ran = [by_reading[r].get(name) for r in readings]
        if not any(ran):
            continue
        for i, (pair, found, claim) in enumerate(
            zip(setup.comparisons, setup.found, setup.claims, strict=True)
        ):
            cells = []
            for summary in ran:
                if summary is None:
                    cells.append("not run | — |")
                    continue
                t = summary["tests"][i]
                cells.append(
                    f"{t['diff']:+.1f}, p = {t['p_bonferroni']:.2g} ({summary['runs']} x "
                    f"{summary['steps']:,}) | {claim.verdict(t['diff'], t['significant'])} |"
                )
            groups: dict[str, list[str]] = {}
            for variant, v in variants.get((name, i), []):
                groups.setdefault(v, []).append(variant)
            ablated = "; ".join(f"{v}: {', '.join(names)}" for v, names in groups.items())
            lines.append(
                f"| {name} | {pair[0]} vs {pair[1]} | {found} | "
                + " ".join(cells)
                + f" {ablated or 'not run'} |"
            )
    if damage:
        lines += ["", f"(The ablation's file `{ablation}` could not be read: {damage}.)"]
    return [*lines, ""]


def _summaries(folder: Path) -> list[tuple[str, dict[str, Any]]]:
    """``(file stem, summary)`` of every setup run in ``folder``: by setup, the default reading
    first."""
    out = []
    for name in SETUPS:
        paths = [folder / f"{name}.json", *sorted(folder.glob(f"{name}.*.json"))]
        out += [(p.stem, json.loads(p.read_text())) for p in paths if p.exists()]
    return out


def _setup_section(file_stem: str, s: dict[str, Any], folder: Path) -> list[str]:
    """The section of one setup under one reading: its runs, means by need and tests."""
    setup, design, rules, label = _reading(s)
    boxes = ", ".join(f"{setup.boxes.count(k)} x size {k}" for k in sorted(set(setup.boxes)))
    under = "" if label == DEFAULT_READING else f" under `{label}`"
    lines = [
        f"## {setup.name}{under}: {setup.title}",
        "",
        f"Dissertation: Figure {setup.figure}, {DEFAULT_RUNS} runs of {DEFAULT_STEPS:,} "
        f"steps per treatment. **This report: {s['runs']} runs of {s['steps']:,} steps per "
        f"treatment** ({s['executor']}, {s['seconds']:.0f} s of wall time"
        + (
            f"; {s['loaded_runs']} of the {s['runs'] * len(setup.treatments)} runs were "
            "loaded from the run store, computed earlier by the same code"
            if s.get("loaded_runs")
            else ""
        )
        + "). Field "
        f"`{setup.field_name}`, {setup.size[0]:.0f} x {setup.size[1]:.0f}, {setup.agents} "
        f"agents, boxes: {boxes}; controllers' design `{design.label}`; world rules "
        f"`{rules.label}`." + (f" {setup.note}" if setup.note else ""),
        "",
        f"![{file_stem}](foraging/{file_stem}.png)",
        "",
        "| treatment | runs | boxes by the last step (mean ± 95 % CI) | of which, by need "
        "(mean) | need-weighted (Σ need × boxes) | s per run |",
        "| --- | ---: | ---: | --- | ---: | ---: |",
    ]
    by_need = _by_need(folder / f"{file_stem}-runs.csv")
    for a in s["arms"]:
        mine = by_need.get(a["name"], {})
        needs = ", ".join(f"{k}: {v:.1f}" for k, v in mine.items())
        weighted = f"{need_weighted(mine):.0f}" if mine else ""
        lines.append(
            f"| {a['name']} | {a['runs']} | {np.mean(a['finals']):.2f} ± "
            f"{a['half_width'][-1]:.2f} | {needs} | {weighted} | "
            f"{s['mean_run_seconds'][a['name']]:.1f} |"
        )
    lines += [
        "",
        "| comparison (a vs b) | a - b | t | p | p (Bonferroni) | here | dissertation |",
        "| --- | ---: | ---: | ---: | ---: | --- | --- |",
    ]
    for t, found in zip(s["tests"], setup.found, strict=True):
        lines.append(
            f"| {t['a']} vs {t['b']} | {t['diff']:+.2f} | {t['t']:.2f} | {t['p']:.3g} | "
            f"{t['p_bonferroni']:.3g} | {_verdict(t)} | {found} |"
        )
    return [*lines, "", f"Dissertation's conclusion: {setup.dissertation}", ""]


def experiment_rows(
    out: Path, name: Callable[[str, str, str, str], str | None]
) -> list[dict[str, Any]]:
    """The full experiments under ``out/foraging/`` as rows of the ablation's report (the
    format of :func:`hitab.experiments.foraging.ablation.run_ablation`'s rows), so that a
    reading run at full length stands in the ablation with all its runs.

    Args:
        out: the results folder.
        name: the variant name of a reading, from (setup, design label, rules label, field);
            None for a reading no variant has (the row is named by its reading then).
    """
    rows = []
    for file_stem, s in _summaries(out / "foraging"):
        setup, design, rules, label = _reading(s)
        by_need = _by_need(out / "foraging" / f"{file_stem}-runs.csv")
        tests = []
        for t, claim in zip(s["tests"], setup.claims, strict=True):
            v = claim.verdict(t["diff"], t["significant"])
            tests.append(
                {k: t[k] for k in ("a", "b", "diff", "p", "p_bonferroni")} | {"verdict": v}
            )
        rows.append(
            {
                "variant": name(setup.name, design.label, rules.label, setup.field_name) or label,
                "design": design.label,
                "rules": rules.label,
                "setup": setup.name,
                "field": setup.field_name,
                "runs": s["runs"],
                "steps": s["steps"],
                "seed": s.get("seed", _first_seed(out / "foraging" / f"{file_stem}-runs.csv")),
                "code": s.get("code", "?"),
                "source": f"foraging/{file_stem}.json",
                "means": {a["name"]: float(np.mean(a["finals"])) for a in s["arms"]},
                "by_need": by_need,
                "half_widths": {a["name"]: a["half_width"][-1] for a in s["arms"]},
                "tests": tests,
            }
        )
    return rows


def write_report(out: Path) -> Path:
    """Write ``out/foraging.md`` from every setup summary found under ``out/foraging/``."""
    folder = out / "foraging"
    found = _summaries(folder)
    summaries = [s for _, s in found]
    if not summaries:
        raise HitabError(f"no foraging results under {folder}; run an experiment first")
    lines = [
        "# Box foraging with agent hierarchies (dissertation section 7.4)",
        "",
        "Generated by `hitab experiment foraging --setup exp1|exp2|exp3` "
        "(`src/hitab/experiments/foraging/`); see `docs/foraging.md` for the world, the "
        "behaviors and how to reproduce. Numbers are measured by the code in this repository.",
        "",
        "Tests: two-tailed Welch t-tests of the boxes collected by the final step, Bonferroni-"
        "corrected for the number of tests of each experiment, at the 95 % level. Bands and "
        "intervals: 95 % t-intervals of the mean over runs. Run `r` of every treatment starts "
        "from the same placement (world seed `r`).",
        "",
        "*Trained* behaviors are the automata learned from the scripted teachers' examples; "
        "*hand-coded* behaviors are the same automata run by the teachers' own rules "
        "(`hitab.runtime.policies`), so the difference between the two is what learning from a "
        "few examples costs."
        + (
            " Fewer runs or steps than the dissertation's mean wider intervals: a difference "
            "reported as not significant here may still exist."
            if any(s["runs"] < DEFAULT_RUNS or s["steps"] < DEFAULT_STEPS for s in summaries)
            else ""
        ),
        "",
    ]
    lines += _claims_section(summaries, out / "foraging-ablation" / "ablation.json")
    # One table per set of trained behaviors (setups run at different times, or under another
    # design, may have used different ones), with the setups that used it.
    tables: dict[str, tuple[list[list[Any]], list[str]]] = {}
    for file_stem, s in found:
        if s["sample_counts"]:
            design = Design.from_dict(s["design"]) if "design" in s else LEGACY
            key = json.dumps([design.label, s["sample_counts"]])
            tables.setdefault(key, (s["sample_counts"], []))[1].append(file_stem)
    if tables:
        lines += [
            "## Trained behaviors: sample counts",
            "",
            "Examples recorded while the scripted teachers trained each automaton (provided: "
            "changes of state and explicit keep-doing; all: with the default examples).",
            "",
        ]
        for key, (counts, setups) in tables.items():
            label = json.loads(key)[0]
            lines += [
                f"Design `{label}`, used by {', '.join(setups)}:",
                "",
                "| automaton | provided | all |",
                "| --- | ---: | ---: |",
            ]
            lines += [f"| {n} | {p} | {t} |" for n, p, t in counts]
            lines.append("")
    lines += design_section()
    for file_stem, s in found:
        lines += _setup_section(file_stem, s, folder)
    path = out / "foraging.md"
    path.write_text("\n".join(lines))
    return path


__all__ = ["experiment_rows", "reading_label", "stem", "write_report", "write_setup"]
