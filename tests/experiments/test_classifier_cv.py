"""Smoke test of the classifier cross-validation experiment (and the shipped Glass data)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hitab.data import load_glass
from hitab.errors import HitabError
from hitab.experiments.classifier_cv import CLASSIFIERS, cross_validate, main, to_markdown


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


def test_unknown_names_raise() -> None:
    with pytest.raises(HitabError, match="unknown data set"):
        cross_validate(folds=3, datasets=("mnist",))
    with pytest.raises(HitabError, match="unknown classifiers"):
        cross_validate(folds=3, datasets=("iris",), classifiers=["ID3"])


def test_main_prints_markdown(capsys: pytest.CaptureFixture[str]) -> None:
    main(["--folds", "3", "--datasets", "glass", "--seed", "1"])
    out = capsys.readouterr().out
    assert out.startswith("Mean accuracy over 3-fold")
    assert "| glass (n=214, d=9, 6 classes) |" in out
