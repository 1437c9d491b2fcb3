"""The unlearning experiment (section 5.3): seeded smoke runs, worker independence, the report."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hitab.errors import HitabError
from hitab.experiments.unlearning import (
    DISSERTATION,
    ETAS,
    METHODS,
    OMEGAS,
    OtherRun,
    Settings,
    analyse,
    family_counts,
    main,
    make_errors,
    paired_p,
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
        for m in METHODS:
            assert 0.0 <= t.accuracy(m) <= 1.0
        assert 0 <= t.errors_removed_metric <= min(t.removed_metric, t.n_errors)
        assert 0 <= t.errors_removed_nonmetric <= min(t.removed_nonmetric, t.n_errors)
        assert t.fits_metric >= 1
    # U+C does not depend on the noise; the same seed gives the same numbers.
    assert run_trials(SMALL) == trials
    assert run_trials(Settings(**{**SMALL.__dict__, "seed": 1})) != trials


def test_worker_count_does_not_change_results() -> None:
    s = Settings(reps=3, datasets=("iris", "wine"), omegas=(0.25,), classifiers=("1-NN", "SVM"))
    one = run_trials(s, workers=1)
    two = run_trials(s, workers=2)
    assert one == two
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
    with pytest.raises(HitabError, match="unknown noise"):
        make_errors(X, y, low, high, 0.1, 3, rng, noise="uniform")


def test_paired_p_edge_cases() -> None:
    a = np.array([0.5, 0.6, 0.7, 0.8])
    assert paired_p(a, a) == 1.0
    assert paired_p(a + 0.1, a) == 0.0
    assert 0.0 < paired_p(a + np.array([0.1, -0.05, 0.02, 0.0]), a) < 1.0


def test_dissertation_transcription() -> None:
    assert len(DISSERTATION) == 3 * 5 * 3 * 3
    for omega in OMEGAS:
        for clf in ("1-NN", "3-NN", "C4.5", "C4.5+PEP", "SVM"):
            for ds in ("iris", "glass", "wine"):
                cells = [DISSERTATION[(omega, clf, ds, eta)] for eta in ETAS]
                # U+C is printed once per noise column: the same number each time.
                assert len({c.values["uc"] for c in cells}) == 1
                for c in cells:
                    assert all(0.0 < v < 1.0 for v in c.values.values())
    underlined = [(k, m) for k, c in DISSERTATION.items() for m in c.underlined]
    assert len(underlined) == 11
    assert all(m == "metric" for _, m in underlined)  # always metric over non-metric
    assert DISSERTATION[(1.0, "1-NN", "iris", "1/100")].values == {
        "uc": 0.9553, "naive": 0.7519, "metric": 0.9461, "nonmetric": 0.8490,
    }  # fmt: skip
    assert DISSERTATION[(0.25, "SVM", "glass", "1/20")].values["naive"] == 0.4500
    assert DISSERTATION[(0.5, "C4.5", "wine", "1/20")].underlined == {"metric"}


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
    text = to_markdown(trials, SMALL, meta, others=[OtherRun("refit=each", trials)])
    assert "## Table 5.3: ω = 25%" in text
    assert "Table 5.1" not in text
    assert "`hitab experiment unlearning --reps 2`" in text
    assert "## Other run: refit=each" in text
    assert "the same test accuracy in 100.0% of trials" in text
    assert "(0.9318)" in text  # the dissertation's 1-NN Iris metric at eta 1/100, omega 25%
    assert "## Discussion" in text
    shares = rule_shares(trials)
    assert set(shares) == {"1-NN", "C4.5"}
    assert sum(shares["1-NN"].values()) == pytest.approx(1.0)
    with pytest.raises(HitabError, match="cannot read trials"):
        read_csv(tmp_path / "missing.csv.gz")


def test_main_writes_report(tmp_path: Path) -> None:
    args = ["--reps", "2", "--datasets", "iris", "--classifiers", "1-NN", "--quiet",
            "--workers", "1", "--out", str(tmp_path)]  # fmt: skip
    main(args)
    text = (tmp_path / "unlearning.md").read_text(encoding="utf-8")
    for n in (1, 2, 3):
        assert f"## Table 5.{n}" in text
    assert "--reps 2 --workers 1 --seed 0" in text
    assert len(read_csv(tmp_path / "unlearning.csv.gz")) == 2 * 9
    assert '"seconds"' in (tmp_path / "unlearning.json").read_text(encoding="utf-8")
    # A second run compared with the first, then its report rewritten without running.
    main(
        [
            *args,
            "--name",
            "other",
            "--refit",
            "each",
            "--compare",
            f"lazy={tmp_path}/unlearning.csv.gz",
        ]
    )
    other = (tmp_path / "other.md").read_text(encoding="utf-8")
    assert "## Other run: lazy" in other
    assert "--refit each" in other
    (tmp_path / "other.md").unlink()
    main([*args, "--name", "other", "--report-only"])
    again = (tmp_path / "other.md").read_text(encoding="utf-8")
    assert "--refit each" in again
    assert "`refit=each`" in again  # the run's settings, not the command line's
    with pytest.raises(HitabError, match="LABEL=PATH"):
        main([*args, "--compare", "nolabel"])


def test_bad_settings() -> None:
    with pytest.raises(HitabError, match="reps"):
        Settings(reps=0)
    with pytest.raises(HitabError, match="classifiers"):
        Settings(classifiers=("ID3",))
    with pytest.raises(HitabError, match="refit"):
        Settings(refit="sometimes")
    with pytest.raises(HitabError, match="workers"):
        run_trials(SMALL, workers=0)


def test_derived_pruned_tree_equals_a_pruned_fit() -> None:
    from hitab.experiments.classifier_cv import load_dataset
    from hitab.experiments.unlearning import fit_models
    from hitab.learn import C45

    X, y, columns = load_dataset("glass")
    rng = np.random.default_rng(3)
    X = X + rng.normal(0.0, 0.3, X.shape)  # noise makes deep trees that PEP prunes
    models = fit_models(["C4.5", "C4.5+PEP"], X, y, columns)
    direct = C45(pruning="pep").fit(X, y, columns)
    assert models["C4.5+PEP"].to_dict() == direct.to_dict()
    assert models["C4.5"].to_dict() == C45().fit(X, y, columns).to_dict()
    assert models["C4.5"].to_dict() != direct.to_dict()


def test_cli_dispatches_to_the_experiment(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from hitab.cli import app

    args = ["experiment", "unlearning", "--reps", "1", "--datasets", "wine", "--classifiers",
            "3-NN", "--workers", "1", "--quiet", "--out", str(tmp_path)]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "--reps 1 --workers 1" in (tmp_path / "unlearning.md").read_text(encoding="utf-8")
    usage = CliRunner().invoke(app, ["experiment", "unlearning", "--help"])
    assert "--reps" in usage.output
