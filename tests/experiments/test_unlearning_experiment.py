"""The unlearning experiment (section 5.3): seeded smoke runs, protocols, worker independence,
the published tables, the statistics and marks, the report and the command line."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from hitab.cli import app
from hitab.errors import HitabError
from hitab.experiments.unlearning import (
    DISSERTATION,
    ETAS,
    METHODS,
    OMEGAS,
    PROTOCOLS,
    OtherRun,
    Settings,
    Trial,
    analyse,
    family_counts,
    fit_models,
    implied_verdicts,
    make_errors,
    marks,
    naive_cells,
    read_csv,
    rule_shares,
    run_trials,
    split_sizes,
    to_markdown,
    write_csv,
)

SMALL = Settings(
    reps=2, datasets=("iris",), omegas=(0.25,), etas=("1/100",), classifiers=("1-NN", "C4.5")
)


def test_seeded_smoke_run() -> None:
    trials = run_trials(SMALL)
    assert len(trials) == 2 * 1 * 1 * 2
    assert [(t.rep, t.classifier) for t in trials] == [
        (0, "1-NN"), (0, "C4.5"), (1, "1-NN"), (1, "C4.5"),
    ]  # fmt: skip
    for t in trials:
        assert t.n_test == 4
        assert t.n_errors == 8
        for m in (*METHODS, "errant", "uce"):
            assert 0.0 <= t.accuracy(m) <= 1.0
        assert 0 <= t.errors_removed_metric <= min(t.removed_metric, t.n_errors)
        assert 0 <= t.errors_removed_nonmetric <= min(t.removed_nonmetric, t.n_errors)
        assert t.fits_metric >= 1
    # The same seed gives the same numbers; another seed others.
    assert run_trials(SMALL) == trials
    assert run_trials(dataclasses.replace(SMALL, seed=1)) != trials


def test_protocols_choose_the_naive_classifier() -> None:
    ue = run_trials(dataclasses.replace(SMALL, reps=3))
    literal = PROTOCOLS["literal"]
    uce = run_trials(dataclasses.replace(SMALL, reps=3, naive=literal.naive, noise=literal.noise))
    assert all(t.correct_naive == t.correct_errant for t in ue)
    assert all(t.correct_naive == t.correct_uce for t in uce)
    # The split does not depend on the protocol, so U+C does not either; the noise does.
    assert [t.correct_uc for t in ue] == [t.correct_uc for t in uce]
    same_noise = run_trials(dataclasses.replace(SMALL, reps=3, naive="u+c+e"))
    assert [t.correct_errant for t in same_noise] == [t.correct_errant for t in ue]
    assert Settings().protocol == "ue-std"
    assert Settings(naive="u+c+e", noise="variance").protocol == "literal"
    assert Settings(naive="u+c+e", noise="std").protocol == "naive=u+c+e, noise=std, clip=False"


def test_worker_count_does_not_change_results() -> None:
    s = Settings(reps=3, datasets=("iris", "wine"), omegas=(0.25,), classifiers=("1-NN", "SVM"))
    one = run_trials(s, workers=1)
    seen: list[tuple[int, int]] = []
    two = run_trials(s, workers=2, progress=lambda done, total, rep, ds: seen.append((done, total)))
    assert one == two
    assert seen == [(i, 6) for i in range(1, 7)]  # one call per finished (repetition, data set)
    # Nor does the selection of data sets or classifiers: streams are keyed by name.
    only_wine = run_trials(
        Settings(reps=3, datasets=("wine",), omegas=(0.25,), classifiers=("SVM",)), workers=1
    )
    assert only_wine == [t for t in one if t.dataset == "wine" and t.classifier == "SVM"]


def test_split_sizes_and_error_examples() -> None:
    assert split_sizes(150, 1.0) == (105, 30, 15)
    assert split_sizes(214, 0.5) == (75, 21, 11)
    assert split_sizes(178, 0.25) == (31, 9, 5)
    rng = np.random.default_rng(0)
    X = np.zeros((20000, 2))
    y = rng.integers(0, 3, 20000)
    low, high = np.array([0.0, 0.0]), np.array([5.0, 100.0])
    X_e, y_e = make_errors(X, y, low, high, 1 / 20, 3, rng)
    assert np.all(y_e != y)
    assert np.all((y_e >= 0) & (y_e < 3))
    assert np.bincount((y_e - y) % 3).tolist()[0] == 0  # every wrong label is possible
    assert X_e.var(axis=0).tolist() == pytest.approx([0.25, 5.0], rel=0.05)
    X_s, _ = make_errors(X, y, low, high, 1 / 20, 3, rng, noise="std")
    assert X_s.std(axis=0).tolist() == pytest.approx([0.25, 5.0], rel=0.05)
    # Clipping keeps values in their bounds and changes no draw.
    a = make_errors(X, y, low, high, 1 / 5, 3, np.random.default_rng(1), noise="std")
    b = make_errors(X, y, low, high, 1 / 5, 3, np.random.default_rng(1), "std", clip=True)
    assert np.array_equal(a[1], b[1])
    assert np.array_equal(np.clip(a[0], low, high), b[0])
    assert b[0].min() == 0.0
    with pytest.raises(HitabError, match="unknown noise"):
        make_errors(X, y, low, high, 0.1, 3, rng, noise="uniform")


def test_dissertation_tables_from_package_data() -> None:
    assert len(DISSERTATION) == 3 * 5 * 3 * 3
    for omega in OMEGAS:
        for clf in ("1-NN", "3-NN", "C4.5", "C4.5+PEP", "SVM"):
            for ds in ("iris", "glass", "wine"):
                cells = [DISSERTATION[(omega, clf, ds, eta)] for eta in ETAS]
                # U+C is printed once per noise column: the same number each time.
                assert len({c.values["uc"] for c in cells}) == 1
                assert len({c.line for c in cells}) == 1
                for c in cells:
                    assert all(0.0 < v < 1.0 for v in c.values.values())
    underlined = [(k, m) for k, c in DISSERTATION.items() for m in c.underlined]
    assert len(underlined) == 11
    assert all(m == "metric" for _, m in underlined)  # always metric over non-metric
    first = DISSERTATION[(1.0, "1-NN", "iris", "1/100")]
    assert first.values == {"uc": 0.9553, "naive": 0.7519, "metric": 0.9461, "nonmetric": 0.8490}
    assert (first.table, first.line) == ("5.1", 1290)
    assert DISSERTATION[(0.25, "SVM", "glass", "1/20")].values["naive"] == 0.4500
    assert DISSERTATION[(0.5, "C4.5", "wine", "1/20")].underlined == {"metric"}
    assert DISSERTATION[(0.25, "SVM", "wine", "1/5")].table == "5.3"


def _trial(rep: int, naive: int, metric: int, nonmetric: int) -> Trial:
    """A trial of 10 test examples with the given results (U+E and U+C+E not recorded)."""
    counts = {f.name: 0 for f in dataclasses.fields(Trial) if f.type == "int"}
    counts.update(
        rep=rep,
        n_test=10,
        n_errors=3,
        correct_uc=10,
        correct_naive=naive,
        correct_metric=metric,
        correct_nonmetric=nonmetric,
        correct_errant=-1,
        correct_uce=-1,
    )
    return Trial(**counts, dataset="iris", omega=1.0, eta="1/5", classifier="1-NN")


def test_marks_follow_welch_tests_with_bonferroni() -> None:
    # Metric well above naive, non-metric a little.
    rng = np.random.default_rng(0)
    trials = []
    for r in range(60):
        base = int(rng.integers(3, 6))
        up, little = int(rng.integers(1, 5)), int(rng.integers(0, 2))
        trials.append(_trial(r, base, base + up, base + little))
    cell = analyse(trials)[(1.0, "1-NN", "iris", "1/5")]
    assert cell.verdict[("metric", "naive")] == "better"
    assert cell.verdict[("metric", "nonmetric")] == "better"
    mk = marks(cell.verdict)
    assert mk.bold >= {"metric"}
    assert mk.underlined == {"metric"}
    assert mk.worse == set()
    # A correction for enough tests makes the same difference insignificant.
    p = cell.p[("metric", "naive")]
    assert 0.0 < p < 0.05 / 3
    weak = analyse(trials, n_tests=int(1.0 / p))[(1.0, "1-NN", "iris", "1/5")]
    assert marks(weak.verdict).bold == set()
    # The paired test sees the same direction; an unknown test is refused.
    assert (
        analyse(trials, test="paired")[(1.0, "1-NN", "iris", "1/5")].verdict[("metric", "naive")]
        == "better"
    )
    with pytest.raises(HitabError, match="unknown test"):
        analyse(trials, test="ranks")


def test_implied_verdicts_and_naive_cells() -> None:
    key = (1.0, "1-NN", "iris", "1/100")
    pub = DISSERTATION[key].values  # naive 0.7519, metric 0.9461, non-metric 0.8490
    rng = np.random.default_rng(1)
    trials = [_trial(r, 7 + int(rng.integers(0, 2)), 9, 8) for r in range(50)]
    trials = [dataclasses.replace(t, eta="1/100") for t in trials]
    cells = analyse(trials)
    implied = implied_verdicts(cells)[key]
    # With our spread (about 0.05 on naive, none elsewhere) its differences are significant.
    assert implied[("metric", "naive")] == "better"
    assert implied[("metric", "nonmetric")] == "better"
    (nc,) = naive_cells(cells)
    assert nc.theirs == pub["naive"]
    assert nc.diff == pytest.approx(cells[key].mean["naive"] - pub["naive"])
    sd = cells[key].sd["naive"]
    assert nc.z == pytest.approx(nc.diff / math.hypot(sd / math.sqrt(50), sd / math.sqrt(1000)))
    assert naive_cells(cells, "errant") == []  # not recorded by these trials


def test_report_and_csv(tmp_path: Path) -> None:
    trials = run_trials(SMALL)
    path = tmp_path / "t.csv.gz"
    write_csv(trials, path)
    assert read_csv(path) == trials
    first = path.read_bytes()
    write_csv(trials, path)
    assert path.read_bytes() == first  # reproducible bytes
    cells = analyse(trials)
    assert set(cells) == {(0.25, c, "iris", "1/100") for c in ("1-NN", "C4.5")}
    counts = family_counts(cells)
    assert set(counts) == {"K-NN", "Decision trees"}
    assert sum(counts["K-NN"][("metric", "naive")].values()) == 1
    meta = {"command": "hitab experiment unlearning --reps 2", "seconds": 1.5, "workers": 1}
    literal = Settings(**{**SMALL.__dict__, "naive": "u+c+e", "noise": "variance"})
    other = OtherRun("literal", run_trials(literal), literal)
    text = to_markdown(trials, SMALL, meta, others=[other])
    assert "under the protocol `ue-std`" in text
    assert "## Table 5.3: ω = 25%" in text
    assert "Table 5.1:" not in text
    assert "`hitab experiment unlearning --reps 2`" in text
    assert "## Other run: literal" in text
    assert "| U+E, noise deviation | this run |" in text
    assert "| U+C+E, noise variance | literal |" in text  # the other run's noise reading
    assert "(0.9318, " in text  # the dissertation's 1-NN Iris metric at eta 1/100, omega 25%
    assert "## The marks" in text
    assert "## Unlearning's gain over the naive classifier, per family" in text
    assert "## Discussion" in text
    shares = rule_shares(trials)
    assert set(shares) == {"1-NN", "C4.5"}
    assert sum(shares["1-NN"].values()) == pytest.approx(1.0)
    with pytest.raises(HitabError, match="cannot read trials"):
        read_csv(tmp_path / "missing.csv.gz")


def test_bad_settings() -> None:
    with pytest.raises(HitabError, match="reps"):
        Settings(reps=0)
    with pytest.raises(HitabError, match="seed"):
        Settings(seed=-1)
    with pytest.raises(HitabError, match="classifiers"):
        Settings(classifiers=("ID3",))
    with pytest.raises(HitabError, match="refit"):
        Settings(refit="sometimes")
    with pytest.raises(HitabError, match="naive"):
        Settings(naive="u")
    with pytest.raises(HitabError, match="workers"):
        run_trials(SMALL, workers=0)


def test_derived_pruned_tree_equals_a_pruned_fit() -> None:
    from hitab.experiments.classifier_cv import load_dataset
    from hitab.learn import C45

    X, y, columns = load_dataset("glass")
    rng = np.random.default_rng(3)
    X = X + rng.normal(0.0, 0.3, X.shape)  # noise makes deep trees that PEP prunes
    models = fit_models(["C4.5", "C4.5+PEP"], X, y, columns)
    direct = C45(pruning="pep").fit(X, y, columns)
    assert models["C4.5+PEP"].to_dict() == direct.to_dict()
    assert models["C4.5"].to_dict() == C45().fit(X, y, columns).to_dict()
    assert models["C4.5"].to_dict() != direct.to_dict()


QUICK = ["experiment", "unlearning", "--reps", "2", "--datasets", "iris", "--classifiers", "1-NN",
         "--workers", "1", "--quiet"]  # fmt: skip


def test_cli_writes_the_run_and_rewrites_its_report(tmp_path: Path) -> None:
    out = tmp_path / "results"
    result = CliRunner().invoke(app, [*QUICK, "--out", str(out)])
    assert result.exit_code == 0, result.output
    for suffix in (".md", ".csv.gz", ".json"):
        assert f"wrote {out / ('unlearning' + suffix)}" in result.output
    text = (out / "unlearning.md").read_text(encoding="utf-8")
    for n in (1, 2, 3):
        assert f"## Table 5.{n}" in text
    assert "--reps 2 --workers 1 --seed 0 --protocol ue-std --datasets iris" in text
    assert len(read_csv(out / "unlearning.csv.gz")) == 2 * 9
    assert '"seconds"' in (out / "unlearning.json").read_text(encoding="utf-8")
    # Another run compared with the first, then its report rewritten without running.
    other = [*QUICK, "--out", str(out), "--name", "other", "--protocol", "literal",
             "--refit", "each", "--compare", f"ue={out}/unlearning.csv.gz"]  # fmt: skip
    assert CliRunner().invoke(app, other).exit_code == 0
    text = (out / "other.md").read_text(encoding="utf-8")
    assert "## Other run: ue" in text
    assert "--protocol literal --refit each" in text
    (out / "other.md").unlink()
    again = CliRunner().invoke(app, [*QUICK, "--out", str(out), "--name", "other", "--report-only"])
    assert again.exit_code == 0, again.output
    text = (out / "other.md").read_text(encoding="utf-8")
    assert "`refit=each`" in text  # the run's settings, not the command line's
    assert "under the protocol `literal`" in text
    assert "rewritten from the run's files by `hitab experiment unlearning --report-only" in text


def test_cli_default_output_is_a_folder_in_the_current_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, QUICK)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "hitab-results" / "unlearning" / "unlearning.md").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--reps", "0"], "--reps must be at least 1, got 0"),
        (["--workers", "0"], "--workers must be at least 1, got 0"),
        (["--seed", "-1"], "--seed must be at least 0, got -1"),
        (["--protocol", "loose"], "--protocol got 'loose', expected one of: ue-std, literal"),
        (["--noise", "uniform"], "--noise got 'uniform'"),
        (["--datasets", "iris,mnist"], "--datasets got mnist, expected some of"),
        (["--compare", "nolabel"], "--compare takes LABEL=PATH"),
    ],
)
def test_cli_rejects_bad_options_in_one_line(
    args: list[str], message: str, tmp_path: Path, one_line_error: Callable[..., str]
) -> None:
    assert message in one_line_error("experiment", "unlearning", "--out", str(tmp_path), *args)
    assert not any(tmp_path.iterdir())  # nothing was run or written
