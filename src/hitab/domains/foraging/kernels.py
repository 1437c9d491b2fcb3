"""Box foraging's compiled forms: the world's features and behaviors, and the controllers'
statistics and targets, for the compiled backend.

Each function redoes, agent by agent, the arithmetic of the numpy function it stands for in
:mod:`hitab.domains.foraging.world` or :mod:`~hitab.domains.foraging.teachers`, so that both
give the same bits (``check_world`` and the hierarchy tests compare them): vision keeps the same
recheck schedule, bearings use numpy's own arctan2 (:func:`hitab.runtime.kernels.arctan2`), a
controller's centroid sums its agents in numpy's order. Written by hand for Numba: see
:mod:`hitab.model.compiled` for what the forms receive. The world's constants are read from its
module when Numba compiles (this module is imported while that one is still being defined).
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np

from hitab.domains.foraging import world as _w
from hitab.runtime.jit import kernel
from hitab.runtime.kernels import arctan2, clip

ForagingState = namedtuple(
    "ForagingState",
    [
        "pos", "heading", "attached", "moving", "box_pos", "box_r", "box_need", "size",
        "deposit", "superior", "recheck", "vis_box", "vis_dist", "t",
    ],
)  # fmt: skip
"""The field's arrays (:meth:`Foraging.compiled_state`): the vision cache included."""

BOX, DEPOSIT = 0, 1
"""Target codes (positions in the vocabulary); the third, ``from-controller``, is 2."""


@kernel
def _see(w: Any, a: int) -> None:
    """Bring agent ``a``'s visible box up to date if it is due (:meth:`Foraging._vision`)."""
    if w.recheck[a] > w.t:
        return
    b = w.attached[a]
    if b >= 0:  # a holder sees the box it holds
        dx, dy = w.pos[a, 0] - w.box_pos[b, 0], w.pos[a, 1] - w.box_pos[b, 1]
        gap = np.sqrt(dx * dx + dy * dy) - w.box_r[b]
        w.vis_box[a] = b
        w.vis_dist[a] = gap if gap >= 0.0 else 0.0
        w.recheck[a] = w.t + 1
        return
    best, gap = 0, np.inf
    for j in range(w.box_r.size):
        dx, dy = w.pos[a, 0] - w.box_pos[j, 0], w.pos[a, 1] - w.box_pos[j, 1]
        edge = np.sqrt(dx * dx + dy * dy) - w.box_r[j]
        if edge < gap:
            best, gap = j, edge
    dist = gap if gap >= 0.0 else 0.0
    if dist <= _w.VISION:
        w.vis_box[a], w.vis_dist[a], w.recheck[a] = best, dist, w.t + 1
    else:
        safe = int(np.floor((gap - _w.VISION) / (2 * _w.SPEED) - 1e-9))
        w.vis_box[a], w.vis_dist[a], w.recheck[a] = -1, _w.NO_BOX, w.t + max(safe, 1)


@kernel
def _delta(w: Any, a: int, target: int) -> tuple[float, float]:
    """From agent ``a`` to ``target`` (the visible box; the agent itself if none is seen)."""
    if target == BOX:
        _see(w, a)
        b = w.vis_box[a]
        if b < 0:
            return 0.0, 0.0
        return w.box_pos[b, 0] - w.pos[a, 0], w.box_pos[b, 1] - w.pos[a, 1]
    if target == DEPOSIT:
        return w.deposit[0] - w.pos[a, 0], w.deposit[1] - w.pos[a, 1]
    return w.superior[a, 0] - w.pos[a, 0], w.superior[a, 1] - w.pos[a, 1]


