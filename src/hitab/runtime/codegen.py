"""Kernel modules: the compiled step specialised to one set of compiled forms, kept on disk.

The step (:mod:`hitab.runtime.step`) calls a world's compiled features, behaviors and targets
and the policies' kernels (:mod:`hitab.runtime.forms`) by code through four dispatchers. Numba
cannot call a function chosen at run time from a list without a slow indirect call, and does
not cache closures, so the dispatchers are written out as Python: for each set of forms,
:func:`kernel_module` writes one module, the step's source followed by the four dispatchers (an
``if`` per code calling the form directly), into ``<cache dir>/kernels/`` and imports it. Numba
compiles it on first use and caches the machine code beside it; later processes load it.

The module's name is a digest of everything its machine code depends on: the step's source,
the dispatchers, the source files of the modules holding the forms, of the runtime's kernels and
of the functions compiled code shares with numpy (:func:`hitab.runtime.jit.shared`), and the
Numba and Python versions. Numba's own cache checks only a function's file, not its
callees', so an edited world kernel gets a new module rather than stale machine code.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from hitab.errors import DefinitionError
from hitab.runtime import kernels, step
from hitab.runtime.forms import Call
from hitab.runtime.jit import cache_dir, shared_functions, unavailable

_PARAMS = {
    "features": ("w, idx, args, out", ""),
    "behave": ("w, idx, args, pos", ""),
    "target": ("w, idx, out", ""),
    "choose": ("ints, floats, X, row, u, scratch", "return "),
}
"""Each dispatcher's parameters after ``code``, and whether it returns its form's value."""
_CALLS = {Call.CHOOSE: _PARAMS["choose"][0], Call.RULE: "ints[0], X[row, : ints[1]]"}
"""How the ``choose`` dispatcher passes its parameters on, by the kernel's :class:`Call`."""


Shape = tuple[type, tuple[tuple[int, "Shape"], ...]]
"""A named tuple class and, by field index, the shapes of its fields that are named tuples."""


@dataclass(frozen=True)
class Forms:
    """One set of compiled forms, in code order (a form's code is its index in its list), and
    the shape of the world's compiled state (None: a plain value). ``choose`` holds the
    policies' kernels, each with how it is called."""

    features: tuple[Callable[..., Any], ...] = ()
    behave: tuple[Callable[..., Any], ...] = ()
    target: tuple[Callable[..., Any], ...] = ()
    choose: tuple[tuple[Callable[..., Any], Call], ...] = ()
    state: Shape | None = None

    def kernels(self, kind: str) -> tuple[Callable[..., Any], ...]:
        """The forms of one dispatcher (a key of ``_PARAMS``), in code order."""
        if kind == "choose":
            return tuple(fn for fn, _ in self.choose)
        out: tuple[Callable[..., Any], ...] = getattr(self, kind)
        return out


def shape_of(value: object) -> Shape | None:
    """The :data:`Shape` of a compiled state (None if it is no named tuple)."""
    if not (isinstance(value, tuple) and hasattr(value, "_fields")):
        return None
    inner = tuple((i, sh) for i, v in enumerate(value) if (sh := shape_of(v)) is not None)
    return type(value), inner


def flatten(value: Any, shape: Shape | None) -> Any:
    """A compiled state of shape ``shape`` with every named tuple in it made a plain tuple."""
    if shape is None:
        return value
    if not shape[1]:
        return tuple(value)
    out = list(value)
    for i, inner in shape[1]:
        out[i] = flatten(out[i], inner)
    return tuple(out)


def _rebuild(shape: Shape, expr: str, imports: list[str]) -> str:
    cls, inner = shape
    alias = f"_state_{len(imports)}"
    imports.append(f"from {cls.__module__} import {cls.__qualname__} as {alias}  # noqa: E402")
    nested = dict(inner)
    parts = [
        _rebuild(nested[i], f"{expr}[{i}]", imports) if i in nested else f"borrow({expr}[{i}])"
        for i in range(len(cls._fields))  # type: ignore[attr-defined]
    ]
    return f"{alias}({', '.join(parts)})"


def _where(fn: Callable[..., Any]) -> tuple[str, str]:
    """The module and name a form is imported by; module-level functions only."""
    py = getattr(fn, "py_func", fn)
    module, name = py.__module__, py.__qualname__
    if "<" in name or "." in name:
        raise DefinitionError(
            f"compiled form {module}.{name} must be a module-level function (a generated "
            "kernel module imports it by name)"
        )
    return module, name


def dispatchers(forms: Forms) -> str:
    """The Python source of the four dispatchers of ``forms``."""
    lines = ["", "", "# -- generated: the dispatchers of one set of compiled forms --", ""]
    for kind in _PARAMS:
        for i, fn in enumerate(forms.kernels(kind)):
            module, name = _where(fn)
            lines.append(f"from {module} import {name} as _{kind}_{i}  # noqa: E402")
    for kind, (params, ret) in _PARAMS.items():
        lines += ["", "", "@kernel", f"def {kind}(code, {params}):  # noqa: F811"]
        calls = [_CALLS[c] for _, c in forms.choose] if kind == "choose" else None
        for i, _ in enumerate(forms.kernels(kind)):
            lines.append(f"    {'if' if i == 0 else 'elif'} code == {i}:")
            lines.append(f"        {ret}_{kind}_{i}({params if calls is None else calls[i]})")
        lines.append("    return -1" if ret else "    return None")
    imports: list[str] = []
    body = "w" if forms.state is None else _rebuild(forms.state, "w", imports)
    lines += ["", *imports, "", "", "@kernel", "def named(w):  # noqa: F811", f"    return {body}"]
    return "\n".join(lines) + "\n"


def _digest(source: str, forms: Forms) -> str:
    import numba

    h = hashlib.sha256(source.encode())
    modules = {_where(fn)[0] for kind in _PARAMS for fn in forms.kernels(kind)}
    modules |= {fn.__module__ for fn in shared_functions()}
    todo = [forms.state] if forms.state is not None else []
    while todo:
        cls, inner = todo.pop()
        modules.add(cls.__module__)
        todo += [sh for _, sh in inner]
    files = sorted({inspect.getfile(sys.modules[m]) for m in modules} | {kernels.__file__})
    for f in files:
        h.update(Path(f).read_bytes())
    h.update(f"{numba.__version__} {sys.version}".encode())
    return h.hexdigest()[:20]


_loaded: dict[Forms, ModuleType] = {}


def kernel_module(forms: Forms) -> ModuleType:
    """The generated kernel module of ``forms``, written and imported on first use.

    Raises:
        RuntimeError: Numba cannot be used here (:func:`hitab.runtime.jit.unavailable`).
    """
    reason = unavailable()
    if reason is not None:
        raise RuntimeError(reason)
    module = _loaded.get(forms)
    if module is not None:
        return module
    source = Path(inspect.getfile(step)).read_text() + dispatchers(forms)
    name = f"hitab_kernel_{_digest(source, forms)}"
    folder = cache_dir() / "kernels"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.py"
    if not path.exists():
        # Written once: a rewrite would change the file's time, which Numba's cache checks.
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(source)
        try:
            os.link(tmp, path)  # atomic, and never replaces a file another process wrote
        except FileExistsError:
            pass
        finally:
            os.unlink(tmp)
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise RuntimeError(f"cannot import the kernel module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _loaded[forms] = module
    return module


__all__ = ["Forms", "Shape", "dispatchers", "flatten", "kernel_module", "shape_of"]
