"""Compiled forms: how a world declares the kernels that run its features and behaviors.

The numpy implementation of a feature or behavior is the definition; a compiled form is an
optional second implementation of the same function, which the compiled backend
(:mod:`hitab.runtime.compiled`) calls from inside its step instead of returning to Python. A
form is written in the subset of Python that Numba compiles and decorated with
:func:`hitab.runtime.jit.kernel`; ``check_world`` checks that it gives the numpy form's values
and world arrays bit for bit. Anything without a compiled form runs through numpy, node by node,
inside the same step.

What a compiled form receives:

- ``state``: the world's :meth:`~hitab.model.world.World.compiled_state`, a named tuple of its
  arrays (the same object numpy code reads, so writes are seen by both);
- ``idx``: array of shape (n,) of int64, the agents;
- ``args``: array of int64, the bound targets as codes (:meth:`World.target_code`), or what the
  form's ``args`` function makes of them (e.g. a statistic's flag row);
- features write one value per agent into ``out``, array of shape (n,) of float64 (toroidal
  values need not be wrapped: the runtime wraps them as it does numpy's);
- behaviors also get ``pos``, array of shape (n, 2): where the form's ``target`` is for each
  agent (empty when it names none).

Inside the compiled step every one of these arrays is *borrowed*
(:func:`hitab.runtime.kernels.borrow`): Numba does not count references to it, so passing it
on or taking it out of the state costs nothing. A form reads and writes them in place and
returns nothing; arrays it allocates itself are ordinary ones.

This module only describes the forms; nothing here imports Numba.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hitab.model.world import World

ArgsFn = Callable[["World", tuple[str, ...]], Sequence[int]]
"""``fn(world, bound_targets) -> ints``: the ``args`` a compiled form is called with."""
TargetFn = Callable[["World", tuple[str, ...]], "str | None"]
"""``fn(world, bound_targets) -> target name or None``: the target whose positions a compiled
behavior receives as ``pos``."""
Kernel = Callable[..., Any]
"""A function compiled by :func:`hitab.runtime.jit.kernel` (or, without Numba, the plain one)."""


@dataclass(frozen=True)
class CompiledFeature:
    """The compiled form of a feature: ``fn(state, idx, args, out)``.

    Args:
        fn: the kernel.
        args: makes ``args`` from the world and the bound targets; default: the targets' codes.
    """

    fn: Kernel
    args: ArgsFn | None = None


@dataclass(frozen=True)
class CompiledBehavior:
    """The compiled form of a basic behavior: ``step(state, idx, args, pos)`` and its hooks.

    Args:
        step: the kernel performing one step.
        start: the kernel of the ``start`` hook, if the behavior has one.
        stop: the kernel of the ``stop`` hook, if the behavior has one.
        args: makes ``args`` from the world and the bound targets; default: the targets' codes.
        target: names the target whose positions are passed as ``pos`` (None: no target).
    """

    step: Kernel
    start: Kernel | None = None
    stop: Kernel | None = None
    args: ArgsFn | None = None
    target: TargetFn | None = None


def target_codes(world: World, targets: tuple[str, ...]) -> list[int]:
    """The default ``args``: each bound target's code in ``world``."""
    return [world.target_code(t) for t in targets]


def arguments(
    form: CompiledFeature | CompiledBehavior, world: World, targets: tuple[str, ...]
) -> list[int]:
    """The ``args`` a compiled form is called with in ``world`` for the bound ``targets``."""
    return list(form.args(world, targets)) if form.args else target_codes(world, targets)


__all__ = [
    "ArgsFn",
    "CompiledBehavior",
    "CompiledFeature",
    "Kernel",
    "TargetFn",
    "arguments",
    "target_codes",
]