@kernel
def distance_to(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``distance-to(X)``: to a box's edge, :data:`NO_BOX` when none is seen."""
    for r in range(idx.size):
        a = idx[r]
        if args[0] == BOX:
            _see(w, a)
            out[r] = w.vis_dist[a]
        else:
            dx, dy = _delta(w, a, args[0])
            out[r] = np.sqrt(dx * dx + dy * dy)


@kernel
def direction_to(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``direction-to(X)``: bearing relative to the heading (0 when X is here)."""
    n = idx.size
    dx, dy = np.empty(n), np.empty(n)
    for r in range(n):
        dx[r], dy[r] = _delta(w, idx[r], args[0])
    arctan2(dy, dx, out)
    for r in range(n):
        here = dx[r] == 0.0 and dy[r] == 0.0
        out[r] = 0.0 if here else out[r] - w.heading[idx[r]]


@kernel
def can_see(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``i-can-see-a-box``."""
    for r in range(idx.size):
        _see(w, idx[r])
        out[r] = 1.0 if w.vis_box[idx[r]] >= 0 else 0.0


@kernel
def attached(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``i-am-attached-to-a-box``."""
    for r in range(idx.size):
        out[r] = 1.0 if w.attached[idx[r]] >= 0 else 0.0


@kernel
def forward(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``forward``: intend a step (the world moves agents in ``advance``)."""
    for a in idx:
        w.moving[a] = True


@kernel
def rotate_left(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``rotate-left``."""
    for a in idx:
        w.heading[a] = np.mod(w.heading[a] + _w.TURN, _w.TWO_PI)


@kernel
def rotate_right(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``rotate-right``."""
    for a in idx:
        w.heading[a] = np.mod(w.heading[a] - _w.TURN, _w.TWO_PI)


@kernel
def grab(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``grab-box``: hold the visible box if it is within reach, stepping to its rim."""
    for a in idx:
        _see(w, a)
        b = w.vis_box[a]
        if w.attached[a] >= 0 or b < 0 or not w.vis_dist[a] <= _w.GRAB_RANGE:
            continue
        ax, ay = w.pos[a, 0] - w.box_pos[b, 0], w.pos[a, 1] - w.box_pos[b, 1]
        norm = np.sqrt(ax * ax + ay * ay)
        if norm > 0:
            scale = norm if norm >= 1e-12 else 1e-12
            ux, uy = ax / scale, ay / scale
        else:
            ux, uy = -np.cos(w.heading[a]), -np.sin(w.heading[a])
        w.pos[a, 0] = clip(w.box_pos[b, 0] + ux * w.box_r[b], 0.0, w.size[0])
        w.pos[a, 1] = clip(w.box_pos[b, 1] + uy * w.box_r[b], 0.0, w.size[1])
        w.attached[a] = b
        w.recheck[a] = 0


@kernel
def release(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``release-box`` and ``release-box-and-finish``."""
    for a in idx:
        w.attached[a] = -1
        w.recheck[a] = 0


# -- controllers: ``w`` is a controller layer's state (hitab.teams.kernels.LayerState) --------


@kernel
def someone_attached(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``someone-is-attached-to-a-box``: an agent under the controller holds a box."""
    held = w.base.attached
    for r in range(idx.size):
        out[r] = 0.0
        for a in w.leaves[idx[r]]:
            if held[a] >= 0:
                out[r] = 1.0
                break


@kernel
def _needs_help(w: Any, idx: Any, out: Any, lacking: bool) -> None:
    """The teachers' ``_needs_help``: an agent under the controller holds a box that needs
    more agents than one subordinate commands (with ``lacking``, and that lacks holders)."""
    base = w.base
    holders = np.zeros(base.box_need.size, np.int64)
    for b in base.attached:
        if b >= 0:
            holders[b] += 1
    per = w.leaves.shape[1] // w.subordinates.shape[1]
    for r in range(idx.size):
        most = 0
        for a in w.leaves[idx[r]]:
            b = base.attached[a]
            if b >= 0 and (not lacking or holders[b] < base.box_need[b]):
                most = max(most, base.box_need[b])
        out[r] = 1.0 if most > per else 0.0


@kernel
def needs_help(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``someone-needs-help`` under ``help="any"``."""
    _needs_help(w, idx, out, False)


@kernel
def needs_help_lacking(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``someone-needs-help`` under ``help="lacking"``."""
    _needs_help(w, idx, out, True)


@kernel
def _pick(w: Any, idx: Any, out: Any, biggest: bool) -> None:
    """The teachers' ``_pick``: the attached agent closest to the centroid of the controller's
    agents (among those on the largest box when ``biggest``), else the centroid."""
    base = w.base
    m = w.leaves.shape[1]
    for r in range(idx.size):
        agents = w.leaves[idx[r]]
        cx, cy = base.pos[agents[0], 0], base.pos[agents[0], 1]
        for j in range(1, m):  # numpy sums this axis in order
            cx += base.pos[agents[j], 0]
            cy += base.pos[agents[j], 1]
        cx, cy = cx / m, cy / m
        top = 0
        if biggest:
            for a in agents:
                b = base.attached[a]
                if b >= 0:
                    top = max(top, base.box_need[b])
        best, score = -1, np.inf
        for a in agents:
            b = base.attached[a]
            if b < 0 or (biggest and base.box_need[b] != top):
                continue
            dx, dy = base.pos[a, 0] - cx, base.pos[a, 1] - cy
            gap = dx * dx + dy * dy
            if gap < score:
                best, score = a, gap
        if best >= 0 and np.isfinite(score):
            out[r, 0], out[r, 1] = base.pos[best, 0], base.pos[best, 1]
        else:
            out[r, 0], out[r, 1] = cx, cy


@kernel
def closest_attached(w: Any, idx: Any, out: Any) -> None:
    """Target ``closest-attached-agent``."""
    _pick(w, idx, out, False)


@kernel
def biggest_attached(w: Any, idx: Any, out: Any) -> None:
    """Target ``biggest-attached-agent``."""
    _pick(w, idx, out, True)


# -- physics ------------------------------------------------------------------------------


@kernel
def advance(w: Any, step: Any, holders: Any, push: Any) -> bool:
    """The movement of :meth:`Foraging.advance` (before deliveries), in place.

    ``step`` (n, 2), ``holders`` (boxes,) and ``push`` (boxes, 2) are scratch. Sums run in
    agent order, as ``np.bincount`` adds its weights.

    Returns:
        whether a box may be delivered: one whose edge is within the delivery range of the
        deposit, with a margin, so that the exact test (numpy's, in ``_deliver``) can be skipped
        when this is False without changing what is delivered.
    """
    pos, heading, attached, moving, box_pos, box_r, box_need, size = (
        w.pos, w.heading, w.attached, w.moving, w.box_pos, w.box_r, w.box_need, w.size
    )  # fmt: skip
    n, held = pos.shape[0], False
    for a in range(n):
        if moving[a]:
            step[a, 0], step[a, 1] = _w.SPEED * np.cos(heading[a]), _w.SPEED * np.sin(heading[a])
        else:
            step[a, 0], step[a, 1] = 0.0, 0.0
    holders[:] = 0
    push[:] = 0.0
    for a in range(n):
        b = attached[a]
        if b >= 0:
            held = True
            holders[b] += 1
            push[b, 0] += step[a, 0]
            push[b, 1] += step[a, 1]
    if held:
        for b in range(box_r.size):  # push becomes each box's shift
            for c in range(2):
                shift = push[b, c] / max(holders[b], 1) if holders[b] >= box_need[b] else 0.0
                moved = box_pos[b, c] + shift
                lo, hi = box_r[b], size[c] - box_r[b]
                moved = moved if moved >= lo else lo  # np.maximum, then np.minimum
                moved = moved if moved <= hi else hi
                push[b, c] = moved - box_pos[b, c]
                box_pos[b, c] = moved
        for a in range(n):
            b = attached[a]
            if b >= 0:  # holders move with their box (or wait)
                step[a, 0], step[a, 1] = push[b, 0], push[b, 1]
    for a in range(n):
        hit = False
        h = heading[a]
        for c in range(2):
            moved = pos[a, c] + step[a, c]
            clamped = moved if moved >= 0.0 else 0.0
            clamped = clamped if clamped <= size[c] else size[c]
            pos[a, c] = clamped
            if moved != clamped:  # an edge: the heading is mirrored
                hit = True
                h = np.pi - h if c == 0 else -h
        if hit:
            heading[a] = np.mod(h, _w.TWO_PI)
        moving[a] = False
    near = _w.DELIVERY_RANGE + 1e-6
    for b in range(box_r.size):
        dx, dy = box_pos[b, 0] - w.deposit[0], box_pos[b, 1] - w.deposit[1]
        if np.sqrt(dx * dx + dy * dy) - box_r[b] <= near:
            return True
    return False
