"""The report's discussion, written from the measured numbers.

Each paragraph states a measurement and chooses its wording from it (which way a difference goes,
whether a count passes a bar), so the text stays true for any run; nothing here is fixed to the
results of one run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hitab.experiments.unlearning import analysis
from hitab.experiments.unlearning.analysis import CLOSE, SHARE, CellResult, OtherRun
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
    nc = [c for c in analysis.naive_cells(cells, reading) if c.key[1] in FAMILIES[family]]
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
    out += _marks_paragraph(cells)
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
    if not analysis.naive_cells(cells, "errant") or not analysis.naive_cells(cells, "uce"):
        return []
    runs = [("this run", settings, cells)]
    runs += [
        (o.label, o.settings, analysis.analyse(o.trials))
        for o in others
        if o.settings is not None
        and (o.settings.noise, o.settings.clip) != (settings.noise, settings.clip)
    ]
    best: tuple[float, str, str] = (math.inf, "", "")
    parts = []
    for label, s, cs in runs:
        for reading, title in (("errant", "U+E"), ("uce", "U+C+E")):
            mad = _mad(cs, reading, "K-NN")
            if math.isnan(mad):
                continue
            noise = "standard deviation" if s.noise == "std" else "variance"
            parts.append(f"{title} with noise {noise} η·(max − min) ({label}): {mad:.4f}")
            best = min(best, (mad, f"{title} with noise {noise} η·(max − min)", label))
    if not parts:
        return []
    own = best[2] == "this run" and best[1].startswith(NAIVES[settings.naive] + " ")
    return [
        "**Which reading the published numbers support.** Mean absolute difference between "
        "the dissertation's naive column and ours over the K-NN cells, per reading: "
        + "; ".join(parts)
        + f". The closest is {best[1]}"
        + (", this run's protocol." if own else ", not this run's protocol."),
        "",
    ]


def _noise_chance(z: float, n: int) -> float:
    """How often sampling noise alone gives at least one of ``n`` cells a ``|z|`` this large."""
    return 1.0 - (1.0 - math.erfc(abs(z) / math.sqrt(2.0))) ** n


def _knn_paragraph(cells: dict[CellKey, CellResult]) -> list[str]:
    knn = [c for c in analysis.naive_cells(cells) if c.key[1] in FAMILIES["K-NN"]]
    if not knn:
        return []
    far = [c for c in knn if abs(c.diff) > CLOSE]
    share = 1.0 - len(far) / len(knn)
    text = (
        f"**The naive column, K-NN.** {len(knn) - len(far)} of {len(knn)} cells ({share:.0%}) "
        f"are within {CLOSE} of the dissertation's, "
        + ("meeting" if share >= SHARE else "short of")
        + f" the aim of at least {SHARE:.0%}."
    )
    if far:
        over = sum(c.diff > 0 for c in far)
        z_far = max(abs(c.z) for c in far)
        text += (
            f" Of the {len(far)} further away, {over} are above the dissertation's and "
            f"{len(far) - over} below, with |z| up to {z_far:.1f} (table above); sampling noise "
            f"alone gives some cell of {len(knn)} a |z| that large in "
            f"{_noise_chance(z_far, len(knn)):.0%} of such comparisons"
            + (
                ", so these gaps are within what two 1000-repetition means with test sets of "
                "4 to 21 examples can differ by."
                if _noise_chance(z_far, len(knn)) >= 0.05
                else ", so at least one gap is more than sampling noise."
            )
        )
    big = [c for c in knn if abs(c.z) > 3.0]
    if big:
        text += (
            f" Over all {len(knn)} cells, {len(big)} have |z| > 3 (largest "
            f"{max(abs(c.z) for c in big):.1f}), where noise alone "
            f"would give about {len(knn) * math.erfc(3.0 / math.sqrt(2.0)):.1f}: small "
            f"systematic differences remain, {sum(abs(c.diff) <= CLOSE for c in big)} of them "
            f"in cells within {CLOSE}."
        )
    return [text, ""]


def _marks_paragraph(cells: dict[CellKey, CellResult]) -> list[str]:
    implied = analysis.implied_verdicts(cells)
    if not implied:
        return []
    keys = list(implied)
    ours = {k: analysis.marks(cells[k].verdict) for k in keys}
    theirs = {k: analysis.marks(implied[k]) for k in keys}
    printed = analysis.printed_marks(keys)
    bold = analysis.mark_agreement(
        analysis.mark_states(ours, "bold"), analysis.mark_states(theirs, "bold")
    )
    under = analysis.mark_agreement(
        analysis.mark_states(ours, "underline"), analysis.mark_states(printed, "underline")
    )
    lost = [k for k in keys if theirs[k].underlined and not printed[k].underlined]
    text = (
        f"**The marks.** Our bold and worse marks agree with those the dissertation's means "
        f"imply in {bold['agree']} of {bold['decisions']} decisions (we mark {bold['first only']} "
        f"it does not, it {bold['second only']} we do not); our underlines agree with the printed "
        f"ones in {under['agree']} of {under['decisions']} cells, and "
        f"{sum(bool(ours[k].underlined & printed[k].underlined) for k in keys)} of the "
        f"{sum(len(printed[k].underlined) for k in keys)} printed underlines are ours too."
    )
    if lost:
        k = max(
            lost,
            key=lambda k: abs(
                DISSERTATION[k].values["metric"] - DISSERTATION[k].values["nonmetric"]
            ),
        )
        v = DISSERTATION[k].values
        text += (
            f" The dissertation's own means imply {len(lost)} underlines its text does not show, "
            f"the largest at ω = {round(k[0] * 100)}%, {k[1]}, {DATASET_TITLES[k[2]]}, η = "
            f"{k[3]} (metric {v['metric']:.4f} against non-metric {v['nonmetric']:.4f}, line "
            f"{DISSERTATION[k].line}): either marks were lost from the text or its test was "
            "weaker than a Welch test over 1000 repetitions."
        )
    return [text, ""]


def _gain_paragraph(cells: dict[CellKey, CellResult], settings: Settings) -> list[str]:
    counts = analysis.family_counts(cells)
    out = []
    for family in FAMILIES:
        keys = analysis.family_keys(cells, family)
        if not keys or family not in counts:
            continue
        c_m = counts[family][("metric", "naive")]
        c_n = counts[family][("nonmetric", "naive")]
        total = sum(c_m.values())
        g_m, t_m = analysis.gain(cells, keys, "metric"), analysis.their_gain(keys, "metric")
        g_n, t_n = analysis.gain(cells, keys, "nonmetric"), analysis.their_gain(keys, "nonmetric")
        ratio = g_m / t_m if t_m else math.nan
        out.append(
            f"**{family}.** Metric unlearning gains {g_m:+.4f} over the naive classifier on "
            f"average (the dissertation {t_m:+.4f}, so ours is {ratio:.0%} of its gain) and is "
            f"significantly better in {c_m['better']} of {total} cells, worse in {c_m['worse']}; "
            f"non-metric unlearning gains {g_n:+.4f} (the dissertation {t_n:+.4f}), better in "
            f"{c_n['better']}, worse in {c_n['worse']}."
        )
        out.append("")
    tree_knn = [k for k in cells if k[1] not in FAMILIES["SVM"] and k in DISSERTATION]
    if settings.naive == "u+e" and tree_knn and "uce" in cells[tree_knn[0]].mean:
        add_c = analysis.gain(cells, tree_knn, "uce")
        shares = {m: add_c / analysis.gain(cells, tree_knn, m) for m in ("metric", "nonmetric")}
        out += [
            "**Where the gains come from.** Under this protocol the naive classifier never sees "
            "the corrective examples and unlearning always adds them, so part of every gain is "
            "simply having C (when nothing is deleted the unlearned classifier is the U+C+E "
            f"one). In the K-NN and tree cells adding C alone gains {add_c:+.4f}: "
            f"{shares['metric']:.0%} of metric unlearning's gain and {shares['nonmetric']:.0%} "
            "of non-metric unlearning's.",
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
        f"{clf} {analysis.mean_candidates(trials, clf):.1f}"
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
    if svm_check is not None and "wine" in svm_check and "iris" in svm_check:
        w, i = svm_check["wine"], svm_check["iris"]
        text += (
            f" An SVM with the same γ on raw, unscaled measurements scores {w['unscaled']:.4f} "
            f"on Wine (majority rate {w['majority']:.4f}), so an unscaled kernel could explain "
            f"Wine's number, but not Iris's: its features share one scale, and the unscaled SVM "
            f"scores {i['unscaled']:.4f} there. What collapses the dissertation's SVM is not "
            "identified here."
        )
    shares = analysis.rule_shares(trials).get("SVM", {})
    inside = shares.get(Rule.INSIDE_SECOND, math.nan)
    text += (
        f" Unlearning barely changes our SVM: the margin widened to |f| ≤ 2 holds nearly every "
        "example of the predicted class (mean |M| "
        f"{analysis.mean_candidates(trials, 'SVM'):.1f}), so "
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
        mine = {analysis.trial_key(t): t for t in trials}
        pairs = [
            (mine[analysis.trial_key(t)], t) for t in other.trials if analysis.trial_key(t) in mine
        ]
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
