"""Numba, loaded only when compiled code is asked for: the decorator compiled parts are declared
with, and the cache.

Compiled forms of features, behaviors, rules and statistics are plain Python functions written
in the subset Numba compiles, decorated with :func:`kernel`. Importing hitab does not import
Numba (it costs about a second, more on a cold disk, and a user who reads an automaton or runs
the numpy backend never needs it). Until Numba is loaded, ``kernel`` records the function and
returns it unchanged. The first call of :func:`unavailable` or :func:`ready` (made by the
compiled backend, :func:`hitab.runtime.backend.resolve_backend` choosing the default backend,
and the checks that compare compiled with numpy forms) imports Numba and *loads* every kernel
declared so far: each becomes ``numba.njit(cache=True)`` of itself, and every module of the
process that holds the plain function under a name (its own module, and any that imported it
with ``from ... import``) holds the compiled one from then on, so compiled code calling another
kernel by its global name finds a compiled function. Kernels declared after that are compiled
when declared. Without Numba (not installed, or a broken installation), nothing is compiled
and :func:`unavailable` says why; the numpy backend runs everything.

Code that keeps a kernel in a data structure (a rule in a ``Script``, a form in a spec) holds
the plain function; :func:`compiled` gives its compiled form, and the kernel modules of
:mod:`hitab.runtime.codegen` import forms by module and name, which gives the compiled one.

A plain function that numpy code calls and compiled code must call too (one rule written once,
such as C4.5's arc test, :func:`hitab.learn._tree.in_arc`) is declared with :func:`shared`
instead: it is never rebound, so Python keeps calling the plain function (on arrays, say), and
once Numba is loaded compiled code calling it compiles it into itself
(``numba.extending.register_jitable``). :func:`kernel` would not do: its rebinding would make
the numpy code call the compiled function.

Where compiled code is kept: ``$HITAB_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/hitab`` (by
default ``~/.cache/hitab``): the generated kernel modules (:mod:`hitab.runtime.codegen`) and,
when ``HITAB_CACHE_DIR`` is set, Numba's own cache too (``NUMBA_CACHE_DIR``, unless that is set
already). Otherwise Numba keeps the compiled parts of hitab's modules beside them, in
``__pycache__``, or in its user-wide cache when the installation is read-only.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable, Iterable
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

_lock = threading.RLock()
_loaded = False
_reason: str | None = None
_njit: Callable[..., Any] | None = None
_declared: list[Callable[..., Any]] = []
"""Kernels declared before Numba was loaded, in declaration order."""
_compiled: dict[int, Any] = {}
"""By ``id`` of a declared plain function: its compiled form (ids stay valid: ``_declared``
keeps every function alive)."""
Replacements = Iterable[tuple[Any, Any]]
"""What a load hook returns: pairs (the value before Numba was loaded, the one from then on)."""
_hooks: list[Callable[[], Replacements]] = []
_shared: list[Callable[..., Any]] = []
"""Functions declared with :func:`shared`, in declaration order."""


def _rebind(pairs: Replacements) -> None:
    """Make every module-level name of the process that holds an old value hold its new one,
    wherever it was imported to, so that compiled code resolving a global finds the new one."""
    table = {id(old): (old, new) for old, new in pairs if callable(old)}
    for module in list(sys.modules.values()):
        names = getattr(module, "__dict__", None)
        if not isinstance(names, dict):
            continue
        for name, value in list(names.items()):
            hit = table.get(id(value))
            if hit is not None and hit[0] is value:
                names[name] = hit[1]


def _load() -> None:
    """Import Numba once, then compile-wrap every declared kernel and run the load hooks."""
    global _loaded, _reason, _njit
    with _lock:
        if _loaded:
            return
        try:
            from numba import njit
        except Exception as e:  # an import error, or a broken installation (llvmlite, numpy)
            _reason = f"numba cannot be imported ({type(e).__name__}: {e})"
            _loaded = True
            return
        _njit = njit
        pairs: list[tuple[Any, Any]] = []
        for fn in _declared:
            _compiled[id(fn)] = njit(cache=True)(fn)
            pairs.append((fn, _compiled[id(fn)]))
        for hook in _hooks:
            pairs += hook()
        for fn in _shared:
            _register_jitable(fn)
        _rebind(pairs)
        _loaded = True


def unavailable() -> str | None:
    """Why compiled code cannot run in this process, or None when it can.

    The first call imports Numba (see the module docstring).
    """
    if not _loaded:
        _load()
    return _reason


def ready() -> bool:
    """Whether Numba is loaded and works, without loading it (use :func:`unavailable` to load)."""
    return _loaded and _reason is None


def kernel(fn: F) -> F:
    """Declare ``fn`` a compiled form: compiled with Numba (nopython mode, cached on disk) once
    Numba is loaded, run as plain Python until then or without Numba.

    Decorate the compiled form of a feature, behavior, target, rule or statistic with this,
    never with ``numba.njit`` directly: hitab must import without Numba, and every compiled
    part is cached the same way.
    """
    with _lock:
        if _loaded:
            if _njit is None:
                return fn
            out: F = _njit(cache=True)(fn)
            _compiled[id(fn)] = out
            _declared.append(fn)
            return out
        _declared.append(fn)
        return fn


def _register_jitable(fn: Callable[..., Any]) -> None:
    from numba.extending import register_jitable

    register_jitable(fn)


def shared(fn: F) -> F:
    """Let compiled code call the plain function ``fn``, which Python keeps calling as it is
    (see the module docstring); ``fn`` is returned unchanged.

    ``fn`` must be written in the subset Numba compiles for the arguments compiled code gives
    it. It is compiled into each kernel that calls it, so a generated kernel module's name
    covers its source file (:func:`shared_functions`, :mod:`hitab.runtime.codegen`). Numba's
    own cache of a kernel is keyed on that kernel's file only, and holds the code of what it
    calls from other files: after editing ``fn`` (or any kernel called from another file), clear
    the caches of the kernels that call it (their ``__pycache__`` ``*.nbi``/``*.nbc`` files, or
    use a new ``HITAB_CACHE_DIR``).
    """
    with _lock:
        if any(f is fn for f in _shared):
            return fn
        _shared.append(fn)
        if _loaded and _reason is None:
            _register_jitable(fn)
    return fn


def shared_functions() -> tuple[Callable[..., Any], ...]:
    """The functions declared with :func:`shared` so far."""
    return tuple(_shared)


def compiled(fn: F) -> F:
    """The compiled form of the kernel ``fn`` (Numba is loaded if it was not); ``fn`` itself
    when Numba cannot run here, or when ``fn`` is compiled already."""
    if unavailable() is not None:
        return fn
    out: F = _compiled.get(id(fn), fn)
    return out


def on_load(hook: Callable[[], Replacements]) -> None:
    """Run ``hook`` when Numba is loaded (at once if it is loaded already and works): for code
    that needs Numba's own API at module level, such as intrinsics. The hook returns the
    module-level values it replaces, as pairs (old, new), and every module holding an old value
    under a name holds the new one from then on (as for kernels)."""
    with _lock:
        if _loaded:
            if _reason is None:
                _rebind(list(hook()))
        else:
            _hooks.append(hook)


def __getattr__(name: str) -> Any:
    # ``UNAVAILABLE`` was a constant computed at import; it is kept as a lazy attribute.
    if name == "UNAVAILABLE":
        return unavailable()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "cache_dir",
    "compiled",
    "kernel",
    "on_load",
    "ready",
    "shared",
    "shared_functions",
    "unavailable",
]
