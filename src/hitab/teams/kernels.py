"""Compiled forms of the controllers' parts every world shares: wrappers' commands, the
statistics over the flags of the agents under a controller, and ``from-controller``.

Each redoes the numpy code it stands for in :mod:`hitab.teams.hierarchy` and
:mod:`hitab.teams.statistics` (the hierarchy tests run both backends side by side). Written by
hand for Numba: see :mod:`hitab.model.compiled` for what the forms receive; ``w`` is a
:data:`LayerState`.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

from hitab.runtime.jit import kernel

LayerState = namedtuple(
    "LayerState",
    ["leaves", "subordinates", "commands", "command_pos", "superior", "leaf_flags", "base"],
)
"""A controller layer's arrays (:meth:`ControllerLayer.compiled_state`): who is under whom,
the commands being written for the level below, where each controller is pointed, the raised
flags of the agents' current behaviors (a row per flag the statistics read, a column per agent)
and the agents' world's own compiled state."""


@kernel
def command(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """A wrapper (:meth:`ControllerLayer.command`): ``args`` is ``(code, pointed)``; with
    ``pointed``, every subordinate is pointed to its controller's target (``pos``)."""
    code, pointed = args[0], args[1]
    subordinates, commands, command_pos = w.subordinates, w.commands, w.command_pos
    for r in range(idx.size):
        i = idx[r]
        for j in range(subordinates.shape[1]):
            b = subordinates[i, j]
            commands[b] = code
            if pointed:
                command_pos[b, 0], command_pos[b, 1] = pos[r, 0], pos[r, 1]


@kernel
def superior(w: Any, idx: Any, out: Any) -> None:
    """Target ``from-controller``: where this controller's own controller points it."""
    sup = w.superior
    for r in range(idx.size):
        out[r, 0], out[r, 1] = sup[idx[r], 0], sup[idx[r], 1]


@kernel
def any_leaf_flag(w: Any, idx: Any, args: Any, out: Any) -> None:
    """Some agent under the controller raised the flag of row ``args[0]``."""
    raised, leaves = w.leaf_flags[args[0]], w.leaves
    for r in range(idx.size):
        i = idx[r]
        out[r] = 0.0
        for j in range(leaves.shape[1]):
            if raised[leaves[i, j]]:
                out[r] = 1.0
                break


@kernel
def all_leaf_flag(w: Any, idx: Any, args: Any, out: Any) -> None:
    """Every agent under the controller raised the flag of row ``args[0]``."""
    raised, leaves = w.leaf_flags[args[0]], w.leaves
    for r in range(idx.size):
        i = idx[r]
        out[r] = 1.0
        for j in range(leaves.shape[1]):
            if not raised[leaves[i, j]]:
                out[r] = 0.0
                break


@kernel
def gather_flags(tables: Any, root: Any, flags: Any, width: int, out: Any) -> None:
    """``out[f, a]``: whether agent ``a``'s current behavior raised flag ``f``
    (:meth:`VectorisedRuntime.child_flag` for several flags at once; ``tables[f]`` is
    :meth:`~VectorisedRuntime.child_flag_table`, ``root`` the agents' root states)."""
    for f in range(tables.shape[0]):
        for a in range(root.size):
            at = tables[f, root[a]]
            out[f, a] = at >= 0 and flags[at + a * width]
