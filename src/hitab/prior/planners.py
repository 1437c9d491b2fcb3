"""The planners of cooperative target observation: K-means, hill-climbing, greedy assignment
(dissertation lines 366-418), as kernels over runs and subsets.

Each planning call plans every subset of every run: a subset's instance moves only its own
members' destinations and sees every other observer at its current position (line 366). The
instances are independent, so they are rows of one loop. The kernels are plain Python in the
subset Numba compiles (:mod:`hitab.prior._compiled`); the random numbers they use are drawn
beforehand from each run's :class:`numpy.random.Generator`, so a run is the same compiled or not.

Hill-climbing evaluates a candidate on the whole team with the lexicographic test of lines
378-397: more targets observed; else a smaller H = sum over observers of min over targets of f,
f(o, t) = min(R, d) when d >= R/2 and 0 when d < R/2; else a smaller G = sum over the observers
that observe nothing of the distance to the nearest unobserved target. A mutation moves one
observer, so the kernel updates the counts, f and G of that observer's row only (O(M) a
mutation; G in full only when the set of unobserved targets changes), which gives the same
decisions as evaluating the whole team afresh (:func:`quality` and :func:`better`, the
reference the tests compare it with).

Written here: no library does hill-climbing or K-means with frozen centres and a per-subset view
of the team, and calling one per subset and iteration would cost more than the search itself.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def quality(
    observers: FloatArray, targets: FloatArray, sensor_range: float
) -> tuple[int, float, float]:
    """The hill-climber's three measures of a whole team, computed afresh (lines 378-397).

    Args:
        observers: array of shape (n_observers, 2).
        targets: array of shape (n_targets, 2).
        sensor_range: the observation range R (a target is observed when d**2 <= R**2).

    Returns:
        ``(observed, H, G)``: targets within R of an observer; H; G (0 when every target is
        observed or every observer observes something).
    """
    d2 = ((observers[:, None, :] - targets[None, :, :]) ** 2).sum(-1)
    d = np.sqrt(d2)
    seen = d2 <= sensor_range**2
    observed = int(seen.any(axis=0).sum())
    f = np.where(d < sensor_range / 2, 0.0, np.minimum(sensor_range, d))
    h = float(f.min(axis=1).sum()) if targets.shape[0] else 0.0
    idle = ~seen.any(axis=1)
    unseen = ~seen.any(axis=0)
    g = float(d[np.ix_(idle, unseen)].min(axis=1).sum()) if idle.any() and unseen.any() else 0.0
    return observed, h, g


def better(child: tuple[int, float, float], parent: tuple[int, float, float]) -> bool:
    """The lexicographic acceptance of lines 378-397: more observed, else smaller H, else
    smaller G; a child equal on all three is rejected."""
    if child[0] != parent[0]:
        return child[0] > parent[0]
    if child[1] != parent[1]:
        return child[1] < parent[1]
    return child[2] < parent[2]


def hill_climb(
    obs: FloatArray,
    tgt: FloatArray,
    init: FloatArray,
    members: IntArray,
    draws: FloatArray,
    sensor_range: float,
    field: float,
    box_start: float,
    box_shrink: float,
    box_min: float,
    centre_on_candidate: bool,
    out: FloatArray,
) -> None:
    """Hill-climb every subset of every run, then assign the destinations greedily.

    f is non-decreasing in the distance, so an observer's term of H is f of its nearest
    target's distance, and its term of G the distance to its nearest unobserved target: the
    kernel keeps squared distances and takes one square root per term.

    Args:
        obs: the observers' positions, array of shape (runs, N, 2).
        tgt: the targets' positions, array of shape (runs, M, 2).
        init: the first candidate destinations, array of shape (runs, N, 2) (the observers'
            positions for plain hill-climbing, K-means' destinations for the combination).
        members: the observers of each subset, array of shape (subsets, size).
        draws: uniform numbers in [0, 1), array of shape (runs, subsets, iterations, 3): which
            member to move, then the new x and y within the mutation box.
        sensor_range: the observation range R (a target at distance d is observed when
            d**2 <= R**2).
        field: the field's width and height.
        box_start: the mutation box's first width, as a fraction of the field (1/2).
        box_shrink: the box's width is multiplied by this every iteration (0.99).
        box_min: the box's smallest width, as a fraction of the field (1/10).
        centre_on_candidate: centre the box on the moved observer's candidate destination
            (True) or on the observer's current position (False).
        out: where the destinations go, array of shape (runs, N, 2); rows of observers in no
            subset are left as they are.
    """
    runs, n, _ = obs.shape
    m = tgt.shape[1]
    n_sub, size = members.shape
    iters = draws.shape[2]
    r2 = sensor_range * sensor_range
    half = sensor_range / 2.0
    cand = np.empty((n, 2))
    d2 = np.empty((n, m))
    cnt = np.zeros(m, np.int64)
    nobs = np.zeros(n, np.int64)
    h = np.empty(n)
    row = np.empty(m)
    cnt_new = np.zeros(m, np.int64)
    used_o = np.zeros(size, np.bool_)
    used_d = np.zeros(size, np.bool_)
    for r in range(runs):
        for s in range(n_sub):
            for o in range(n):
                cand[o, 0] = obs[r, o, 0]
                cand[o, 1] = obs[r, o, 1]
            for c in range(size):
                k = members[s, c]
                cand[k, 0] = init[r, k, 0]
                cand[k, 1] = init[r, k, 1]
            for t in range(m):
                cnt[t] = 0
            for o in range(n):
                seen = 0
                near = math.inf
                for t in range(m):
                    q = (cand[o, 0] - tgt[r, t, 0]) ** 2 + (cand[o, 1] - tgt[r, t, 1]) ** 2
                    d2[o, t] = q
                    if q <= r2:
                        cnt[t] += 1
                        seen += 1
                    near = min(near, q)
                nobs[o] = seen
                dist = math.sqrt(near) if m > 0 else 0.0
                h[o] = 0.0 if dist < half else min(sensor_range, dist)
            observed = 0
            for t in range(m):
                if cnt[t] > 0:
                    observed += 1
            width = box_start * field
            for i in range(iters):
                w = max(width, box_min * field)
                width *= box_shrink
                k = members[s, min(int(draws[r, s, i, 0] * size), size - 1)]
                cx = cand[k, 0] if centre_on_candidate else obs[r, k, 0]
                cy = cand[k, 1] if centre_on_candidate else obs[r, k, 1]
                lo_x = max(0.0, cx - w / 2.0)
                lo_y = max(0.0, cy - w / 2.0)
                x = lo_x + draws[r, s, i, 1] * (min(field, cx + w / 2.0) - lo_x)
                y = lo_y + draws[r, s, i, 2] * (min(field, cy + w / 2.0) - lo_y)
                new_observed = observed
                zero_changed = False
                n_new = 0
                near = math.inf
                for t in range(m):
                    q = (x - tgt[r, t, 0]) ** 2 + (y - tgt[r, t, 1]) ** 2
                    row[t] = q
                    was = d2[k, t] <= r2
                    now = q <= r2
                    cnt_new[t] = cnt[t] + (1 if now else 0) - (1 if was else 0)
                    if now:
                        n_new += 1
                        if not was and cnt[t] == 0:
                            new_observed += 1
                            zero_changed = True
                    elif was and cnt[t] == 1:
                        new_observed -= 1
                        zero_changed = True
                    near = min(near, q)
                dist = math.sqrt(near) if m > 0 else 0.0
                h_new = 0.0 if dist < half else min(sensor_range, dist)
                accept = new_observed > observed
                if new_observed == observed:
                    if h_new < h[k]:
                        accept = True
                    elif h_new == h[k]:
                        g_old = 0.0
                        g_new = 0.0
                        if not zero_changed:
                            # The same targets are unobserved: only k's term of G can change.
                            near_old = math.inf
                            near_new = math.inf
                            for t in range(m):
                                if cnt[t] == 0:
                                    near_old = min(near_old, d2[k, t])
                                    near_new = min(near_new, row[t])
                            if nobs[k] == 0 and near_old < math.inf:
                                g_old = math.sqrt(near_old)
                            if n_new == 0 and near_new < math.inf:
                                g_new = math.sqrt(near_new)
                        else:
                            for o in range(n):
                                idle_old = nobs[o] == 0
                                idle_new = (n_new == 0) if o == k else idle_old
                                if not (idle_old or idle_new):
                                    continue
                                near_old = math.inf
                                near_new = math.inf
                                for t in range(m):
                                    if cnt[t] == 0:
                                        near_old = min(near_old, d2[o, t])
                                    if cnt_new[t] == 0:
                                        near_new = min(near_new, row[t] if o == k else d2[o, t])
                                if idle_old and near_old < math.inf:
                                    g_old += math.sqrt(near_old)
                                if idle_new and near_new < math.inf:
                                    g_new += math.sqrt(near_new)
                        accept = g_new < g_old
                if accept:
                    for t in range(m):
                        cnt[t] = cnt_new[t]
                        d2[k, t] = row[t]
                    nobs[k] = n_new
                    h[k] = h_new
                    observed = new_observed
                    cand[k, 0] = x
                    cand[k, 1] = y
            # Greedy assignment (lines 400-404): the closest (observer, destination) pair first.
            for c in range(size):
                used_o[c] = False
                used_d[c] = False
            for _ in range(size):
                best = math.inf
                bo = 0
                bd = 0
                for a in range(size):
                    if used_o[a]:
                        continue
                    oa = members[s, a]
                    for b in range(size):
                        if used_d[b]:
                            continue
                        db = members[s, b]
                        q = (obs[r, oa, 0] - cand[db, 0]) ** 2 + (obs[r, oa, 1] - cand[db, 1]) ** 2
                        if q < best:
                            best = q
                            bo = a
                            bd = b
                used_o[bo] = True
                used_d[bd] = True
                out[r, members[s, bo], 0] = cand[members[s, bd], 0]
                out[r, members[s, bo], 1] = cand[members[s, bd], 1]


def kmeans(
    obs: FloatArray,
    tgt: FloatArray,
    members: IntArray,
    step: float,
    tolerance: float,
    max_iterations: int,
    out: FloatArray,
) -> None:
    """K-means with subsets (lines 406-418): the targets are the points, the observers' positions
    the first centres; only the subset's centres move, each by ``step`` towards the mean of its
    targets, until no centre moves by ``tolerance`` or more (or ``max_iterations``).

    Args:
        obs: array of shape (runs, N, 2).
        tgt: array of shape (runs, M, 2).
        members: array of shape (subsets, size).
        step: the step size alpha of ``K <- (1 - alpha) K + alpha m``.
        tolerance: the convergence threshold on the largest move of an iteration.
        max_iterations: the most iterations of one instance.
        out: array of shape (runs, N, 2): each member's destination is its centre.
    """
    runs, n, _ = obs.shape
    m = tgt.shape[1]
    n_sub, size = members.shape
    cen = np.empty((n, 2))
    sx = np.empty(n)
    sy = np.empty(n)
    cn = np.empty(n, np.int64)
    for r in range(runs):
        for s in range(n_sub):
            for o in range(n):
                cen[o, 0] = obs[r, o, 0]
                cen[o, 1] = obs[r, o, 1]
            for _ in range(max_iterations):
                for o in range(n):
                    sx[o] = 0.0
                    sy[o] = 0.0
                    cn[o] = 0
                for t in range(m):
                    best = math.inf
                    j = 0
                    for o in range(n):
                        dist = (cen[o, 0] - tgt[r, t, 0]) ** 2 + (cen[o, 1] - tgt[r, t, 1]) ** 2
                        if dist < best:
                            best = dist
                            j = o
                    sx[j] += tgt[r, t, 0]
                    sy[j] += tgt[r, t, 1]
                    cn[j] += 1
                moved = 0.0
                for c in range(size):
                    k = members[s, c]
                    if cn[k] == 0:
                        continue
                    nx = (1.0 - step) * cen[k, 0] + step * sx[k] / cn[k]
                    ny = (1.0 - step) * cen[k, 1] + step * sy[k] / cn[k]
                    moved = max(moved, math.sqrt((nx - cen[k, 0]) ** 2 + (ny - cen[k, 1]) ** 2))
                    cen[k, 0] = nx
                    cen[k, 1] = ny
                if moved < tolerance:
                    break
            for c in range(size):
                k = members[s, c]
                out[r, k, 0] = cen[k, 0]
                out[r, k, 1] = cen[k, 1]


def count_observed(obs: FloatArray, tgt: FloatArray, sensor_range: float, out: IntArray) -> None:
    """Targets within ``sensor_range`` of at least one observer, each counted once (line 424).

    Args:
        obs: array of shape (runs, N, 2).
        tgt: array of shape (runs, M, 2).
        sensor_range: R (observed when d**2 <= R**2, as in :func:`hill_climb`).
        out: array of shape (runs,) the counts go to.
    """
    runs, n, _ = obs.shape
    m = tgt.shape[1]
    r2 = sensor_range * sensor_range
    for r in range(runs):
        total = 0
        for t in range(m):
            for o in range(n):
                if (obs[r, o, 0] - tgt[r, t, 0]) ** 2 + (obs[r, o, 1] - tgt[r, t, 1]) ** 2 <= r2:
                    total += 1
                    break
        out[r] = total


__all__ = ["better", "count_observed", "hill_climb", "kmeans", "quality"]
