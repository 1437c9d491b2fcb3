"""The foraging experiments' reports: per-set-up JSON, CSVs and figure, and the markdown report
that sets every comparison beside the dissertation's finding."""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from hitab.domains.foraging.design import LEGACY, Design
from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.domains.foraging.training import sample_counts_table
from hitab.errors import HitabError
from hitab.experiments.foraging.analysis import summarise
from hitab.experiments.foraging.reading import design_section
from hitab.experiments.foraging.runs import RunResult
from hitab.experiments.foraging.setups import DEFAULT_RUNS, DEFAULT_STEPS, SETUPS, Setup

_BEFORE_VARIANTS = {"exp3": "exp3-square"}
"""The field of a setup's summaries written before the field variants (none: its own)."""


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
) -> list[Path]:
    """Write a setup's per-run CSV, figure and summary under ``out/foraging/``.

    ``setup`` may be on a variant field; ``design`` is the controllers' design the runs used.

    Returns:
        the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "foraging"
    folder.mkdir(parents=True, exist_ok=True)
    arms, tests = summarise(setup, results)
    runs_csv = folder / f"{setup.name}-runs.csv"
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
    curves_csv = folder / f"{setup.name}-curves.csv"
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
    ax.set_title(f"{setup.name}: {setup.title}", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    png = folder / f"{setup.name}.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    summary = {
        "setup": setup.name,
        "field": setup.field_name,
        "design": (design or Design()).to_dict(),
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
    js = folder / f"{setup.name}.json"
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


def _verdict(test: dict[str, Any]) -> str:
    if not test["significant"]:
        return "no significant difference"
    better = test["a"] if test["diff"] > 0 else test["b"]
    return f"**{better}** significantly better"


def _ablation_verdicts(path: Path) -> tuple[dict[tuple[str, int], list[tuple[str, str]]], str]:
    """(variant, verdict) of every ablation row, by (setup, comparison index), and why none
    could be read from an existing file ("" when it was read or does not exist)."""
    out: dict[tuple[str, int], list[tuple[str, str]]] = {}
    if not path.exists():
        return out, ""
    try:
        for r in json.loads(path.read_text())["rows"]:
            for i, t in enumerate(r["tests"]):
                out.setdefault((r["setup"], i), []).append((r["variant"], t["verdict"]))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        return {}, f"{type(e).__name__}: {e}"
    return out, ""


def _claims_section(summaries: Sequence[dict[str, Any]], ablation: Path) -> list[str]:
    """One row per claim of the dissertation: its finding, the verdict here, and the verdicts
    of the ablation's variants (which reading changes it)."""
    variants, damage = _ablation_verdicts(ablation)
    lines = [
        "## The dissertation's claims, here",
        "",
        "Each comparison of each setup: what the dissertation found, what this report measures "
        "(a - b, Bonferroni-corrected p, runs and steps per treatment) and the verdict: "
        "*agrees* (significant, the dissertation's direction), *opposite* (significant, the "
        "other direction), *not significant*; a claim whose significance the dissertation does "
        "not state agrees with a difference of its direction. The last column gives the "
        "verdicts of the same comparison under each reading of the design in the ablation ("
        "[foraging-ablation.md](foraging-ablation.md), fewer runs per cell).",
        "",
        "| setup | a vs b | dissertation | here | verdict | under the ablation's readings |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for s in summaries:
        setup = SETUPS[s["setup"]]
        for i, (t, found, claim) in enumerate(
            zip(s["tests"], setup.found, setup.claims, strict=True)
        ):
            groups: dict[str, list[str]] = {}
            for name, v in variants.get((setup.name, i), []):
                groups.setdefault(v, []).append(name)
            readings = "; ".join(f"{v}: {', '.join(names)}" for v, names in groups.items())
            lines.append(
                f"| {setup.name} | {t['a']} vs {t['b']} | {found} | {t['diff']:+.1f}, p = "
                f"{t['p_bonferroni']:.2g} ({s['runs']} x {s['steps']:,}) | "
                f"{claim.verdict(t['diff'], t['significant'])} | {readings or 'not run'} |"
            )
    if damage:
        lines += ["", f"(The ablation's file `{ablation}` could not be read: {damage}.)"]
    return [*lines, ""]


def write_report(out: Path) -> Path:
    """Write ``out/foraging.md`` from every setup summary found under ``out/foraging/``."""
    folder = out / "foraging"
    summaries = []
    for name in SETUPS:
        p = folder / f"{name}.json"
        if p.exists():
            summaries.append(json.loads(p.read_text()))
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
    for s in summaries:
        if s["sample_counts"]:
            design = Design.from_dict(s["design"]) if "design" in s else LEGACY
            key = json.dumps([design.label, s["sample_counts"]])
            tables.setdefault(key, (s["sample_counts"], []))[1].append(s["setup"])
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
    for s in summaries:
        # A summary without a field was written before the field variants existed, when
        # exp3's field was the 225 x 225 one that is now the variant exp3-square.
        field = s["field"] if "field" in s else _BEFORE_VARIANTS.get(s["setup"])
        setup = SETUPS[s["setup"]].on_field(field)
        design = Design.from_dict(s["design"]) if "design" in s else LEGACY
        boxes = ", ".join(f"{setup.boxes.count(k)} x size {k}" for k in sorted(set(setup.boxes)))
        lines += [
            f"## {setup.name}: {setup.title}",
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
            f"agents, boxes: {boxes}; controllers' design `{design.label}`."
            + (f" {setup.note}" if setup.note else ""),
            "",
            f"![{setup.name}](foraging/{setup.name}.png)",
            "",
            "| treatment | runs | boxes by the last step (mean ± 95 % CI) | of which, by need "
            "(mean) | s per run |",
            "| --- | ---: | ---: | --- | ---: |",
        ]
        by_need = _by_need(folder / f"{setup.name}-runs.csv")
        for a in s["arms"]:
            needs = ", ".join(f"{k}: {v:.1f}" for k, v in by_need.get(a["name"], {}).items())
            lines.append(
                f"| {a['name']} | {a['runs']} | {np.mean(a['finals']):.2f} ± "
                f"{a['half_width'][-1]:.2f} | {needs} | {s['mean_run_seconds'][a['name']]:.1f} |"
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
        lines += ["", f"Dissertation's conclusion: {setup.dissertation}", ""]
    path = out / "foraging.md"
    path.write_text("\n".join(lines))
    return path


__all__ = ["write_report", "write_setup"]
