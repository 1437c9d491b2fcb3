"""Numba, when it can be used here: the decorator compiled parts are declared with, and the cache.

Compiled forms of features, behaviors, rules and statistics are plain Python functions written
in the subset Numba compiles, decorated with :func:`kernel`. With Numba importable, ``kernel``
compiles them (``numba.njit(cache=True)``: machine code is kept on disk and reused by later
processes); without it, ``kernel`` returns the function unchanged, nothing is compiled, and the
numpy backend runs everything (:data:`UNAVAILABLE` says why the compiled one cannot).

Where compiled code is kept: ``$HITAB_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/hitab`` (by
default ``~/.cache/hitab``): the generated kernel modules (:mod:`hitab.runtime.codegen`) and,
when ``HITAB_CACHE_DIR`` is set, Numba's own cache too (``NUMBA_CACHE_DIR``, unless that is set
already). Otherwise Numba keeps the compiled parts of hitab's modules beside them, in
``__pycache__``, or in its user-wide cache when the installation is read-only.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])


def cache_dir() -> Path:
    """Where hitab keeps compiled code (see the module docstring)."""
    given = os.environ.get("HITAB_CACHE_DIR")
    if given:
        return Path(given)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "hitab"


if os.environ.get("HITAB_CACHE_DIR") and not os.environ.get("NUMBA_CACHE_DIR"):
    # Numba reads its cache directory when it is first imported: set it before that.
    os.environ["NUMBA_CACHE_DIR"] = str(cache_dir() / "numba")

UNAVAILABLE: str | None = None
"""Why the compiled backend cannot run in this process, or None when it can."""
_njit: Callable[..., Any] | None
try:
    from numba import njit as _njit
except Exception as e:  # an import error, or a broken installation (llvmlite, numpy mismatch)
    _njit = None
    UNAVAILABLE = f"numba cannot be imported ({type(e).__name__}: {e})"


def kernel(fn: F) -> F:
    """Compile ``fn`` with Numba (nopython mode, cached on disk), or return it as it is.

    Decorate the compiled form of a feature, behavior, target, rule or statistic with this,
    never with ``numba.njit`` directly: hitab must import without Numba, and every compiled
    part is cached the same way.
    """
    if _njit is None:
        return fn
    compiled: F = _njit(cache=True)(fn)
    return compiled


__all__ = ["UNAVAILABLE", "cache_dir", "kernel"]
