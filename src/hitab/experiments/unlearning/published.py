"""The dissertation's Tables 5.1-5.3, read from ``published.json`` (shipped beside this module).

The file holds the numbers as printed, each row with its line in the dissertation's text (the
provenance), and the underlined numbers; the bold marks did not survive in that text.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from typing import Any

from hitab.errors import FormatError
from hitab.experiments.unlearning.design import CLASSIFIERS, DATASETS, ETAS, METHODS, CellKey


@dataclass(frozen=True)
class PublishedCell:
    """One cell of the dissertation's tables.

    Attributes:
        values: accuracy per method key of :data:`~.design.METHODS`.
        underlined: the methods whose number is underlined.
        table: ``"5.1"``, ``"5.2"`` or ``"5.3"``.
        line: the line of the cell's row in the dissertation's text.
    """

    values: dict[str, float]
    underlined: frozenset[str]
    table: str
    line: int


def _parse(doc: Any) -> dict[CellKey, PublishedCell]:
    cells: dict[CellKey, PublishedCell] = {}
    try:
        for table in doc["tables"]:
            omega = float(table["omega"])
            for row in table["rows"]:
                clf, ds = row["classifier"], row["dataset"]
                if clf not in CLASSIFIERS or ds not in DATASETS:
                    raise ValueError(f"unknown classifier or data set in row {row}")
                for eta in ETAS:
                    values = {m: float(row["cells"][eta][m]) for m in METHODS}
                    under = frozenset(row.get("underlined", {}).get(eta, ()))
                    cells[(omega, clf, ds, eta)] = PublishedCell(
                        values, under, str(table["table"]), int(row["line"])
                    )
    except (KeyError, TypeError, ValueError) as e:
        raise FormatError(f"published.json is malformed: {e}") from None
    return cells


def load_published() -> dict[CellKey, PublishedCell]:
    """The dissertation's cells by ``(omega, classifier, dataset, eta)``."""
    text = (
        resources.files("hitab.experiments.unlearning")
        .joinpath("published.json")
        .read_text(encoding="utf-8")
    )
    return _parse(json.loads(text))


DISSERTATION: dict[CellKey, PublishedCell] = load_published()
"""The dissertation's Tables 5.1-5.3 by ``(omega, classifier, dataset, eta)``."""
