"""Keepaway's compiled part: the players' ball-reach prediction, row by row.

:func:`reach` redoes, for one player (row) at a time, the arithmetic of
:func:`hitab.domains.keepaway.skills.reach_cycles` (turns while ``predictCommandTurnTowards``
asks, then full dashes in closed form), stopping at the first reachable cycle: the numpy form
evaluates every cycle of a chunk of the horizon for every row at once, this one only the
cycles up to the answer, which is what makes it cheaper (the prediction is most of a cycle's
cost: every player's own, and each keeper's view of his teammates', every cycle). The world
uses it when Numba can be used (:func:`hitab.runtime.jit.unavailable`), the numpy form
otherwise; the tests check that both give the same cycles. Written by hand for Numba (no
library predicts a soccer server player's reach).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hitab.runtime.jit import kernel

DIST_BACK = 2.5
"""``predictCommandToMoveToPos``' default (as :data:`hitab.domains.keepaway.skills.DIST_BACK`)."""


@kernel
def _turn_ratio(dist: float) -> float:
    if dist > 20.0:
        return 3.0
    if dist > 10.0:
        return 2.0
    return 0.9


@kernel
def reach(
    pos: Any,
    vel: Any,
    body: Any,
    rate: Any,
    path: Any,
    decay: float,
    kickable: float,
    max_power: float,
    inertia: float,
    max_moment: float,
    out: Any,
) -> None:
    """The first cycle each row can have the ball within kicking distance (horizon + 1 if
    none), written to ``out``.

    Args:
        pos: array of shape (n, 2), the players' positions.
        vel: array of shape (n, 2).
        body: array of shape (n,), body angles (radians).
        rate: array of shape (n,), dash power rates.
        path: array of shape (n, K + 1, 2), each row's ball prediction.
        decay: player_decay.
        kickable: the kickable area.
        max_power: the largest dash power.
        inertia: inertia_moment.
        max_moment: the largest turn moment, degrees.
        out: array of shape (n,) of intp, written.
    """
    n, k1 = path.shape[0], path.shape[1]
    d = decay
    powers = np.empty(k1 + 1)
    rolled = np.empty(k1 + 1)
    for j in range(k1 + 1):
        powers[j] = d ** float(j)
        rolled[j] = (1.0 - powers[j]) / (1.0 - d)
    for r in range(n):
        px, py = pos[r, 0], pos[r, 1]
        vx, vy = vel[r, 0], vel[r, 1]
        a = max_power * rate[r]
        c0, s0 = np.cos(body[r]), np.sin(body[r])
        v_along = vx * c0 + vy * s0
        speed = np.sqrt(vx * vx + vy * vy)
        found = k1
        for k in range(k1):
            fx, fy = path[r, k, 0] - px, path[r, k, 1] - py
            here = np.sqrt(fx * fx + fy * fy)
            if k == 0:
                if here < kickable:
                    found = 0
                    break
                continue
            bound = a * k / (1.0 - d) + 2.0 * speed / (1.0 - d)
            if here - kickable > bound:
                continue
            j4 = k if k < 4 else 4
            relx, rely = fx - vx * rolled[j4], fy - vy * rolled[j4]
            b = body[r]
            c, s = c0, s0
            turns = 0
            for t in range(4):
                if t:
                    c, s = np.cos(b), np.sin(b)
                along = relx * c + rely * s
                across = c * rely - s * relx
                behind = along < 0 and along * along + across * across > DIST_BACK * DIST_BACK
                if not (abs(across) > _turn_ratio(here) * kickable or behind):
                    break
                sp = speed * d**t
                off = np.degrees(np.arctan2(across, along))
                moment = off * (1.0 + inertia * sp)
                if moment > max_moment:
                    moment = max_moment
                elif moment < -max_moment:
                    moment = -max_moment
                b += np.radians(moment) / (1.0 + inertia * sp)
                turns += 1
            if k < turns:
                continue
            if turns:
                v0 = powers[turns] * (vx * np.cos(b) + vy * np.sin(b))
                gx, gy = fx - vx * rolled[turns], fy - vy * rolled[turns]
                gap = np.sqrt(gx * gx + gy * gy)
            else:
                v0 = v_along
                gap = here
            m = k - turns
            covered = a * (m - d * rolled[m]) / (1.0 - d) + v0 * rolled[m]
            if covered >= gap - kickable:
                found = k
                break
        out[r] = found


