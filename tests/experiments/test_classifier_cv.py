"""Smoke test of the classifier cross-validation experiment (and the shipped Glass data)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from hitab.cli import app
from hitab.data import load_glass
from hitab.errors import HitabError
from hitab.experiments.classifier_cv import CLASSIFIERS, cross_validate, to_markdown


def test_load_glass() -> None:
    X, y, features, classes = load_glass()
    assert X.shape == (214, 9)
    assert features == ["RI", "Na", "Mg", "Al", "Si", "K", "Ca", "Ba", "Fe"]
    assert classes == ["WinF", "WinNF", "Veh", "Con", "Tabl", "Head"]
    assert np.bincount(y).tolist() == [70, 76, 17, 13, 9, 29]
    assert np.all(np.isfinite(X))


def test_iris_smoke_run() -> None:
    results = cross_validate(seed=0, folds=3, datasets=("iris",))
    json.dumps(results)
    iris = results["datasets"]["iris"]
    assert set(iris["results"]) == set(CLASSIFIERS)
    for name, r in iris["results"].items():
        assert len(r["fold_accuracy"]) == 3
        assert r["mean"] > 0.8, name
        low, high = r["ci95"]
        assert 0.0 <= low <= r["mean"] <= high <= 1.0
    assert [(t["a"], t["b"]) for t in iris["paired_t"]] == [("C4.5", "CART"), ("C4.5+PEP", "CART")]
    # The same seed gives the same folds, hence the same numbers.
    again = cross_validate(seed=0, folds=3, datasets=("iris",), classifiers=["C4.5", "CART"])
    for name in ("C4.5", "CART"):
        assert again["datasets"]["iris"]["results"][name] == iris["results"][name]
    text = to_markdown(results)
    assert "| iris (n=150, d=4, 3 classes) |" in text
    assert "C4.5 vs CART" in text


def test_unknown_names_and_bad_folds_raise() -> None:
    with pytest.raises(HitabError, match="unknown data set"):
        cross_validate(folds=3, datasets=("mnist",))
    with pytest.raises(HitabError, match="unknown classifiers"):
        cross_validate(folds=3, datasets=("iris",), classifiers=["ID3"])
    with pytest.raises(HitabError, match="folds must be an integer >= 2, got 1"):
        cross_validate(folds=1, datasets=("iris",))
    with pytest.raises(HitabError, match="cannot make 500 folds of iris"):
        cross_validate(folds=500, datasets=("iris",))


def test_cli_writes_the_report(tmp_path: Path) -> None:
    args = ["experiment", "classifier-cv", "--folds", "3", "--datasets", "glass", "--seed", "1"]
    result = CliRunner().invoke(app, [*args, "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert f"wrote {tmp_path / 'classifier-cv.md'}" in result.output
    text = (tmp_path / "classifier-cv.md").read_text(encoding="utf-8")
    assert text.startswith(
        "Command: `hitab experiment classifier-cv --seed 1 --folds 3 --datasets glass --out "
    )
    assert "Mean accuracy over 3-fold" in text
    assert "| glass (n=214, d=9, 6 classes) |" in text
    data = json.loads((tmp_path / "classifier-cv.json").read_text(encoding="utf-8"))
    assert data["folds"] == 3
    assert len(data["datasets"]["glass"]["results"]["C4.5"]["fold_accuracy"]) == 3


def test_cli_default_output_is_a_folder_in_the_current_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["experiment", "classifier-cv", "--folds", "2"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "hitab-results" / "classifier-cv" / "classifier-cv.md").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--folds", "1"], "--folds must be at least 2, got 1"),
        (["--seed", "-2"], "--seed must be at least 0, got -2"),
        (["--datasets", "mnist"], "--datasets got mnist, expected some of: iris, wine, glass"),
        (["--folds", "500", "--datasets", "iris"], "cannot make 500 folds of iris"),
    ],
)
def test_cli_rejects_bad_options_in_one_line(
    args: list[str], message: str, tmp_path: Path, one_line_error: Callable[..., str]
) -> None:
    assert message in one_line_error("experiment", "classifier-cv", "--out", str(tmp_path), *args)
