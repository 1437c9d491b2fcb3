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
        "deposit", "superior", "recheck", "vis_box", "vis_dist", "t", "waited", "strained",
        "leave", "pull",
    ],
)  # fmt: skip
"""The field's arrays (:meth:`Foraging.compiled_state`): the vision cache and the waits
included, and two of the open rules (:class:`~hitab.domains.foraging.rules.Rules`): ``leave``
(steps, 0 for never) and ``pull`` (the index of the reading in
:data:`~hitab.domains.foraging.rules.PULL`: 1 is ``walkers``)."""

BOX, DEPOSIT = 0, 1
"""Target codes (positions in the vocabulary); the third, ``from-controller``, is 2."""


@kernel
def _see(
    a: int, t: int, pos: Any, attached: Any, box_pos: Any, box_r: Any, recheck: Any,
    vis_box: Any, vis_dist: Any,
) -> None:  # fmt: skip
    """Bring agent ``a``'s visible box up to date if it is due (:meth:`Foraging._vision`);
    the arrays are the state's, taken out of it once by the caller (:func:`_see_all`)."""
    if recheck[a] > t:
        return
    b = attached[a]
    if b >= 0:  # a holder sees the box it holds
        dx, dy = pos[a, 0] - box_pos[b, 0], pos[a, 1] - box_pos[b, 1]
        gap = np.sqrt(dx * dx + dy * dy) - box_r[b]
        vis_box[a] = b
        vis_dist[a] = gap if gap >= 0.0 else 0.0
        recheck[a] = t + 1
        return
    best, gap = 0, np.inf
    px, py = pos[a, 0], pos[a, 1]
    for j in range(box_r.size):
        dx, dy = px - box_pos[j, 0], py - box_pos[j, 1]
        edge = np.sqrt(dx * dx + dy * dy) - box_r[j]
        if edge < gap:
            best, gap = j, edge
    dist = gap if gap >= 0.0 else 0.0
    if dist <= _w.VISION:
        vis_box[a], vis_dist[a], recheck[a] = best, dist, t + 1
    else:
        safe = int(np.floor((gap - _w.VISION) / (2 * _w.SPEED) - 1e-9))
        vis_box[a], vis_dist[a], recheck[a] = -1, _w.NO_BOX, t + max(safe, 1)


@kernel
def _see_all(w: Any, idx: Any) -> None:
    """:func:`_see` for agents ``idx``."""
    t, pos, attached, box_pos, box_r = w.t, w.pos, w.attached, w.box_pos, w.box_r
    recheck, vis_box, vis_dist = w.recheck, w.vis_box, w.vis_dist
    for r in range(idx.size):
        _see(idx[r], t, pos, attached, box_pos, box_r, recheck, vis_box, vis_dist)


@kernel
def _deltas(w: Any, idx: Any, target: int, dx: Any, dy: Any) -> None:
    """From each agent of ``idx`` to ``target`` (the visible box; the agent itself if none is
    seen), into ``dx`` and ``dy``."""
    pos = w.pos
    if target == BOX:
        _see_all(w, idx)
        vis_box, box_pos = w.vis_box, w.box_pos
        for r in range(idx.size):
            a = idx[r]
            b = vis_box[a]
            if b < 0:
                dx[r], dy[r] = 0.0, 0.0
            else:
                dx[r], dy[r] = box_pos[b, 0] - pos[a, 0], box_pos[b, 1] - pos[a, 1]
        return
    if target == DEPOSIT:
        gx, gy = w.deposit[0], w.deposit[1]
        for r in range(idx.size):
            a = idx[r]
            dx[r], dy[r] = gx - pos[a, 0], gy - pos[a, 1]
        return
    superior = w.superior
    for r in range(idx.size):
        a = idx[r]
        dx[r], dy[r] = superior[a, 0] - pos[a, 0], superior[a, 1] - pos[a, 1]


