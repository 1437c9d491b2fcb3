"""Compiled forms of policies: how a classifier or a hand-coded policy runs inside the compiled
step, declared through a registry, so that the runtime has no branch per kind of policy.

A policy (a state's transition function: a fitted classifier, a hand-coded rule) runs compiled
when its exact type has a registered form (:func:`register_policy_form`). The form's
``layout(policy)`` lays the fitted policy out as a :class:`Layout`: the kernel that chooses, and
the policy's own integers and floats, which :mod:`hitab.runtime.tables` appends to the
program's pools. In the step, for an agent in a state with that policy, the generated kernel
module (:mod:`hitab.runtime.codegen`) calls the kernel by its code with the policy's slices of
the pools::

    kernel(ints, floats, X, row, u, scratch) -> next state

where ``ints`` (int64) and ``floats`` (float64) are the arrays the layout gave, ``X`` the
node's feature rows (array of shape (n, width); the policy's columns are ``X[row, :n]``, ``n``
its number of features, in the node's order), ``row`` the agent's row, ``u`` its uniform for
this level, in [0, 1), and ``scratch`` a float64 array of at least ``layout.scratch`` entries
the kernel may overwrite. It returns the next state's index, and must choose exactly as the
policy's ``choose(X, u)`` does for that row: same arithmetic, so the same bits
(:func:`check_policy_form` compares them). A kernel is a module-level function declared with
:func:`hitab.runtime.jit.kernel`; a layout may return None for a policy it cannot lay out
(that one then runs in Python, completed by numpy inside the same step).

Exact types are looked up: a subclass may choose differently, so it runs in Python until its
own form is registered. The built-in forms (C4.5, K-NN, hand-coded rules and mixes) are in
:mod:`hitab.runtime.builtin_forms`, registered the same way on first use; the SVM has none.
Nothing here imports Numba.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from hitab.errors import HitabError
from hitab.model.compiled import Kernel
from hitab.model.features import FloatArray, IntArray
from hitab.runtime.jit import compiled


class Call(Enum):
    """How the compiled step calls a policy's kernel."""

    CHOOSE = "choose"
    """``kernel(ints, floats, X, row, u, scratch) -> next state`` (see the module docstring)."""
    RULE = "rule"
    """``kernel(state, x) -> next state``: a hand-coded rule
    (:attr:`hitab.runtime.policies.Script.compiled`), with ``state = ints[0]`` and ``x`` the
    row's first ``ints[1]`` columns."""


@dataclass(frozen=True)
class Layout:
    """One policy laid out for the compiled step.

    Args:
        kernel: the kernel that chooses (:func:`hitab.runtime.jit.kernel`, module level).
        ints: the policy's integers, which the kernel gets as its ``ints``.
        floats: the policy's floats, its ``floats``.
        scratch: how many float64 scratch entries the kernel needs.
        call: how the kernel is called (:class:`Call`).
    """

    kernel: Kernel
    ints: Sequence[int] = ()
    floats: Sequence[float] = ()
    scratch: int = 0
    call: Call = Call.CHOOSE


LayoutFn = Callable[[Any], "Layout | None"]
"""``layout(policy) -> Layout | None``: a fitted policy laid out (None: it runs in Python)."""


@dataclass(frozen=True)
class PolicyForm:
    """The compiled form of one type of policy.

    Args:
        layout: lays a policy of that type out (:data:`LayoutFn`).
        kernels: the :attr:`Call.CHOOSE` kernels its layouts name. Every generated kernel
            module numbers the kernels of every registered form, so that programs over one
            world share one module whichever policies they hold; a kernel only a layout names
            (a hand-coded rule) is numbered in the programs that use it.
    """

    layout: LayoutFn
    kernels: tuple[Kernel, ...] = ()


_FORMS: dict[type, PolicyForm] = {}
_built_in_loaded = False


def _forms() -> dict[type, PolicyForm]:
    global _built_in_loaded
    if not _built_in_loaded:
        _built_in_loaded = True
        # Imported here: the built-in forms module registers itself through this one.
        from hitab.runtime import builtin_forms  # noqa: F401

    return _FORMS