@kernel
def collide(pos: Any, vel: Any, sizes: Any, u: Any, eps: float, loops: int) -> Any:
    """:func:`hitab.domains.keepaway.physics.collide` field by field, in place: the same pairs
    in the same order (so the same sums), the same line for coinciding objects.

    Args:
        pos: array of shape (F, k, 2), moved in place.
        vel: array of shape (F, k, 2), multiplied by -0.1 in place where an object collided.
        sizes: array of shape (k,), the radii.
        u: array of shape (F, k (k - 1) / 2), uniforms for the lines of coinciding pairs.
        eps: the server's EPS.
        loops: the most push-apart passes.

    Returns:
        which objects collided, array of shape (F, k) of bool.
    """
    n, k = pos.shape[0], pos.shape[1]
    collided = np.zeros((n, k), dtype=np.bool_)
    total = np.empty((k, 2))
    count = np.empty(k)
    for f in range(n):
        for _ in range(loops):
            total[:, :] = 0.0
            count[:] = 0.0
            q = 0
            hit_any = False
            for i in range(k - 1):
                for j in range(i + 1, k):
                    gx, gy = pos[f, i, 0] - pos[f, j, 0], pos[f, i, 1] - pos[f, j, 1]
                    reach = (sizes[i] + sizes[j]) ** 2
                    if gx * gx + gy * gy < reach:
                        hit_any = True
                        mx, my = (
                            (pos[f, i, 0] + pos[f, j, 0]) / 2.0,
                            (pos[f, i, 1] + pos[f, j, 1]) / 2.0,
                        )
                        r = np.sqrt(gx * gx + gy * gy)
                        if r < eps:
                            a = (2.0 * u[f, q] - 1.0) * np.pi
                            ux, uy = np.cos(a), np.sin(a)
                        else:
                            d = r if r > eps else eps
                            ux, uy = gx / d, gy / d
                        part = (sizes[i] + sizes[j]) / 2.0 + eps
                        ox, oy = ux * part, uy * part
                        total[i, 0] += mx + ox
                        total[i, 1] += my + oy
                        total[j, 0] += mx - ox
                        total[j, 1] += my - oy
                        count[i] += 1.0
                        count[j] += 1.0
                    q += 1
            if not hit_any:
                break
            for i in range(k):
                if count[i] > 0:
                    pos[f, i, 0] = total[i, 0] / count[i]
                    pos[f, i, 1] = total[i, 1] / count[i]
                    collided[f, i] = True
        for i in range(k):
            if collided[f, i]:
                vel[f, i, 0] *= -0.1
                vel[f, i, 1] *= -0.1
    return collided


@kernel
def open_points(players: Any, own: Any, start: Any, grid: Any, cone: float, out: Any) -> None:
    """:func:`hitab.domains.keepaway.support.get_open`'s choice of a grid point, row by row:
    the least congested point (the sum of 1 / distance to the other players) whose pass line
    from ``start`` has no taker in the cone; -1 when every point is blocked. The same
    arithmetic in the same order as the numpy form (the congestion summed over all five
    players, then the row's own share taken away).

    Args:
        players: array of shape (n, 5, 2), where each row's agent sees the players.
        own: array of shape (n,), each row's own slot.
        start: array of shape (n, 2), where the pass would come from.
        grid: array of shape (P, 2), the candidate points.
        cone: the cone's half-width per metre.
        out: array of shape (n,) of intp, written: the chosen point's index or -1.
    """
    n, k = players.shape[0], players.shape[1]
    for r in range(n):
        best, best_c = -1, np.inf
        sx, sy = start[r, 0], start[r, 1]
        for g in range(grid.shape[0]):
            ex, ey = grid[g, 0], grid[g, 1]
            segx, segy = ex - sx, ey - sy
            length2 = segx * segx + segy * segy
            if length2 < 1e-12:
                length2 = 1e-12
            blocked = False
            for t_ in range(3, k):
                relx, rely = players[r, t_, 0] - sx, players[r, t_, 1] - sy
                t = (relx * segx + rely * segy) / length2
                onx, ony = sx + t * segx, sy + t * segy
                px, py = players[r, t_, 0] - onx, players[r, t_, 1] - ony
                perp = np.sqrt(px * px + py * py)
                ax, ay = onx - sx, ony - sy
                along = np.sqrt(ax * ax + ay * ay)
                dist = np.sqrt(relx * relx + rely * rely)
                if perp < cone * along and t >= 0 and t <= 1 and dist < np.sqrt(length2):
                    blocked = True
            if blocked:
                continue
            total = 0.0
            mine = 0.0
            for j in range(k):
                dx, dy = players[r, j, 0] - ex, players[r, j, 1] - ey
                gap = np.sqrt(dx * dx + dy * dy)
                share = 1.0 / (gap if gap > 1e-12 else 1e-12) if gap > 0 else 0.0
                total += share
                if j == own[r]:
                    mine = share
            c = total - mine
            if c < best_c:
                best, best_c = g, c
        out[r] = best
