"""Run stores: an experiment's finished runs kept on disk as they arrive, so it can resume.

A long experiment (exp1 at 100 runs is two hours on two cores) must not lose its finished runs
when the process dies. A :class:`RunStore` is a JSON Lines file, one finished run per line::

    {"key": "<sha256>", "result": {...}}

appended and flushed to disk as each run's result comes back (the parent process writes it;
workers and Dask never touch the file). Readable, diffable, and a crash loses at most the line
being written: a torn last line is ignored when the file is read, and the next append starts on
a fresh line. Written by hand: it is a few lines over :mod:`json`, and no library keeps
"append-only JSON Lines keyed by a digest" more simply.

A run's key is the SHA-256 digest of everything its result depends on: the fields the caller
gives (setup, treatment, seed, steps, sampling, a digest of the trained behaviors...) and the
code, as a digest of every source file of the ``hitab`` package. Changing any code therefore
makes earlier runs stale: they stay in the file but are never reused. That is deliberately
conservative; a resumed experiment is always what a fresh one would compute.

A file can still be damaged or edited by hand, so a stored run is used only once it checks
(:meth:`RunStore.load`, :func:`typed`): every field of the declared type, every number finite,
and the content matching the run its key names. What fails is counted in
:attr:`RunStore.refused` and run again; it never reaches a report.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import types
import typing
from collections.abc import Callable, Mapping
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import hitab
from hitab.errors import HitabError

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

T = TypeVar("T")
D = TypeVar("D", bound="DataclassInstance")


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 of the ``hitab`` package's Python sources (relative paths and contents)."""
    root = Path(hitab.__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def run_key(fields: Mapping[str, Any], code: str | None = None) -> str:
    """The key of a run: a digest of ``fields`` (JSON-able) and of the code (this process's,
    or the :func:`code_digest` ``code`` of another version, to find the runs it stored)."""
    text = json.dumps({"code": code or code_digest(), "fields": fields}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def digest(value: Any) -> str:
    """SHA-256 of a JSON-able value (e.g. trained behaviors), for use in key fields."""
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()


class RunStore:
    """The finished runs in one JSON Lines file (see the module docstring).

    Args:
        path: the file; created (with its folder) at the first :meth:`put`.

    Attributes:
        skipped: lines of the file that could not be read (a torn last line after a crash).
        refused: stored runs that were read but failed their checks (:meth:`load`).
        refusals: why, one line per refused run.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.skipped = 0
        self.refused = 0
        self.refusals: list[str] = []
        self._results: dict[str, dict[str, Any]] = {}
        if path.exists():
            if not path.is_file():
                raise HitabError(f"run store {path} is not a file")
            for line in path.read_bytes().splitlines():
                if not line.strip():
                    continue
                try:
                    entry = json.loads(line)
                except ValueError:  # torn or not JSON (UnicodeDecodeError is a ValueError)
                    self.skipped += 1
                    continue
                key, result = (
                    (entry.get("key"), entry.get("result"))
                    if isinstance(entry, dict)
                    else (None, None)
                )
                if isinstance(key, str) and isinstance(result, dict):
                    self._results[key] = result
                else:
                    self.skipped += 1

    def __len__(self) -> int:
        return len(self._results)

    def __contains__(self, key: object) -> bool:
        return key in self._results

    def get(self, key: str) -> dict[str, Any] | None:
        """The stored result of the run ``key``, or None."""
        return self._results.get(key)

    def load(self, key: str, check: Callable[[Mapping[str, Any]], T]) -> T | None:
        """The stored run ``key`` as ``check`` builds it, or None: none is stored, or ``check``
        refused it (raised :class:`HitabError`; counted in :attr:`refused`, to be run again)."""
        stored = self._results.get(key)
        if stored is None:
            return None
        try:
            return check(stored)
        except HitabError as e:
            self.refused += 1
            self.refusals.append(f"run {key[:12]}: {e}")
            return None

    def touch(self) -> None:
        """Create the file (and its folder) if missing: a path that cannot be written fails now,
        before hours of runs, not at the first result."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("ab"):
            pass

    def put(self, key: str, result: Mapping[str, Any]) -> None:
        """Append one finished run and flush it to disk."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        line = json.dumps({"key": key, "result": dict(result)}, sort_keys=True, allow_nan=False)
        with self.path.open("a+b") as fh:
            fh.seek(0, os.SEEK_END)
            if fh.tell():  # after a torn last line, start on a fresh one
                fh.seek(-1, os.SEEK_END)
                if fh.read(1) != b"\n":
                    fh.write(b"\n")
            fh.write(line.encode("utf-8") + b"\n")
            fh.flush()
            os.fsync(fh.fileno())
        self._results[key] = dict(result)


def typed(cls: type[D], record: Mapping[str, Any], expect: Mapping[str, Any] | None = None) -> D:
    """``cls(**record)`` for a dataclass ``cls``, once ``record`` checks: exactly its fields,
    each of its declared type (``int``, ``float``, ``str``, ``bool``, ``list[X]``,
    ``dict[K, V]``, ``X | None``), every float finite, and the fields named in ``expect``
    equal to those values (a run stored under another run's key has other ones).

    Raises:
        HitabError: the first problem, naming the field.
    """
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    extra = sorted(set(record) - set(names))
    missing = [n for n in names if n not in record]
    if extra or missing:
        raise HitabError(f"fields {missing or extra} are {'missing' if missing else 'unknown'}")
    for name in names:
        _check(record[name], hints[name], name)
    for name, value in (expect or {}).items():
        if record[name] != value:
            got, want = repr(record[name])[:60], repr(value)[:60]
            raise HitabError(f"{name} is {got}, expected {want} (another run's result?)")
    return cls(**record)


def _check(value: Any, hint: Any, where: str) -> None:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (types.UnionType, typing.Union):
        if not any(_fits(value, a) for a in args):
            raise HitabError(f"{where} is {_kind(value)}, expected {hint}")
    elif origin is list:
        if not isinstance(value, list):
            raise HitabError(f"{where} is {_kind(value)}, expected a list")
        for i, v in enumerate(value):
            _check(v, args[0], f"{where}[{i}]")
    elif origin is dict:
        if not isinstance(value, dict):
            raise HitabError(f"{where} is {_kind(value)}, expected an object")
        for k, v in value.items():
            _check(k, args[0], f"{where} key")
            _check(v, args[1], f"{where}[{k!r}]")
    elif hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise HitabError(f"{where} is {_kind(value)}, expected a number")
        if not math.isfinite(value):
            raise HitabError(f"{where} is {value}, expected a finite number")
    elif hint in (int, str, bool):
        if not isinstance(value, hint) or (hint is int and isinstance(value, bool)):
            raise HitabError(f"{where} is {_kind(value)}, expected {hint.__name__}")
    elif hint is not Any:
        raise TypeError(f"typed() cannot check {hint!r} (field {where})")


def _fits(value: Any, hint: Any) -> bool:
    try:
        _check(value, hint, "")
    except HitabError:
        return False
    return True


def _kind(value: Any) -> str:
    return "null" if value is None else f"{type(value).__name__} {str(value)[:40]}"


__all__ = ["RunStore", "code_digest", "digest", "run_key", "typed"]