def register_policy_form(cls: type, layout: LayoutFn, kernels: Sequence[Kernel] = ()) -> PolicyForm:
    """Give policies of exact type ``cls`` a compiled form (replacing one it had).

    Args:
        cls: the policy's class (a :class:`~hitab.learn.TransitionClassifier` subclass, or
            any :class:`~hitab.runtime.program.Policy`).
        layout: lays a fitted policy of that class out (:data:`LayoutFn`).
        kernels: the kernels its layouts name (:attr:`PolicyForm.kernels`).

    Returns:
        the registered form.

    Raises:
        HitabError: ``cls`` is not a class, or ``layout`` is not callable.
    """
    if not isinstance(cls, type):
        raise HitabError(f"register_policy_form: expected a class, got {cls!r}")
    if not callable(layout):
        raise HitabError(f"register_policy_form: layout of {cls.__name__} is not callable")
    form = PolicyForm(layout, tuple(kernels))
    _forms()[cls] = form
    return form


def unregister_policy_form(cls: type) -> None:
    """Forget the compiled form of ``cls`` (its policies run in Python again)."""
    _forms().pop(cls, None)


def policy_forms() -> dict[type, PolicyForm]:
    """Every registered form, by policy class."""
    return dict(_forms())


def layout_of(policy: object) -> Layout | None:
    """``policy`` laid out by the form of its exact type; None when it has none (or its form
    declines it), so that it runs in Python.

    Raises:
        HitabError: the form's layout returned something other than a :class:`Layout`.
    """
    form = _forms().get(type(policy))
    if form is None:
        return None
    out = form.layout(policy)
    if out is not None and not isinstance(out, Layout):
        raise HitabError(
            f"the compiled form of {type(policy).__name__} returned {type(out).__name__}, "
            "expected a Layout or None"
        )
    return out


def compiled_choices(policy: object, X: FloatArray, u: FloatArray) -> IntArray | None:
    """What the compiled form of ``policy`` chooses for each row of ``X`` (its kernel called
    row by row, compiled when Numba can run here), or None when it has no compiled form.

    Args:
        policy: a fitted policy.
        X: array of shape (n, n_features), rows as the policy's ``choose`` takes them.
        u: array of shape (n,), uniforms in [0, 1).
    """
    layout = layout_of(policy)
    if layout is None:
        return None
    X = np.ascontiguousarray(X, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    ints = np.asarray(layout.ints, dtype=np.int64)
    floats = np.asarray(layout.floats, dtype=np.float64)
    scratch = np.zeros(max(layout.scratch, 1))
    fn = compiled(layout.kernel)
    out = np.empty(X.shape[0], dtype=np.intp)
    for r in range(X.shape[0]):
        if layout.call is Call.RULE:
            out[r] = fn(int(ints[0]), X[r, : int(ints[1])])
        else:
            out[r] = fn(ints, floats, X, r, float(u[r]), scratch)
    return out


class PolicyFormError(HitabError):
    """A policy's compiled form chooses otherwise than the policy."""


def check_policy_form(policy: Any, X: FloatArray, u: FloatArray) -> None:
    """Check that the compiled form of ``policy`` chooses as ``policy.choose(X, u)`` does.

    Raises:
        PolicyFormError: ``policy`` has no compiled form, or the first row where the two
            choices differ.
    """
    got = compiled_choices(policy, X, u)
    if got is None:
        raise PolicyFormError(f"{type(policy).__name__} has no compiled form")
    want = np.asarray(policy.choose(X, u))
    bad = np.flatnonzero(want != got)
    if bad.size:
        r = int(bad[0])
        raise PolicyFormError(
            f"the compiled form of {type(policy).__name__} chose {int(got[r])} for row {r} "
            f"({np.asarray(X)[r].tolist()}, u={float(u[r])!r}), expected {int(want[r])} as "
            f"choose does ({bad.size} of {len(got)} rows differ)"
        )


__all__ = [
    "Call",
    "Layout",
    "LayoutFn",
    "PolicyForm",
    "PolicyFormError",
    "check_policy_form",
    "compiled_choices",
    "layout_of",
    "policy_forms",
    "register_policy_form",
    "unregister_policy_form",
]
