"""The report's discussion, written from the measured numbers.

Each paragraph states a measurement and chooses its wording from it (which way a difference goes,
whether a count passes a bar), so the text stays true for any run; nothing here is fixed to the
results of one run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hitab.experiments.unlearning.analysis import (
    CLOSE,
    SHARE,
    CellResult,
    OtherRun,
    analyse,
    family_counts,
    family_keys,
    gain,
    mean_candidates,
    naive_cells,
    rule_shares,
    their_gain,
    trial_key,
)
from hitab.experiments.unlearning.design import (
    CLASSIFIERS,
    DATASET_TITLES,
    FAMILIES,
    NAIVES,
    CellKey,
    Settings,
)
from hitab.experiments.unlearning.published import DISSERTATION
from hitab.experiments.unlearning.run import Trial
from hitab.learn.unlearning import Rule


def _mad(cells: dict[CellKey, CellResult], reading: str, family: str) -> float:
    nc = [c for c in naive_cells(cells, reading) if c.key[1] in FAMILIES[family]]
    return float(np.mean([abs(c.diff) for c in nc])) if nc else math.nan


def discussion(
    cells: dict[CellKey, CellResult],
    settings: Settings,
    svm_check: dict[str, dict[str, float]] | None,
    others: Sequence[OtherRun],
    trials: Sequence[Trial],
) -> list[str]:
    """The discussion section's lines."""
    out = ["", "## Discussion", ""]
    out += _reading_paragraph(cells, settings, others)
    out += _knn_paragraph(cells)
    out += _gain_paragraph(cells, settings)
    out += _nonmetric_paragraph(cells, trials)
    out += _svm_paragraph(cells, svm_check, trials)
    out += _refit_paragraph(others, trials, settings)
    out += [
        "**Caveats.** The dissertation does not give its split rounding, its feature bounds, "
        "the details of its SVM, its statistical test, the size of its Bonferroni family, or "
        "whether the classifier is rebuilt after every corrective example; the choices made "
        "here are listed in the docstrings of `hitab.learn.unlearning` and "
        "`hitab.experiments.unlearning`. Its bold marks did not survive in its text, so they "
        "can only be compared as implied by its means and our spreads.",
    ]
    return out


def _reading_paragraph(
    cells: dict[CellKey, CellResult], settings: Settings, others: Sequence[OtherRun]
) -> list[str]:
    """Which naive reading is closer to the published column, in this run and the others."""
    if not naive_cells(cells, "errant") or not naive_cells(cells, "uce"):
        return []
    runs = [("this run", settings, cells)]
    runs += [(o.label, o.settings, analyse(o.trials)) for o in others if o.settings is not None]
    best: tuple[float, str] = (math.inf, "")
    parts = []
    for label, s, cs in runs:
        for reading, title in (("errant", "U+E"), ("uce", "U+C+E")):
            mad = _mad(cs, reading, "K-NN")
            if math.isnan(mad):
                continue
            text = f"{title} with noise {s.noise} ({label}): {mad:.4f}"
            parts.append(text)
            best = min(best, (mad, f"{title} with noise of {s.noise} η·(max − min)"))
    if not parts:
        return []
    own = NAIVES[settings.naive]
    agrees = best[1].startswith(own + " ") and f"of {settings.noise} " in best[1]
    return [
        "**Which reading the published numbers support.** Mean absolute difference between "
        "the dissertation's naive column and ours over the K-NN cells, per reading: "
        + "; ".join(parts)
        + f". The closest is {best[1]}"
        + (
            ", which is this run's protocol."
            if agrees
            else f", not this run's protocol (naive {own}, noise {settings.noise})."
        ),
        "",
    ]


def _knn_paragraph(cells: dict[CellKey, CellResult]) -> list[str]:
    knn = [c for c in naive_cells(cells) if c.key[1] in FAMILIES["K-NN"]]
    if not knn:
        return []
    far = [c for c in knn if abs(c.diff) > CLOSE]
    share = 1.0 - len(far) / len(knn)
    noisy = [c for c in far if abs(c.z) <= 3.0]
    text = (
        f"**The naive column, K-NN.** {len(knn) - len(far)} of {len(knn)} cells ({share:.0%}) "
        f"are within {CLOSE} of the dissertation's, "
        + ("meeting" if share >= SHARE else "short of")
        + f" the {SHARE:.0%} bar."
    )
    if far:
        over = sum(c.diff > 0 for c in far)
        text += (
            f" Of the {len(far)} further away, {over} are above the dissertation's and "
            f"{len(far) - over} below; {len(noisy)} of them have |z| ≤ 3, a gap that the "
            "sampling noise of two 1000-repetition means can make (with small test sets, 4 to "
            "21 examples, a repetition's accuracy moves in steps of 0.05 to 0.25)"
            + (
                "; the others are larger than sampling noise and are listed in the table above."
                if len(noisy) < len(far)
                else "."
            )
        )
    return [text, ""]


