"""Numba for chapter 3's kernels, imported only when a kernel is first run.

A kernel is a plain Python function over arrays, written in the subset Numba compiles (loops,
scalars, preallocated arrays). :func:`compiled` gives its compiled form, cached on disk by Numba,
or the function itself where Numba cannot be imported (the same arithmetic, only slower); tests
run both on small cases and compare them.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])


@functools.cache
def _njit() -> Callable[..., Any] | None:
    try:
        import numba
    except Exception:  # not installed, or a broken installation (llvmlite, numpy mismatch)
        return None
    njit: Callable[..., Any] = numba.njit(cache=True, nogil=True)
    return njit


@functools.cache
def _compile(fn: Callable[..., Any]) -> Callable[..., Any]:
    njit = _njit()
    return fn if njit is None else njit(fn)


def compiled(fn: F) -> F:
    """``fn`` compiled by Numba (once per process; machine code reused from Numba's cache)."""
    return cast(F, _compile(fn))


__all__ = ["compiled"]
