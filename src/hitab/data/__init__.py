"""Small data sets shipped with hitab (see ``README.md`` in this package for provenance)."""

from __future__ import annotations

import csv
import io
from importlib import resources

import numpy as np
from numpy.typing import NDArray

from hitab.errors import FormatError

GLASS_CLASSES = ("WinF", "WinNF", "Veh", "Con", "Tabl", "Head")
"""Glass types in the order of first appearance in ``glass.csv``; ``y`` indexes this tuple."""


def load_glass() -> tuple[NDArray[np.float64], NDArray[np.intp], list[str], list[str]]:
    """The forensic glass data set (214 fragments, 9 measurements, 6 glass types).

    Returns:
        ``(X, y, feature_names, class_names)``: X of shape (214, 9), y of shape (214,) holding
        indices into ``class_names``, the 9 measurement names and the 6 type names.
    """
    text = resources.files("hitab.data").joinpath("glass.csv").read_text(encoding="utf-8")
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    feature_names = header[1:-1]
    index = {name: i for i, name in enumerate(GLASS_CLASSES)}
    try:
        X = np.array([[float(v) for v in row[1:-1]] for row in body], dtype=np.float64)
        y = np.array([index[row[-1]] for row in body], dtype=np.intp)
    except (KeyError, ValueError) as e:
        raise FormatError(f"glass.csv is malformed: {e}") from None
    if X.shape != (214, 9):
        raise FormatError(f"glass.csv holds {X.shape} measurements, expected (214, 9)")
    return X, y, feature_names, list(GLASS_CLASSES)
