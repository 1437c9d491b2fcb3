"""Testbed: a small torus world that exercises every part of the model.

Agents move on a 20 x 20 torus. There are two targets, ``home`` (fixed at the centre) and
``beacon`` (circling the centre). The features cover every kind: ``distance-to(X)``
(continuous), ``direction-to(X)`` and ``heading`` (toroidal), ``zone`` (categorical: the quadrant
around home), ``near(X)`` (boolean) and ``energy`` (continuous, an internal variable). The behaviors
cover parameters (``goto(X)``, ``flee(X)``), randomness (``wander``), one-shot actions (``jump``)
and start/stop hooks (``goto`` counts how often it was started and stopped, which shows up in the
snapshot, so trajectory comparisons see hook calls too).

It is the world of the core tests and benchmarks; real worlds live beside it.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from hitab.errors import HitabError
from hitab.model.automaton import Vocabulary
from hitab.model.behaviors import FunctionBehavior, TargetSpec
from hitab.model.compiled import CompiledBehavior, CompiledFeature, Kernel
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.world import SUPERIOR_TARGET, Drawing, World

SIZE = 20.0
TWO_PI = 2.0 * np.pi
SPEED = 0.3
TURN = 0.3
HOME = np.array([SIZE / 2, SIZE / 2])


def _torus_delta(a: FloatArray, b: FloatArray) -> FloatArray:
    """Shortest displacement from ``a`` to ``b`` on the torus, shape (n, 2)."""
    d = b - a
    return (d + SIZE / 2) % SIZE - SIZE / 2


class Testbed(World):
    """The core test world (see module docstring).

    Attributes:
        pos: array of shape (n_agents, 2), positions.
        heading: array of shape (n_agents,), radians in [0, 2 pi).
        energy: array of shape (n_agents,), in [0, 1].
        vel: array of shape (n_agents, 2), this step's movement intent (applied by ``advance``).
        starts, stops, jumps: array of shape (n_agents,), hook and one-shot counters.
        beacon: array of shape (2,), the beacon's position.
    """

    __test__ = False  # not a pytest test class, despite the name
    name: ClassVar[str] = "testbed"
    drawing: ClassVar[Drawing] = Drawing(agent_size=0.6)
    n_uniforms: ClassVar[int] = 1

    def __init__(self, n_agents: int, seed: int | None = 0) -> None:
        super().__init__(n_agents, seed)
        self.pos = self.rng.uniform(0, SIZE, size=(self.n_agents, 2))
        self.heading = self.rng.uniform(0, TWO_PI, size=self.n_agents)
        self.energy = self.rng.uniform(0.3, 1.0, size=self.n_agents)
        self.vel = np.zeros((self.n_agents, 2))
        self.starts = np.zeros(self.n_agents, dtype=np.int64)
        self.stops = np.zeros(self.n_agents, dtype=np.int64)
        self.jumps = np.zeros(self.n_agents, dtype=np.int64)
        self.beacon_angle = 0.0
        self.beacon = HOME + np.array([6.0, 0.0])

    def compiled_state(self) -> tuple[Any, ...]:
        """The arrays the compiled forms (:mod:`hitab.domains.testbed.kernels`) use."""
        return kernels.TestbedState(
            self.pos, self.heading, self.energy, self.vel, self.starts, self.stops, self.jumps,
            self.beacon, self.superior_target, self.step_uniforms,
        )  # fmt: skip

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        if target == "home":
            return np.broadcast_to(HOME, (len(idx), 2)).copy()
        if target == "beacon":
            return np.broadcast_to(self.beacon, (len(idx), 2)).copy()
        if target == SUPERIOR_TARGET:
            return self.superior_target[idx].copy()
        raise HitabError(
            f"world 'testbed' has no target {target!r}, expected home, beacon or {SUPERIOR_TARGET}"
        )

    def place(self, kind: str, index: int, x: float, y: float) -> None:
        if kind != "agent":
            raise HitabError(f"world 'testbed' can move agents, not {kind}s")
        if not 0 <= index < self.n_agents:
            raise HitabError(f"agent index must be in [0, {self.n_agents}), got {index}")
        self.pos[index] = (x % SIZE, y % SIZE)

    def advance(self) -> None:
        self.pos = (self.pos + self.vel + self.rng.normal(0.0, 0.01, size=self.pos.shape)) % SIZE
        self.vel[:] = 0.0
        self.energy = np.clip(self.energy - 0.002, 0.0, 1.0)
        self.beacon_angle = (self.beacon_angle + 0.05) % TWO_PI
        self.beacon = HOME + 6.0 * np.array([np.cos(self.beacon_angle), np.sin(self.beacon_angle)])
        self.t += 1

    def snapshot(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "size": SIZE,
            "agents": {
                "x": self.pos[:, 0].tolist(),
                "y": self.pos[:, 1].tolist(),
                "heading": self.heading.tolist(),
                "energy": self.energy.tolist(),
                "starts": self.starts.tolist(),
                "stops": self.stops.tolist(),
                "jumps": self.jumps.tolist(),
            },
            "targets": {"home": HOME.tolist(), "beacon": self.beacon.tolist()},
        }

    def scene(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "bounds": [0.0, 0.0, SIZE, SIZE],
            "agents": {
                "x": self.pos[:, 0].tolist(),
                "y": self.pos[:, 1].tolist(),
                "heading": self.heading.tolist(),
            },
            "objects": [],
            "targets": {"home": HOME.tolist(), "beacon": self.beacon.tolist()},
        }


def _delta_to(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    tb = _tb(w)
    return _torus_delta(tb.pos[idx], tb.resolve(args[0], idx))


def _distance_to(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    d = _delta_to(w, idx, args)
    return np.hypot(d[:, 0], d[:, 1])


def _direction_to(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    d = _delta_to(w, idx, args)
    tb = _tb(w)
    return np.mod(np.arctan2(d[:, 1], d[:, 0]) - tb.heading[idx], TWO_PI)


def _near(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return (_distance_to(w, idx, args) < 2.0).astype(np.float64)


def _zone(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    d = _tb(w).pos[idx] - HOME
    east, north = d[:, 0] >= 0, d[:, 1] >= 0
    # values: ne, nw, sw, se
    return np.where(north, np.where(east, 0.0, 1.0), np.where(east, 3.0, 2.0))


def _energy(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return _tb(w).energy[idx].copy()


def _heading(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return _tb(w).heading[idx].copy()


def _move(w: Testbed, idx: IntArray, speed: float) -> None:
    h = w.heading[idx]
    w.vel[idx] = speed * np.stack([np.cos(h), np.sin(h)], axis=1)
    w.energy[idx] = np.clip(w.energy[idx] - 0.01 * speed, 0.0, 1.0)


def _tb(w: World) -> Testbed:
    if not isinstance(w, Testbed):
        raise HitabError(f"testbed behavior run on world {w.name!r}")
    return w


def _forward(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    _move(_tb(w), idx, SPEED)


def _turn_left(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    tb = _tb(w)
    tb.heading[idx] = np.mod(tb.heading[idx] + TURN, TWO_PI)


def _turn_right(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    tb = _tb(w)
    tb.heading[idx] = np.mod(tb.heading[idx] - TURN, TWO_PI)


def _steer(w: World, idx: IntArray, args: tuple[str, ...], sign: float) -> None:
    tb = _tb(w)
    rel = _direction_to(tb, idx, args)
    rel = np.where(rel > np.pi, rel - TWO_PI, rel)  # (-pi, pi]
    if sign < 0:
        rel = np.where(rel > 0, rel - np.pi, rel + np.pi)
    tb.heading[idx] = np.mod(tb.heading[idx] + np.clip(rel, -0.4, 0.4), TWO_PI)
    _move(tb, idx, SPEED)


def _goto(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    _steer(w, idx, args, 1.0)


def _flee(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    _steer(w, idx, args, -1.0)


def _goto_start(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    _tb(w).starts[idx] += 1


def _goto_stop(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    _tb(w).stops[idx] += 1


def _wander(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    tb = _tb(w)
    tb.heading[idx] = np.mod(tb.heading[idx] + (tb.step_uniforms[idx, 0] - 0.5) * 0.8, TWO_PI)
    _move(tb, idx, 0.2)


def _rest(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    tb = _tb(w)
    tb.energy[idx] = np.clip(tb.energy[idx] + 0.05, 0.0, 1.0)


def _jump(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
    tb = _tb(w)
    h = tb.heading[idx]
    tb.pos[idx] = (tb.pos[idx] + 2.0 * np.stack([np.cos(h), np.sin(h)], axis=1)) % SIZE
    tb.energy[idx] = np.clip(tb.energy[idx] - 0.1, 0.0, 1.0)
    tb.jumps[idx] += 1


# The compiled forms read this module's constants, so they are imported once those exist.
from hitab.domains.testbed import kernels  # noqa: E402

_k = kernels


def _f(fn: Kernel) -> CompiledFeature:
    return CompiledFeature(fn)


def _b(fn: Kernel, **hooks: Kernel) -> CompiledBehavior:
    return CompiledBehavior(fn, **hooks)


Testbed.VOCABULARY = Vocabulary.build(
    features=[
        FeatureSpec(
            "distance-to",
            Domain.continuous(0.0, 15.0),
            _distance_to,
            ("X",),
            "distance to X on the torus",
            _f(_k.distance_to),
        ),
        FeatureSpec(
            "direction-to",
            Domain.toroidal(TWO_PI),
            _direction_to,
            ("X",),
            "bearing of X relative to the heading, radians",
            _f(_k.direction_to),
        ),
        FeatureSpec("near", Domain.boolean(), _near, ("X",), "X is within 2 units", _f(_k.near)),
        FeatureSpec(
            "zone",
            Domain.categorical(["ne", "nw", "sw", "se"]),
            _zone,
            (),
            "quadrant around home",
            _f(_k.zone),
        ),
        FeatureSpec(
            "energy", Domain.continuous(0.0, 1.0), _energy, (), "internal energy", _f(_k.energy)
        ),
        FeatureSpec(
            "heading", Domain.toroidal(TWO_PI), _heading, (), "heading, radians", _f(_k.heading)
        ),
    ],
    behaviors=[
        FunctionBehavior("forward", _forward, doc="move forward", compiled=_b(_k.forward)),
        FunctionBehavior(
            "turn-left", _turn_left, doc="turn left in place", compiled=_b(_k.turn_left)
        ),
        FunctionBehavior(
            "turn-right", _turn_right, doc="turn right in place", compiled=_b(_k.turn_right)
        ),
        FunctionBehavior(
            "goto",
            _goto,
            params=("X",),
            start=_goto_start,
            stop=_goto_stop,
            doc="steer toward X and move",
            compiled=_b(_k.goto, start=_k.goto_start, stop=_k.goto_stop),
        ),
        FunctionBehavior(
            "flee", _flee, params=("X",), doc="steer away from X and move", compiled=_b(_k.flee)
        ),
        FunctionBehavior("wander", _wander, doc="random walk", compiled=_b(_k.wander)),
        FunctionBehavior("rest", _rest, doc="stand still and regain energy", compiled=_b(_k.rest)),
        FunctionBehavior(
            "jump",
            _jump,
            one_shot=True,
            doc="leap 2 units forward (one-shot)",
            compiled=_b(_k.jump),
        ),
    ],
    targets=[
        TargetSpec("home", "the centre of the field"),
        TargetSpec("beacon", "a point circling home"),
        TargetSpec(SUPERIOR_TARGET, "the point this agent's controller points it to"),
    ],
)
