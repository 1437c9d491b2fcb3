"""The testbed's compiled forms: its features and behaviors for the compiled backend.

Each function redoes, agent by agent, the arithmetic of the numpy function of the same name in
:mod:`hitab.domains.testbed.world`, so that both give the same bits (``check_world`` compares
them); bearings use numpy's own arctan2 (:func:`hitab.runtime.kernels.arctan2`). Written by hand
for Numba: see :mod:`hitab.model.compiled` for what the forms receive. The world's constants are
read from its module when Numba compiles (this module is imported while that one is still
being defined, to declare the forms in its vocabulary).
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np

from hitab.domains.testbed import world as _w
from hitab.runtime.jit import kernel
from hitab.runtime.kernels import arctan2, clip

TestbedState = namedtuple(
    "TestbedState",
    ["pos", "heading", "energy", "vel", "starts", "stops", "jumps", "beacon", "superior", "u"],
)
"""The testbed's arrays (:meth:`Testbed.compiled_state`); ``u`` is ``step_uniforms``."""

HOME, BEACON = 0, 1
"""Target codes (positions in the vocabulary); the third, ``from-controller``, is 2."""


@kernel
def _delta(w: Any, a: int, target: int) -> tuple[float, float]:
    """Shortest displacement on the torus from agent ``a`` to ``target``."""
    if target == HOME:
        tx, ty = _w.HOME[0], _w.HOME[1]
    elif target == BEACON:
        tx, ty = w.beacon[0], w.beacon[1]
    else:
        tx, ty = w.superior[a, 0], w.superior[a, 1]
    half = _w.SIZE / 2
    dx = np.mod(tx - w.pos[a, 0] + half, _w.SIZE) - half
    dy = np.mod(ty - w.pos[a, 1] + half, _w.SIZE) - half
    return dx, dy


@kernel
def distance_to(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``distance-to(X)``."""
    for r in range(idx.size):
        dx, dy = _delta(w, idx[r], args[0])
        out[r] = np.hypot(dx, dy)


@kernel
def _bearings(w: Any, idx: Any, target: int, out: Any) -> None:
    """``direction-to(X)``: the bearing relative to the heading, in [0, 2 pi)."""
    n = idx.size
    dx, dy = np.empty(n), np.empty(n)
    for r in range(n):
        dx[r], dy[r] = _delta(w, idx[r], target)
    arctan2(dy, dx, out)
    for r in range(n):
        out[r] = np.mod(out[r] - w.heading[idx[r]], _w.TWO_PI)


@kernel
def direction_to(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``direction-to(X)``."""
    _bearings(w, idx, args[0], out)


@kernel
def near(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``near(X)``: within 2 units."""
    for r in range(idx.size):
        dx, dy = _delta(w, idx[r], args[0])
        out[r] = 1.0 if np.hypot(dx, dy) < 2.0 else 0.0


@kernel
def zone(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``zone``: the quadrant around home (ne, nw, sw, se)."""
    for r in range(idx.size):
        a = idx[r]
        east, north = w.pos[a, 0] - _w.HOME[0] >= 0, w.pos[a, 1] - _w.HOME[1] >= 0
        out[r] = (0.0 if east else 1.0) if north else (3.0 if east else 2.0)


@kernel
def energy(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``energy``."""
    for r in range(idx.size):
        out[r] = w.energy[idx[r]]


@kernel
def heading(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``heading``."""
    for r in range(idx.size):
        out[r] = w.heading[idx[r]]


@kernel
def _move(w: Any, a: int, speed: float) -> None:
    h = w.heading[a]
    w.vel[a, 0] = speed * np.cos(h)
    w.vel[a, 1] = speed * np.sin(h)
    w.energy[a] = clip(w.energy[a] - 0.01 * speed, 0.0, 1.0)


@kernel
def forward(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``forward``."""
    for a in idx:
        _move(w, a, _w.SPEED)


@kernel
def turn_left(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``turn-left``."""
    for a in idx:
        w.heading[a] = np.mod(w.heading[a] + _w.TURN, _w.TWO_PI)


@kernel
def turn_right(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``turn-right``."""
    for a in idx:
        w.heading[a] = np.mod(w.heading[a] - _w.TURN, _w.TWO_PI)


@kernel
def _steer(w: Any, idx: Any, target: int, away: bool) -> None:
    rel = np.empty(idx.size)
    _bearings(w, idx, target, rel)
    for r in range(idx.size):
        a = idx[r]
        v = rel[r] - _w.TWO_PI if rel[r] > np.pi else rel[r]  # (-pi, pi]
        if away:
            v = v - np.pi if v > 0 else v + np.pi
        w.heading[a] = np.mod(w.heading[a] + clip(v, -0.4, 0.4), _w.TWO_PI)
        _move(w, a, _w.SPEED)


@kernel
def goto(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``goto(X)``."""
    _steer(w, idx, args[0], False)


@kernel
def goto_start(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``goto``'s start hook: counts starts."""
    for a in idx:
        w.starts[a] += 1


@kernel
def goto_stop(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``goto``'s stop hook: counts stops."""
    for a in idx:
        w.stops[a] += 1


@kernel
def flee(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``flee(X)``."""
    _steer(w, idx, args[0], True)


@kernel
def wander(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``wander``: a random turn from this step's uniform, then a slow step."""
    for a in idx:
        w.heading[a] = np.mod(w.heading[a] + (w.u[a, 0] - 0.5) * 0.8, _w.TWO_PI)
        _move(w, a, 0.2)


@kernel
def rest(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``rest``."""
    for a in idx:
        w.energy[a] = clip(w.energy[a] + 0.05, 0.0, 1.0)


@kernel
def jump(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``jump``."""
    for a in idx:
        h = w.heading[a]
        w.pos[a, 0] = np.mod(w.pos[a, 0] + 2.0 * np.cos(h), _w.SIZE)
        w.pos[a, 1] = np.mod(w.pos[a, 1] + 2.0 * np.sin(h), _w.SIZE)
        w.energy[a] = clip(w.energy[a] - 0.1, 0.0, 1.0)
        w.jumps[a] += 1
