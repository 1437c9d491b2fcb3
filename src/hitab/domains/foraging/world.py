"""Box foraging (dissertation section 7.4): agents find circular boxes and pull them home.

An obstacle-free rectangular field (200 x 200 units by default) has a *deposit* at its centre and
a fixed number of circular boxes. A box needs :attr:`Foraging.box_need` agents holding it before it
moves (the experiments use 5, 25 and 125; training scenes also use boxes that one agent can
pull). Agents move :data:`SPEED` (0.1) units per step and turn :data:`TURN` radians per step.

Semantics (the dissertation leaves these open; they are the choices of this implementation):

- **Seeing and grabbing.** Distances to a box are measured to its edge. An agent sees a box
  within :data:`VISION` (10) units; *the visible box* is the nearest one it sees (the box it holds,
  if it holds one). ``grab-box`` takes hold of the visible box if it is within :data:`GRAB_RANGE`
  (5) units: the agent steps to the box's rim and holds on.
- **Pulling.** A box whose holders number at least its need moves by the mean of its holders'
  intended steps (``forward`` intends :data:`SPEED` along the heading, turning intends nothing);
  its holders move with it. A box with too few holders does not move, and neither do its holders
  (they wait for help), though they can turn. Free agents move by their intended step. Nothing
  collides; agents and boxes stay inside the field, and an agent that walks into the field's
  edge bounces off it (its heading is mirrored).
- **The open rules** (:class:`~hitab.domains.foraging.rules.Rules`, the world's ``rules``): the
  boxes' radii (``0.6 sqrt(k)`` by default), whether a holder of a box that lacks holders lets
  go after trying to walk for a while (never, by default), and whether a box with its holders
  moves by the mean of every holder's step or of the stepping holders' only (every holder's, by
  default). The world counts, per agent, the steps of the current wait (:attr:`Foraging.waited`)
  and those of them on which it tried to walk (:attr:`Foraging.strained`).
- **Delivering.** A box whose edge comes within :data:`DELIVERY_RANGE` of the deposit is
  collected: it disappears, its holders let go, and a new box with the same need appears at a
  uniformly random place (at least :data:`SPAWN_CLEARANCE` from the deposit) drawn from the
  world's generator.
- **Flags.** Basic behaviors cannot raise flags in this implementation of HiTAB (a flag belongs
  to an automaton instance). ``release-box`` and ``release-box-and-finish`` are one-shot actions
  that let go of the box; an automaton that uses them raises ``done`` or ``finished`` by moving to
  a flag state of that name next (``Done`` is the flag state ``done`` itself). Controllers read the
  ``finished`` flag of their subordinates' current behavior as the statistic
  ``someone-is-finished``.

Features: ``distance-to(X)`` and ``direction-to(X)`` (bearing relative to the heading, radians,
toroidal) for the targets ``box`` (the visible box; :data:`NO_BOX` and bearing 0 when none is
seen), ``deposit`` and ``from-controller``; ``i-can-see-a-box``; ``i-am-attached-to-a-box``.
The built-in ``done`` is the dissertation's *Done* feature.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from hitab.domains.foraging.rules import ROOT_FACTORS, Rules
from hitab.errors import HitabError
from hitab.model.automaton import Vocabulary
from hitab.model.behaviors import FunctionBehavior, TargetSpec
from hitab.model.compiled import CompiledBehavior, CompiledFeature
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.world import SUPERIOR_TARGET, Drawing, World
from hitab.runtime.jit import unavailable

SPEED = 0.1
"""Units an agent moves per step of ``forward`` (the dissertation's figure)."""
TURN = math.pi / 16
"""Radians turned per step of ``rotate-left`` or ``rotate-right``."""
VISION = 10.0
"""An agent sees a box whose edge is within this distance."""
GRAB_RANGE = 5.0
"""An agent can grab a box whose edge is within this distance."""
DELIVERY_RANGE = 3.0
"""A box whose edge comes this close to the deposit is collected."""
SPAWN_CLEARANCE = 20.0
"""New boxes appear with their edge at least this far from the deposit."""
BOX_RADIUS_PER_ROOT_NEED = ROOT_FACTORS["0.6sqrt"]
"""By default a box needing ``k`` agents has radius ``0.6 * sqrt(k)`` (1.3, 3.0 and 6.7 for 5,
25, 125; the other radii are options of :class:`~hitab.domains.foraging.rules.Rules`)."""
NO_BOX = 350.0
"""``distance-to(box)`` when no box is visible (beyond any distance in the field)."""
TWO_PI = 2.0 * math.pi

BOX = "box"
DEPOSIT = "deposit"


def box_radius(need: NDArray[np.int64] | int, rules: Rules | None = None) -> FloatArray:
    """Radius of boxes needing ``need`` agents under ``rules`` (default: the default rules):
    array of the same shape."""
    return (rules or Rules()).box_radius(need)


class Foraging(World):
    """The box-foraging field (see the module docstring).

    Args:
        n_agents: number of agents.
        seed: seed of the world's generator (agents' and boxes' placement, new boxes).
        size: width and height of the field.
        boxes: the need of each box (how many agents must hold it before it moves).
        rules: the world rules the text leaves open (default: :class:`Rules`'s defaults).

    Attributes:
        pos: array of shape (n_agents, 2), positions.
        heading: array of shape (n_agents,), radians in [0, 2 pi).
        attached: array of shape (n_agents,), index of the box held, -1 if none.
        moving: array of shape (n_agents,), whether the agent intends to step forward this step.
        box_pos: array of shape (n_boxes, 2), box centres.
        box_need: array of shape (n_boxes,), agents needed to move each box.
        box_r: array of shape (n_boxes,), box radii.
        deposit: array of shape (2,), the deposit location (the centre of the field).
        collected: boxes delivered so far.
        collected_by_need: boxes delivered so far, by need.
        rules: the open world rules.
        waited: array of shape (n_agents,), the steps each agent has held a box that lacks
            holders, since it grabbed it or the box last had its holders (0 when not waiting).
        strained: array of shape (n_agents,), the steps of that wait on which it tried to walk.
    """

    name: ClassVar[str] = "foraging"
    drawing: ClassVar[Drawing] = Drawing(agent_size=1.5, draggable="box")
    n_uniforms: ClassVar[int] = 0  # no behavior of this world is random

    def __init__(
        self,
        n_agents: int,
        seed: int | None = 0,
        *,
        size: tuple[float, float] = (200.0, 200.0),
        boxes: Sequence[int] = (5,) * 10,
        rules: Rules | None = None,
    ) -> None:
        super().__init__(n_agents, seed)
        self.rules = rules or Rules()
        width, height = (float(s) for s in size)
        need = np.asarray(list(boxes), dtype=np.int64)
        if need.ndim != 1 or need.size == 0 or need.min() < 1:
            raise HitabError(f"boxes must be a non-empty list of needs >= 1, got {list(boxes)}")
        r_max = float(self.rules.box_radius(int(need.max())))
        clearance = SPAWN_CLEARANCE + r_max
        if min(width, height) < 2 * (clearance + r_max) + 1:
            raise HitabError(
                f"the field {width} x {height} is too small for boxes of radius {r_max:.1f}, "
                f"expected both sides >= {2 * (clearance + r_max) + 1:.0f}"
            )
        self.size: FloatArray = np.array([width, height])
        self.deposit: FloatArray = self.size / 2
        self.pos: FloatArray = self.rng.uniform(0.0, 1.0, size=(self.n_agents, 2)) * self.size
        self.heading: FloatArray = self.rng.uniform(0.0, TWO_PI, size=self.n_agents)
        self.attached: IntArray = np.full(self.n_agents, -1, dtype=np.intp)
        self.moving: NDArray[np.bool_] = np.zeros(self.n_agents, dtype=bool)
        self.box_need: NDArray[np.int64] = need
        self.box_r: FloatArray = self.rules.box_radius(need)
        self.box_pos: FloatArray = np.zeros((need.size, 2))
        for b in range(need.size):
            self.box_pos[b] = self._spawn_point(float(self.box_r[b]))
        self.collected = 0
        self.collected_by_need: dict[int, int] = {int(k): 0 for k in np.unique(need)}
        self.waited = np.zeros(self.n_agents, dtype=np.int64)
        self.strained = np.zeros(self.n_agents, dtype=np.int64)
        self._recheck = np.zeros(self.n_agents, dtype=np.int64)  # step to recompute each agent
        self._vis_box = np.full(self.n_agents, -1, dtype=np.intp)
        self._vis_dist = np.full(self.n_agents, NO_BOX)
        self._scratch = (
            np.zeros((self.n_agents, 2)),
            np.zeros(need.size, np.int64),
            np.zeros((need.size, 2)),
            np.zeros(need.size, np.int64),
        )

    # -- geometry ----------------------------------------------------------------------------

    def _spawn_point(self, r: float) -> FloatArray:
        """A uniformly random box centre inside the field, clear of the deposit."""
        while True:
            p = self.rng.uniform(0.0, 1.0, size=2) * (self.size - 2 * r) + r
            if np.hypot(*(p - self.deposit)) - r >= SPAWN_CLEARANCE:
                return np.asarray(p, dtype=np.float64)

    def _vision(self, idx: IntArray | None = None) -> tuple[IntArray, FloatArray]:
        """The visible box of agents ``idx`` (default: all) and its edge distance, as of now.

        Only the rows asked for are brought up to date, and of those only the agents that may
        see a box: an agent whose nearest box edge is ``D > VISION`` away cannot see one for the
        next ``(D - VISION) / (2 * SPEED)`` steps (agents and boxes move at most :data:`SPEED`
        per step), so it is rechecked only then. New boxes, moved things and grabs recheck
        everyone affected at once. An agent not asked for stays due and is computed when it is
        next asked for, so every row read is computed exactly as a full recomputation would.

        Returns:
            box indices of shape (n_agents,), -1 where none is visible, and edge distances of
            shape (n_agents,), :data:`NO_BOX` where none is visible; only the rows of ``idx``
            are current.
        """
        if idx is None:
            idx = np.arange(self.n_agents)
        due = idx[self._recheck[idx] <= self.t]
        if due.size == 0:
            return self._vis_box, self._vis_dist
        holding = self.attached[due] >= 0
        held = due[holding]  # a holder sees the box it holds: one distance each
        if held.size:
            b = self.attached[held]
            dx = self.pos[:, 0].take(held) - self.box_pos[:, 0].take(b)
            dy = self.pos[:, 1].take(held) - self.box_pos[:, 1].take(b)
            self._vis_box[held] = b
            self._vis_dist[held] = np.maximum(np.sqrt(dx * dx + dy * dy) - self.box_r[b], 0.0)
            self._recheck[held] = self.t + 1
        free = due[~holding]
        if free.size:
            pos = self.pos.take(free, axis=0)  # take: far cheaper than pos[free]
            dx2 = pos[:, 0:1] - self.box_pos[None, :, 0]
            dy2 = pos[:, 1:2] - self.box_pos[None, :, 1]
            edge = np.sqrt(dx2 * dx2 + dy2 * dy2) - self.box_r[None, :]
            nearest = edge.argmin(axis=1)
            gap = edge.min(axis=1)  # the value at nearest
            dist = np.maximum(gap, 0.0)
            seen = dist <= VISION
            self._vis_box[free] = np.where(seen, nearest, -1)
            self._vis_dist[free] = np.where(seen, dist, NO_BOX)
            safe = np.floor((gap - VISION) / (2 * SPEED) - 1e-9).astype(np.int64)
            self._recheck[free] = self.t + np.where(seen, 1, np.maximum(safe, 1))
        return self._vis_box, self._vis_dist

    def waiting(self) -> NDArray[np.bool_]:
        """Whether each agent holds a box that has fewer holders than it needs (shape (n,))."""
        held = self.attached >= 0
        holders = np.bincount(self.attached[held], minlength=self.box_need.size)
        box = np.maximum(self.attached, 0)
        return np.asarray(held & (holders[box] < self.box_need[box]))

    def _invalidate(self, agents: IntArray | None = None) -> None:
        """Recompute the vision of ``agents`` (default: everyone) when it is next needed."""
        if agents is None:
            self._recheck[:] = 0
        else:
            self._recheck[agents] = 0

    def compiled_state(self) -> tuple[Any, ...]:
        """The arrays the compiled forms (:mod:`hitab.domains.foraging.kernels`) use."""
        return kernels.ForagingState(
            self.pos, self.heading, self.attached, self.moving, self.box_pos, self.box_r,
            self.box_need, self.size, self.deposit, self.superior_target, self._recheck,
            self._vis_box, self._vis_dist, self.t, self.waited, self.strained, self.rules.leave,
            self.rules.pull_code,
        )  # fmt: skip

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        if target == DEPOSIT:
            return np.broadcast_to(self.deposit, (len(idx), 2)).copy()
        if target == BOX:
            box = self._vision(idx)[0][idx]
            out = self.pos.take(idx, axis=0)  # no box seen: the agent itself
            seen = box >= 0
            out[seen] = self.box_pos[box[seen]]
            return out
        if target == SUPERIOR_TARGET:
            return self.superior_target.take(idx, axis=0)
        raise HitabError(
            f"world 'foraging' has no target {target!r}, expected {BOX}, {DEPOSIT} or "
            f"{SUPERIOR_TARGET}"
        )

    def place(self, kind: str, index: int, x: float, y: float) -> None:
        """Move an agent (``kind="agent"``) or a box (``kind="box"``) to ``(x, y)``.

        A moved agent lets go of its box; a moved box is let go by its holders.
        """
        p = np.clip(np.array([x, y], dtype=np.float64), 0.0, self.size)
        if kind == "agent":
            if not 0 <= index < self.n_agents:
                raise HitabError(f"agent index must be in [0, {self.n_agents}), got {index}")
            self.pos[index] = p
            self.attached[index] = -1
        elif kind == "box":
            if not 0 <= index < len(self.box_need):
                raise HitabError(f"box index must be in [0, {len(self.box_need)}), got {index}")
            r = self.box_r[index]
            self.box_pos[index] = np.clip(p, r, self.size - r)
            self.attached[self.attached == index] = -1
        else:
            raise HitabError(f"world 'foraging' can move agents and boxes, not {kind}s")
        self._invalidate()

    # -- physics -----------------------------------------------------------------------------

    def advance(self) -> None:
        if unavailable() is None:  # the same arithmetic compiled (tests compare the two)
            if kernels.advance_flat(tuple(self.compiled_state()), *self._scratch):
                self._deliver()  # the kernel's test has a margin: this one decides
        else:
            self._move()
            self._deliver()
        self.t += 1

    def _move(self) -> None:
        """The movement of a step (waiting, letting go, pulling, edges), with numpy."""
        step = np.zeros((self.n_agents, 2))
        mv = self.moving.nonzero()[0]  # trigonometry only for the agents stepping forward
        if mv.size:
            h = self.heading[mv]
            step[mv, 0] = SPEED * np.cos(h)
            step[mv, 1] = SPEED * np.sin(h)
        held = (self.attached >= 0).nonzero()[0]  # indices: cheaper than a mask on 2-d rows
        n_boxes = len(self.box_need)
        # Every wait ends unless it goes on below (the holders of boxes that lack holders).
        waited, strained = self.waited.take(held), self.strained.take(held)
        self.waited[:] = 0
        self.strained[:] = 0
        if held.size:
            boxes = self.attached[held]
            holders = np.bincount(boxes, minlength=n_boxes)
            movable = holders >= self.box_need
            lacking = ~movable.take(boxes)
            wait = held[lacking]
            self.waited[wait] = waited[lacking] + 1
            self.strained[wait] = strained[lacking] + self.moving.take(wait)
            leave = self.rules.leave
            if leave:  # a waiting holder that tried to walk long enough lets go, and walks
                gone = wait[self.strained.take(wait) >= leave]
                if gone.size:
                    self.attached[gone] = -1
                    self.waited[gone] = 0
                    self.strained[gone] = 0
                    self._invalidate(gone)
                    keep = self.attached.take(held) >= 0
                    held, boxes = held[keep], boxes[keep]
            pulling = holders
            if self.rules.pull == "walkers":
                pulling = np.bincount(boxes, self.moving.take(held), minlength=n_boxes)
            push = np.stack(
                [
                    np.bincount(boxes, step[held, 0], minlength=n_boxes),
                    np.bincount(boxes, step[held, 1], minlength=n_boxes),
                ],
                axis=1,
            )
            shift = np.where(movable[:, None], push / np.maximum(pulling, 1)[:, None], 0.0)
            r = self.box_r[:, None]
            # np.minimum(np.maximum(...)) is np.clip without its dispatch overhead.
            new_pos = np.minimum(np.maximum(self.box_pos + shift, r), self.size - r)
            shift = new_pos - self.box_pos
            self.box_pos = new_pos
            step[held] = shift.take(boxes, axis=0)  # holders move with their box (or wait)
        moved = self.pos + step
        self.pos = np.minimum(np.maximum(moved, 0.0), self.size)
        # An agent walking into the field's edge bounces off it (its heading is mirrored), so
        # random walkers do not pile up along the edges.
        hit = moved != self.pos
        if np.count_nonzero(hit):
            h = self.heading
            h = np.where(hit[:, 0], np.pi - h, h)
            h = np.where(hit[:, 1], -h, h)
            self.heading = np.mod(h, TWO_PI)
        self.moving[:] = False

    def _deliver(self) -> None:
        gap = np.hypot(*(self.box_pos - self.deposit).T) - self.box_r
        for b in np.flatnonzero(gap <= DELIVERY_RANGE):
            self.collected += 1
            need = int(self.box_need[b])
            self.collected_by_need[need] = self.collected_by_need.get(need, 0) + 1
            self.attached[self.attached == b] = -1
            self.box_pos[b] = self._spawn_point(float(self.box_r[b]))
            self._invalidate()  # a box appeared somewhere: anyone may see it

    def snapshot(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "size": self.size.tolist(),
            "deposit": self.deposit.tolist(),
            "collected": self.collected,
            "collected_by_need": {str(k): v for k, v in sorted(self.collected_by_need.items())},
            "agents": {
                "x": self.pos[:, 0].tolist(),
                "y": self.pos[:, 1].tolist(),
                "heading": self.heading.tolist(),
                "attached": self.attached.tolist(),
            },
            "boxes": {
                "x": self.box_pos[:, 0].tolist(),
                "y": self.box_pos[:, 1].tolist(),
                "need": self.box_need.tolist(),
                "radius": self.box_r.tolist(),
            },
        }

    def scene(self) -> dict[str, Any]:
        w, h = self.size.tolist()
        return {
            "t": self.t,
            "bounds": [0.0, 0.0, w, h],
            "agents": {
                "x": self.pos[:, 0].tolist(),
                "y": self.pos[:, 1].tolist(),
                "heading": self.heading.tolist(),
            },
            "objects": [
                {"x": x, "y": y, "r": r, "label": str(n)}
                for (x, y), r, n in zip(
                    self.box_pos.tolist(), self.box_r.tolist(), self.box_need.tolist(), strict=True
                )
            ],
            "targets": {DEPOSIT: self.deposit.tolist()},
            "caption": f"boxes collected: {self.collected}",
        }


def _fw(w: World) -> Foraging:
    if not isinstance(w, Foraging):
        raise HitabError(f"a foraging feature or behavior was run on world {w.name!r}")
    return w


def _target_delta(w: Foraging, idx: IntArray, target: str) -> FloatArray:
    if target == DEPOSIT:  # as resolve(), without building the repeated rows
        out: FloatArray = w.deposit - w.pos.take(idx, axis=0)
        return out
    return w.resolve(target, idx) - w.pos.take(idx, axis=0)


def _distance_to(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w = _fw(world)
    if args[0] == BOX:
        return w._vision(idx)[1].take(idx)
    d = _target_delta(w, idx, args[0])
    return np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)


def _direction_to(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    w = _fw(world)
    d = _target_delta(w, idx, args[0])
    bearing = np.arctan2(d[:, 1], d[:, 0]) - w.heading[idx]
    here = (d[:, 0] == 0.0) & (d[:, 1] == 0.0)  # nothing to face (e.g. no box seen): ahead
    return np.where(here, 0.0, bearing)  # the toroidal domain wraps it into [0, 2 pi)


def _can_see(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return (_fw(world)._vision(idx)[0][idx] >= 0).astype(np.float64)


def _attached(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return (_fw(world).attached[idx] >= 0).astype(np.float64)


def _forward(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
    _fw(world).moving[idx] = True


def _rotate_left(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
    w = _fw(world)
    w.heading[idx] = np.mod(w.heading[idx] + TURN, TWO_PI)


def _rotate_right(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
    w = _fw(world)
    w.heading[idx] = np.mod(w.heading[idx] - TURN, TWO_PI)


def _grab(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
    w = _fw(world)
    box, dist = w._vision(idx)
    ok = (w.attached[idx] < 0) & (box[idx] >= 0) & (dist[idx] <= GRAB_RANGE)
    who = idx[ok]
    if who.size == 0:
        return
    b = box[who]
    away = w.pos[who] - w.box_pos[b]
    norm = np.sqrt(away[:, 0] ** 2 + away[:, 1] ** 2)
    ahead = np.stack([np.cos(w.heading[who]), np.sin(w.heading[who])], axis=1)
    unit = np.where((norm > 0)[:, None], away / np.maximum(norm, 1e-12)[:, None], -ahead)
    w.pos[who] = np.clip(w.box_pos[b] + unit * w.box_r[b][:, None], 0.0, w.size)
    w.attached[who] = b
    w._invalidate(who)


def _release(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
    w = _fw(world)
    w.attached[idx] = -1
    w._invalidate(idx)


# The compiled forms read this module's constants, so they are imported once those exist.
from hitab.domains.foraging import kernels  # noqa: E402

_k = kernels

Foraging.VOCABULARY = Vocabulary.build(
    features=[
        FeatureSpec(
            "distance-to",
            Domain.continuous(0.0, NO_BOX),
            _distance_to,
            ("X",),
            "distance to X (to the edge of a box); 350 when X is the box and none is seen",
            CompiledFeature(_k.distance_to),
        ),
        FeatureSpec(
            "direction-to",
            Domain.toroidal(TWO_PI),
            _direction_to,
            ("X",),
            "bearing of X relative to the heading, radians (counter-clockwise)",
            CompiledFeature(_k.direction_to),
        ),
        FeatureSpec(
            "i-can-see-a-box",
            Domain.boolean(),
            _can_see,
            (),
            "a box is within 10 units",
            CompiledFeature(_k.can_see),
        ),
        FeatureSpec(
            "i-am-attached-to-a-box",
            Domain.boolean(),
            _attached,
            (),
            "I am holding a box",
            CompiledFeature(_k.attached),
        ),
    ],
    behaviors=[
        FunctionBehavior(
            "forward",
            _forward,
            doc="step 0.1 units along the heading",
            compiled=CompiledBehavior(_k.forward),
        ),
        FunctionBehavior(
            "rotate-left",
            _rotate_left,
            doc="turn left in place",
            compiled=CompiledBehavior(_k.rotate_left),
        ),
        FunctionBehavior(
            "rotate-right",
            _rotate_right,
            doc="turn right in place",
            compiled=CompiledBehavior(_k.rotate_right),
        ),
        FunctionBehavior(
            "grab-box",
            _grab,
            one_shot=True,
            doc="take hold of the visible box if within 5",
            compiled=CompiledBehavior(_k.grab),
        ),
        FunctionBehavior(
            "release-box",
            _release,
            one_shot=True,
            doc="let go of the box",
            compiled=CompiledBehavior(_k.release),
        ),
        FunctionBehavior(
            "release-box-and-finish",
            _release,
            one_shot=True,
            doc="let go of the box (the automaton then raises finished)",
            compiled=CompiledBehavior(_k.release),
        ),
    ],
    targets=[
        TargetSpec(BOX, "the visible box (the one held, if any)"),
        TargetSpec(DEPOSIT, "the deposit at the centre of the field"),
        TargetSpec(SUPERIOR_TARGET, "the point this agent's controller points it to"),
    ],
)