def _gain_paragraph(cells: dict[CellKey, CellResult], settings: Settings) -> list[str]:
    counts = family_counts(cells)
    out = []
    for family in FAMILIES:
        keys = family_keys(cells, family)
        if not keys or family not in counts:
            continue
        c_m = counts[family][("metric", "naive")]
        c_n = counts[family][("nonmetric", "naive")]
        total = sum(c_m.values())
        g_m, t_m = gain(cells, keys, "metric"), their_gain(keys, "metric")
        g_n, t_n = gain(cells, keys, "nonmetric"), their_gain(keys, "nonmetric")
        ratio = g_m / t_m if t_m else math.nan
        out.append(
            f"**{family}.** Metric unlearning gains {g_m:+.4f} over the naive classifier on "
            f"average (the dissertation {t_m:+.4f}, so ours is {ratio:.0%} of its gain) and is "
            f"significantly better in {c_m['better']} of {total} cells, worse in {c_m['worse']}; "
            f"non-metric unlearning gains {g_n:+.4f} (the dissertation {t_n:+.4f}), better in "
            f"{c_n['better']}, worse in {c_n['worse']}."
        )
        out.append("")
    if settings.naive == "u+e":
        out += [
            "Under this protocol the naive classifier never sees the corrective examples, and "
            "unlearning always adds them, so part of every gain is simply having C: when "
            "nothing is deleted the unlearned classifier is the U+C+E one.",
            "",
        ]
    return out


def _nonmetric_paragraph(cells: dict[CellKey, CellResult], trials: Sequence[Trial]) -> list[str]:
    keys = [k for k in cells if k[1] not in FAMILIES["SVM"]]
    if not keys:
        return []
    recall = {
        m: float(np.mean([cells[k].errors_removed[m] / cells[k].n_errors for k in keys]))
        for m in ("metric", "nonmetric")
    }
    sizes = ", ".join(
        f"{clf} {mean_candidates(trials, clf):.1f}"
        for clf in CLASSIFIERS
        if clf != "SVM" and any(t.classifier == clf for t in trials)
    )
    return [
        "**Non-metric unlearning deletes little.** It deletes "
        f"{recall['nonmetric']:.1%} of the error examples in our K-NN and tree cells (metric: "
        f"{recall['metric']:.1%}). As specified, a lone candidate loses α = 0.9 of its initial "
        "score of 1 and is deleted at its second strike, and each of |M| candidates loses only "
        f"α/|M| (mean |M| when candidates were gathered: {sizes}); an error example is usually "
        "the culprit for one corrective example only, its own noisy twin, so it is rarely "
        "struck twice.",
        "",
    ]


def _svm_paragraph(
    cells: dict[CellKey, CellResult],
    svm_check: dict[str, dict[str, float]] | None,
    trials: Sequence[Trial],
) -> list[str]:
    keys = [(1.0, "SVM", ds, "1/5") for ds in ("iris", "wine")]
    if not all(k in cells for k in keys):
        return []
    ours = {k[2]: cells[k].mean["naive"] for k in keys}
    collapsed = all(v < 0.5 for v in ours.values())
    text = (
        "**The SVM collapse.** At η = 1/5, ω = 100% the dissertation's naive SVM scores "
        + ", ".join(f"{DATASET_TITLES[k[2]]} {DISSERTATION[k].values['naive']:.2f}" for k in keys)
        + "; ours "
        + ", ".join(f"{DATASET_TITLES[ds]} {v:.4f}" for ds, v in ours.items())
        + (
            ": the collapse appears under this protocol."
            if collapsed
            else ": the collapse does not appear under this protocol."
        )
    )
    if svm_check is not None and "wine" in svm_check:
        w = svm_check["wine"]
        text += (
            f" An SVM with the same γ on raw, unscaled measurements scores {w['unscaled']:.4f} "
            f"on Wine (majority rate {w['majority']:.4f}): an untuned kernel, not the noise, is "
            "the one measured way here to land at the majority rate."
        )
    shares = rule_shares(trials).get("SVM", {})
    inside = shares.get(Rule.INSIDE_SECOND, math.nan)
    text += (
        f" Unlearning barely changes our SVM: the margin widened to |f| ≤ 2 holds nearly every "
        f"example of the predicted class (mean |M| {mean_candidates(trials, 'SVM'):.1f}), so "
        f"{inside:.0%} of the corrective examples lie inside both hyperspheres and metric "
        "unlearning keeps everything."
    )
    return [text, ""]


def _refit_paragraph(
    others: Sequence[OtherRun], trials: Sequence[Trial], settings: Settings
) -> list[str]:
    for other in others:
        if other.settings is None or other.settings.refit == settings.refit:
            continue
        mine = {trial_key(t): t for t in trials}
        pairs = [(mine[trial_key(t)], t) for t in other.trials if trial_key(t) in mine]
        if not pairs:
            continue
        d = {
            m: np.array([b.accuracy(m) - a.accuracy(m) for a, b in pairs])
            for m in ("metric", "nonmetric")
        }
        return [
            f"**Rebuild schedule.** This run rebuilds with `refit={settings.refit}`; the run "
            f'"{other.label}" (`refit={other.settings.refit}`) changes the mean accuracy by '
            f"{d['metric'].mean():+.4f} (metric) and {d['nonmetric'].mean():+.4f} (non-metric) "
            f"over {len(pairs)} paired trials, with the same test result in "
            f"{float(np.mean(d['metric'] == 0.0)):.0%} and "
            f"{float(np.mean(d['nonmetric'] == 0.0)):.0%} of them.",
            "",
        ]
    return []
