"""Sizes a reader can hold in mind: no module of ``src/hitab`` over 700 lines, and no class of
the training package or the trainer (``src/hitab/training``, ``src/hitab/app``) over 30
methods (every ``def`` in the class's body: dunders, properties, static and class methods
included)."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "hitab"

MAX_MODULE_LINES = 700
MAX_METHODS = 30
CAPPED = ("training", "app")
"""The packages whose classes are capped at :data:`MAX_METHODS`."""


def method_counts(source: str) -> dict[str, int]:
    """Each class of ``source`` (nested ones too) and the ``def`` statements in its body."""
    return {
        node.name: sum(isinstance(b, ast.FunctionDef | ast.AsyncFunctionDef) for b in node.body)
        for node in ast.walk(ast.parse(source))
        if isinstance(node, ast.ClassDef)
    }


def _modules(root: Path) -> list[Path]:
    return sorted(root.rglob("*.py"))


def _classes() -> dict[tuple[str, str], int]:
    out = {}
    for package in CAPPED:
        for path in _modules(SRC / package):
            where = path.relative_to(SRC).as_posix()
            for name, n in method_counts(path.read_text()).items():
                out[(where, name)] = n
    return out


def test_the_count_sees_every_kind_of_method() -> None:
    source = "\n".join(
        [
            "class Big:",
            *[f"    def m{i}(self): ...\n" for i in range(MAX_METHODS - 3)],
            "    @property\n    def p(self): ...\n",
            "    @staticmethod\n    def s(): ...\n",
            "    async def a(self): ...\n",
            "    def __init__(self): ...\n",
            "    class Inner:\n        def one(self): ...\n",
        ]
    )
    assert method_counts(source) == {"Big": MAX_METHODS + 1, "Inner": 1}


def test_no_module_over_700_lines() -> None:
    modules = _modules(SRC)
    assert len(modules) > 100  # the walk found the package
    long = {
        p.relative_to(SRC).as_posix(): n
        for p in modules
        if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES
    }
    assert not long, f"modules over {MAX_MODULE_LINES} lines: {long}"


def test_no_class_of_training_or_app_over_30_methods() -> None:
    classes = _classes()
    assert ("app/trainer.py", "Trainer") in classes  # the walk found the classes
    assert ("training/session.py", "TrainingSession") in classes
    big = {f"{where}:{name}": n for (where, name), n in classes.items() if n > MAX_METHODS}
    assert not big, f"classes over {MAX_METHODS} methods: {big}"