@kernel
def distance_to(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``distance-to(X)``: to a box's edge, :data:`NO_BOX` when none is seen."""
    if args[0] == BOX:
        _see_all(w, idx)
        vis_dist = w.vis_dist
        for r in range(idx.size):
            out[r] = vis_dist[idx[r]]
        return
    n = idx.size
    d = np.empty(2 * n)
    dx, dy = d[:n], d[n:]
    _deltas(w, idx, args[0], dx, dy)
    for r in range(n):
        out[r] = np.sqrt(dx[r] * dx[r] + dy[r] * dy[r])


@kernel
def direction_to(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``direction-to(X)``: bearing relative to the heading (0 when X is here)."""
    n = idx.size
    d = np.empty(2 * n)
    dx, dy = d[:n], d[n:]
    _deltas(w, idx, args[0], dx, dy)
    arctan2(dy, dx, out)
    heading = w.heading
    for r in range(n):
        here = dx[r] == 0.0 and dy[r] == 0.0
        out[r] = 0.0 if here else out[r] - heading[idx[r]]


@kernel
def can_see(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``i-can-see-a-box``."""
    _see_all(w, idx)
    vis_box = w.vis_box
    for r in range(idx.size):
        out[r] = 1.0 if vis_box[idx[r]] >= 0 else 0.0


@kernel
def attached(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``i-am-attached-to-a-box``."""
    held = w.attached
    for r in range(idx.size):
        out[r] = 1.0 if held[idx[r]] >= 0 else 0.0


@kernel
def forward(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``forward``: intend a step (the world moves agents in ``advance``)."""
    moving = w.moving
    for a in idx:
        moving[a] = True


@kernel
def rotate_left(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``rotate-left``."""
    heading = w.heading
    for a in idx:
        heading[a] = np.mod(heading[a] + _w.TURN, _w.TWO_PI)


@kernel
def rotate_right(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``rotate-right``."""
    heading = w.heading
    for a in idx:
        heading[a] = np.mod(heading[a] - _w.TURN, _w.TWO_PI)


@kernel
def grab(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``grab-box``: hold the visible box if it is within reach, stepping to its rim."""
    _see_all(w, idx)
    p, heading, held, box_pos, box_r, size = (
        w.pos, w.heading, w.attached, w.box_pos, w.box_r, w.size
    )  # fmt: skip
    vis_box, vis_dist, recheck = w.vis_box, w.vis_dist, w.recheck
    for a in idx:
        b = vis_box[a]
        if held[a] >= 0 or b < 0 or not vis_dist[a] <= _w.GRAB_RANGE:
            continue
        ax, ay = p[a, 0] - box_pos[b, 0], p[a, 1] - box_pos[b, 1]
        norm = np.sqrt(ax * ax + ay * ay)
        if norm > 0:
            scale = norm if norm >= 1e-12 else 1e-12
            ux, uy = ax / scale, ay / scale
        else:
            ux, uy = -np.cos(heading[a]), -np.sin(heading[a])
        p[a, 0] = clip(box_pos[b, 0] + ux * box_r[b], 0.0, size[0])
        p[a, 1] = clip(box_pos[b, 1] + uy * box_r[b], 0.0, size[1])
        held[a] = b
        recheck[a] = 0


@kernel
def release(w: Any, idx: Any, args: Any, pos: Any) -> None:
    """``release-box`` and ``release-box-and-finish``."""
    held, recheck = w.attached, w.recheck
    for a in idx:
        held[a] = -1
        recheck[a] = 0


# -- controllers: ``w`` is a controller layer's state (hitab.teams.kernels.LayerState) --------


@kernel
def someone_attached(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``someone-is-attached-to-a-box``: an agent under the controller holds a box."""
    held, leaves = w.base.attached, w.leaves
    for r in range(idx.size):
        i = idx[r]
        out[r] = 0.0
        for j in range(leaves.shape[1]):
            if held[leaves[i, j]] >= 0:
                out[r] = 1.0
                break


@kernel
def _needs_help(w: Any, idx: Any, out: Any, lacking: bool) -> None:
    """The teachers' ``_needs_help``: an agent under the controller holds a box that needs
    more agents than one subordinate commands (with ``lacking``, and that lacks holders)."""
    held, need, leaves = w.base.attached, w.base.box_need, w.leaves
    holders = np.zeros(need.size, np.int64)
    if lacking:
        for a in range(held.size):
            if held[a] >= 0:
                holders[held[a]] += 1
    per = leaves.shape[1] // w.subordinates.shape[1]
    for r in range(idx.size):
        i = idx[r]
        most = 0
        for j in range(leaves.shape[1]):
            b = held[leaves[i, j]]
            if b >= 0 and (not lacking or holders[b] < need[b]):
                most = max(most, need[b])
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
def _choose(w: Any, i: int, biggest: bool) -> tuple[int, float, float]:
    """The teachers' ``picked`` for controller ``i``: the attached agent closest to the
    centroid of its agents (among those on the largest box when ``biggest``; -1 if none), and
    the centroid."""
    pos, held, need, leaves = w.base.pos, w.base.attached, w.base.box_need, w.leaves
    m = leaves.shape[1]
    a0 = leaves[i, 0]
    cx, cy = pos[a0, 0], pos[a0, 1]
    for j in range(1, m):  # numpy sums this axis in order
        a = leaves[i, j]
        cx += pos[a, 0]
        cy += pos[a, 1]
    cx, cy = cx / m, cy / m
    top = 0
    if biggest:
        for j in range(m):
            b = held[leaves[i, j]]
            if b >= 0:
                top = max(top, need[b])
    best, score = -1, np.inf
    for j in range(m):
        a = leaves[i, j]
        b = held[a]
        if b < 0 or (biggest and need[b] != top):
            continue
        dx, dy = pos[a, 0] - cx, pos[a, 1] - cy
        gap = dx * dx + dy * dy
        if gap < score:
            best, score = a, gap
    if not np.isfinite(score):
        best = -1
    return best, cx, cy


@kernel
def _pick(w: Any, idx: Any, out: Any, biggest: bool) -> None:
    """The teachers' ``_pick``: the position of :func:`_choose`'s agent, else the centroid."""
    pos = w.base.pos
    for r in range(idx.size):
        best, cx, cy = _choose(w, idx[r], biggest)
        if best >= 0:
            out[r, 0], out[r, 1] = pos[best, 0], pos[best, 1]
        else:
            out[r, 0], out[r, 1] = cx, cy


@kernel
def enough_at_the_box(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``enough-at-the-box`` (the teachers' ``_enough``): ``args`` is the row of the ``done``
    flag and the controllers' level."""
    held, need, leaves = w.base.attached, w.base.box_need, w.leaves
    done = w.leaf_flags[args[0]]
    holders = np.zeros(need.size, np.int64)
    for a in range(held.size):
        if held[a] >= 0:
            holders[held[a]] += 1
    for r in range(idx.size):
        i = idx[r]
        best = _choose(w, i, args[1] >= 2)[0]
        box = held[best] if best >= 0 else -1
        out[r] = 0.0
        if box < 0:
            continue
        count = holders[box]
        for j in range(leaves.shape[1]):
            a = leaves[i, j]
            if done[a] and held[a] != box:
                count += 1
        out[r] = 1.0 if count >= need[box] else 0.0


@kernel
def someone_waited(w: Any, idx: Any, args: Any, out: Any) -> None:
    """``someone-waited``: an agent under the controller has held a box that lacks holders for
    ``args[0]`` steps."""
    waited, leaves = w.base.waited, w.leaves
    for r in range(idx.size):
        i = idx[r]
        out[r] = 0.0
        for j in range(leaves.shape[1]):
            if waited[leaves[i, j]] >= args[0]:
                out[r] = 1.0
                break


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
def advance(w: Any, step: Any, holders: Any, push: Any, pulling: Any) -> bool:
    """The movement of :meth:`Foraging.advance` (before deliveries), in place.

    ``step`` (n, 2), ``holders`` (boxes,), ``push`` (boxes, 2) and ``pulling`` (boxes,) are
    scratch. Sums run in agent order, as ``np.bincount`` adds its weights.

    Returns:
        whether a box may be delivered: one whose edge is within the delivery range of the
        deposit, with a margin, so that the exact test (numpy's, in ``_deliver``) can be skipped
        when this is False without changing what is delivered.
    """
    pos, heading, attached, moving, box_pos, box_r, box_need, size = (
        w.pos, w.heading, w.attached, w.moving, w.box_pos, w.box_r, w.box_need, w.size
    )  # fmt: skip
    waited, strained, leave, walkers = w.waited, w.strained, w.leave, w.pull == 1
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
    for a in range(n):  # the waits, and who lets go (Rules.leave)
        b = attached[a]
        if b < 0 or holders[b] >= box_need[b]:
            waited[a], strained[a] = 0, 0
            continue
        waited[a] += 1
        if moving[a]:
            strained[a] += 1
        if leave > 0 and strained[a] >= leave:
            attached[a] = -1  # its box lacked holders, so it stays put without this one
            waited[a], strained[a] = 0, 0
            w.recheck[a] = 0
    pulling[:] = 0  # the holders a box's step is the mean over
    for a in range(n):
        b = attached[a]
        if b >= 0:
            push[b, 0] += step[a, 0]
            push[b, 1] += step[a, 1]
            if moving[a] or not walkers:
                pulling[b] += 1
    if held:
        for b in range(box_r.size):  # push becomes each box's shift
            for c in range(2):
                shift = push[b, c] / max(pulling[b], 1) if holders[b] >= box_need[b] else 0.0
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
    gx, gy = w.deposit[0], w.deposit[1]
    for b in range(box_r.size):
        dx, dy = box_pos[b, 0] - gx, box_pos[b, 1] - gy
        if np.sqrt(dx * dx + dy * dy) - box_r[b] <= near:
            return True
    return False


@kernel
def advance_flat(state: Any, step: Any, holders: Any, push: Any, pulling: Any) -> bool:
    """:func:`advance` of the state given as a plain tuple (``tuple(compiled_state())``), which
    Numba's dispatcher types faster than the named tuple."""
    return advance(ForagingState(*state), step, holders, push, pulling)
