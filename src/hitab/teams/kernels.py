"""Compiled forms of the controllers' parts every world shares: wrappers' commands, the
statistics over the flags of the agents under a controller, the counts over the subordinates,
and ``from-controller``.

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
    [
        "leaves", "subordinates", "commands", "command_pos", "superior", "leaf_flags",
        "sub_flags", "sub_values", "base",
    ],
)  # fmt: skip
"""A controller layer's arrays (:meth:`ControllerLayer.compiled_state`): who is under whom,
the commands being written for the level below, where each controller is pointed, the raised
flags of the agents' current behaviors (a row per flag the statistics read, a column per agent),
those of the immediate subordinates' and the values of the level below's features the counts
read (a row each, a column per subordinate), and the agents' world's own compiled state."""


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
def release(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """A wrapper's stop (:meth:`ControllerLayer.release`): the subordinates go back to start."""
    subordinates, commands = w.subordinates, w.commands
    for r in range(idx.size):
        for j in range(subordinates.shape[1]):
            commands[subordinates[idx[r], j]] = 0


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
def _count(values: Any, members: Any, idx: Any, out: Any) -> None:
    """``out[r]``: how many members of controller ``idx[r]`` (a row of ``members``) have their
    value above one half (a raised flag, a true boolean feature)."""
    for r in range(idx.size):
        c = 0.0
        for j in range(members.shape[1]):
            if values[members[idx[r], j]] > 0.5:
                c += 1.0
        out[r] = c


@kernel
def count_leaf_flag(w: Any, idx: Any, args: Any, out: Any) -> None:
    """How many agents under the controller raised the flag of row ``args[0]``."""
    _count(w.leaf_flags[args[0]], w.leaves, idx, out)


@kernel
def count_flag(w: Any, idx: Any, args: Any, out: Any) -> None:
    """How many subordinates of the controller raised the flag of row ``args[0]``."""
    _count(w.sub_flags[args[0]], w.subordinates, idx, out)


@kernel
def count_feature(w: Any, idx: Any, args: Any, out: Any) -> None:
    """How many subordinates of the controller have the feature of row ``args[0]`` true
    (above one half, as the boolean rule reads it)."""
    _count(w.sub_values[args[0]], w.subordinates, idx, out)


@kernel
def gather_flags(tables: Any, root: Any, flags: Any, width: int, out: Any) -> None:
    """``out[f, a]``: whether agent ``a``'s current behavior raised flag ``f``
    (:meth:`VectorisedRuntime.child_flag` for several flags at once; ``tables[f]`` is
    :meth:`~VectorisedRuntime.child_flag_table`, ``root`` the agents' root states)."""
    for f in range(tables.shape[0]):
        for a in range(root.size):
            at = tables[f, root[a]]
            out[f, a] = at >= 0 and flags[at + a * width]
