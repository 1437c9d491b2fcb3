"""``hitab experiment prior``: the registry, one runner call per report, progress on stderr,
and one-line errors."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import pytest
from typer.testing import CliRunner

import hitab.experiments.prior as prior
from hitab.cli import app
from hitab.errors import HitabError
from hitab.experiments.prior import TABLES, Options, run_tables


def test_every_table_and_figure_is_registered() -> None:
    assert {"3.1", "3.2", "3.3", "favors", "3.4", "3.9"} <= set(TABLES)
    assert TABLES["3.1"] is TABLES["3.2"] is TABLES["3.3"]
    assert TABLES["favors"] is not TABLES["3.1"]
    assert TABLES["3.4"] is not TABLES["3.1"]


@pytest.fixture
def calls(monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, list[str]]]:
    got: list[tuple[str, list[str]]] = []

    def fake(name: str) -> Callable[[Sequence[str], Options], list[Path]]:
        def runner(ids: Sequence[str], options: Options) -> list[Path]:
            got.append((name, list(ids)))
            options.progress(f"{name} phase")
            return [options.out / f"{name}.md"]

        return runner

    cto, fav = fake("cto"), fake("favors")
    monkeypatch.setattr(prior, "TABLES", {"3.1": cto, "3.2": cto, "3.3": cto, "favors": fav})
    return got


def test_each_runner_is_called_once_with_its_ids(
    calls: list[tuple[str, list[str]]], tmp_path: Path
) -> None:
    written = run_tables(["favors", "3.3", "3.1"], Options(out=tmp_path))
    assert calls == [("cto", ["3.1", "3.3"]), ("favors", ["favors"])]
    assert [p.name for p in written] == ["cto.md", "favors.md"]
    with pytest.raises(HitabError, match="unknown table"):
        run_tables(["3.8"], Options(out=tmp_path))


def test_the_command_prints_one_line_per_phase(
    calls: list[tuple[str, list[str]]], tmp_path: Path
) -> None:
    r = CliRunner().invoke(
        app, ["experiment", "prior", "--all", "--runs", "3", "--out", str(tmp_path)]
    )
    assert r.exit_code == 0, r.output
    assert calls == [("cto", ["3.1", "3.2", "3.3"]), ("favors", ["favors"])]
    assert "cto phase" in r.output
    assert "favors phase" in r.output


@pytest.mark.parametrize(
    ("args", "words"),
    [
        ([], "name a table"),
        (["--table", "3.8"], "unknown table"),
        (["--table", "3.1", "--all"], "not both"),
    ],
)
def test_bad_requests_are_one_line_errors(
    one_line_error: Callable[..., str], args: list[str], words: str
) -> None:
    assert words in one_line_error("experiment", "prior", *args)
