"""Ball servoing (dissertation section 4.2.1): a humanoid robot walks to a ball it sees.

A simulated version of the novice-training experiment. The ball sits on a pillar at eye level at
the origin of a 600 x 400 cm field and never moves. Each robot has a pose (position in cm,
heading in radians) and a forward-looking camera with a horizontal field of view of 60 degrees
and an image 320 pixels wide (240 high). Its camera features are those of the dissertation:

- ``ball-x``: the x-coordinate of the ball's centre in the image, 0 (left edge) to 320 (right
  edge); 160 (the centre) when the ball is not seen;
- ``ball-size``: the number of pixels in the ball's bounding box (0 when not seen); a 6.5 cm
  ball is about 170 pixels from 140 cm and 14,000 from 15 cm;
- ``ball-visible``: whether the ball was detected in this frame.

The camera is noisy: ``ball-x`` has Gaussian noise (3 px), ``ball-size`` multiplicative
log-normal noise (10 %), and a ball in view goes undetected in 3 % of frames. Walking veers
(the heading drifts by 1.5 degrees per step) and turning is imprecise. One step is
:data:`STEP_SECONDS` (0.25 s): ``walk-forward`` covers 3 cm, ``turn-left`` and ``turn-right`` turn
10 degrees in place, ``stop`` stands still. A robot cannot walk closer to the ball than
:data:`BODY_RADIUS` (it touches the pillar; :attr:`Servo.touched` records it). The ball is
*reached* within :data:`REACH` (15 cm), as in the experiment.

Randomness: the behaviors only set each robot's command; :meth:`Servo.advance` applies the
commands with the motion noise and then takes the next camera frame, both from :attr:`World.rng`,
so a run is reproducible from the world's seed.

Beside the world: the three starting positions of Figure 4.6 (:data:`START_POSES`) and the drafts
of the automata the experiment trains; their scripted teachers are in
:mod:`hitab.domains.servo.teachers`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from hitab.errors import HitabError
from hitab.model.automaton import Automaton, State, StateKind, Vocabulary
from hitab.model.behaviors import FunctionBehavior, TargetSpec
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import Camera, Drawing, World

STEP_SECONDS = 0.25
"""Simulated seconds per step (a 4 Hz control loop)."""
FIELD = (300.0, 200.0)
"""Half extents of the field in cm (the ball is at the centre); robots stay inside it."""
FOV = math.radians(60.0)
"""Horizontal field of view of the camera."""
IMAGE_WIDTH = 320.0
IMAGE_HEIGHT = 240.0
FOCAL = (IMAGE_WIDTH / 2) / math.tan(FOV / 2)
"""Focal length in pixels of the pinhole camera."""
BALL_DIAMETER = 6.5
"""cm: the orange street-hockey ball of the humanoid league."""
WALK = 3.0
"""cm per step of ``walk-forward``."""
TURN = math.radians(10.0)
"""Radians per step of ``turn-left`` and ``turn-right``."""
BODY_RADIUS = 6.0
"""cm: a robot cannot get closer to the ball's centre (the pillar is in the way)."""
REACH = 15.0
"""cm: the ball counts as reached within this distance."""
X_NOISE = 3.0
SIZE_NOISE = 0.10
DROP_RATE = 0.03
WALK_NOISE = 0.4
VEER = math.radians(1.5)
TURN_NOISE = math.radians(1.5)

_STOP, _FORWARD, _LEFT, _RIGHT = 0, 1, 2, 3


@dataclass(frozen=True)
class Pose:
    """Where a robot starts, relative to the ball.

    Args:
        distance: cm from the ball.
        around: radians: the direction from the ball to the robot (0 = east).
        bearing: radians: where the ball is relative to the robot's heading (positive = to the
            left, as the robot sees it).
    """

    distance: float
    around: float
    bearing: float

    def place(self) -> tuple[float, float, float]:
        """``(x, y, heading)`` of a robot in this pose."""
        x = self.distance * math.cos(self.around)
        y = self.distance * math.sin(self.around)
        to_ball = math.atan2(-y, -x)
        return x, y, (to_ball - self.bearing) % (2 * math.pi)


START_POSES = (
    Pose(140.0, math.radians(180.0), math.radians(25.0)),
    Pose(140.0, math.radians(210.0), math.radians(170.0)),
    Pose(140.0, math.radians(150.0), math.radians(-25.0)),
)
"""The three starting positions of Figure 4.6, about 140 cm from the ball: (1) the ball near the
left edge of the image, (2) facing away from the ball, (3) the ball near the right edge. Every
one of them makes the robot lose the ball on the way unless it turns the right way."""


class Servo(World):
    """The ball-servoing world (see the module docstring).

    Agents start in :data:`START_POSES`, agent ``i`` in pose ``i % 3``.

    Attributes:
        pos: array of shape (n_agents, 2), positions in cm (the ball is at the origin).
        heading: array of shape (n_agents,), radians in [0, 2 pi).
        command: array of shape (n_agents,), this step's motion (set by the behaviors).
        touched: array of shape (n_agents,), whether the robot ever walked into the pillar.
        obs_x, obs_size, obs_visible: arrays of shape (n_agents,), the current camera frame.
    """

    name: ClassVar[str] = "servo"
    drawing: ClassVar[Drawing] = Drawing(
        agent_size=20.0,
        camera=Camera(FOV, 200.0),
        success=f"within {REACH:g} cm of the ball",
    )
    n_uniforms: ClassVar[int] = 1

    def __init__(self, n_agents: int, seed: int | None = 0) -> None:
        super().__init__(n_agents, seed)
        self.pos = np.zeros((self.n_agents, 2))
        self.heading = np.zeros(self.n_agents)
        self.command = np.zeros(self.n_agents, dtype=np.intp)
        self.touched = np.zeros(self.n_agents, dtype=bool)
        self.obs_x = np.full(self.n_agents, IMAGE_WIDTH / 2)
        self.obs_size = np.zeros(self.n_agents)
        self.obs_visible = np.zeros(self.n_agents, dtype=bool)
        for i in range(self.n_agents):
            self.pos[i], self.heading[i] = _pose_arrays(START_POSES[i % len(START_POSES)])
        self._observe(np.arange(self.n_agents))

    def place(self, kind: str, index: int, x: float, y: float) -> None:
        if kind != "agent":
            raise HitabError(f"world 'servo' can move robots (agents), not {kind}s")
        if not 0 <= index < self.n_agents:
            raise HitabError(f"agent index must be in [0, {self.n_agents}), got {index}")
        x = float(np.clip(x, -FIELD[0], FIELD[0]))
        y = float(np.clip(y, -FIELD[1], FIELD[1]))
        self.set_pose(index, (x, y, float(self.heading[index])))

    def set_pose(self, idx: IntArray | int, pose: Pose | tuple[float, float, float]) -> None:
        """Put robots somewhere by hand (and take a fresh camera frame for them).

        Args:
            idx: the robots.
            pose: a :class:`Pose` relative to the ball, or ``(x, y, heading)``.
        """
        rows = np.atleast_1d(np.asarray(idx, dtype=np.intp))
        xy, heading = _pose_arrays(pose)
        self.pos[rows] = xy
        self.heading[rows] = heading
        self.touched[rows] = False
        self._observe(rows)

    def distance(self, idx: IntArray | None = None) -> FloatArray:
        """True distance in cm from each robot to the ball, shape (len(idx),)."""
        rows = np.arange(self.n_agents) if idx is None else idx
        d: FloatArray = np.hypot(self.pos[rows, 0], self.pos[rows, 1])
        return d

    def bearing(self, idx: IntArray | None = None) -> FloatArray:
        """True bearing of the ball relative to each heading, radians in (-pi, pi]."""
        rows = np.arange(self.n_agents) if idx is None else idx
        to_ball = np.arctan2(-self.pos[rows, 1], -self.pos[rows, 0])
        rel: FloatArray = np.mod(to_ball - self.heading[rows] + np.pi, 2 * np.pi) - np.pi
        return np.where(rel == -np.pi, np.pi, rel)

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        if target == "ball":
            return np.zeros((len(idx), 2))
        raise HitabError(f"world 'servo' has no target {target!r}, expected ball")

    def advance(self) -> None:
        n = self.n_agents
        noise = self.rng.normal(size=(n, 2))
        fwd = self.command == _FORWARD
        turn = np.where(self.command == _LEFT, 1.0, 0.0) - np.where(self.command == _RIGHT, 1.0, 0)
        self.heading = self.heading + turn * (TURN + TURN_NOISE * noise[:, 0])
        self.heading += np.where(fwd, VEER * noise[:, 0], 0.0)
        step = np.where(fwd, WALK + WALK_NOISE * noise[:, 1], 0.0)
        new = self.pos + step[:, None] * np.stack([np.cos(self.heading), np.sin(self.heading)], 1)
        dist = np.hypot(new[:, 0], new[:, 1])
        blocked = fwd & (dist < BODY_RADIUS)
        if blocked.any():
            # Walking into the pillar: the robot ends up touching it, no closer.
            new[blocked] *= (BODY_RADIUS / np.maximum(dist[blocked], 1e-9))[:, None]
            self.touched |= blocked
        self.pos = np.clip(new, [-FIELD[0], -FIELD[1]], [FIELD[0], FIELD[1]])
        self.heading = np.mod(self.heading, 2 * np.pi)
        self.command[:] = _STOP
        self._observe(np.arange(n))
        self.t += 1

    def _observe(self, idx: IntArray) -> None:
        """Take a camera frame for robots ``idx``: pinhole projection plus noise."""
        m = len(idx)
        drop = self.rng.random(m)
        z = self.rng.normal(size=(m, 2))
        d = self.distance(idx)
        b = self.bearing(idx)
        in_view = np.abs(b) < FOV / 2
        seen = in_view & (drop >= DROP_RATE)
        x = IMAGE_WIDTH / 2 - FOCAL * np.tan(np.where(in_view, b, 0.0)) + X_NOISE * z[:, 0]
        width = np.minimum(FOCAL * BALL_DIAMETER / np.maximum(d, 1e-6), IMAGE_HEIGHT)
        size = width * width * np.exp(SIZE_NOISE * z[:, 1])
        self.obs_visible[idx] = seen
        self.obs_x[idx] = np.where(seen, np.clip(x, 0.0, IMAGE_WIDTH), IMAGE_WIDTH / 2)
        self.obs_size[idx] = np.where(seen, np.minimum(size, IMAGE_WIDTH * IMAGE_HEIGHT), 0.0)

    def snapshot(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "ball": [0.0, 0.0],
            "field": list(FIELD),
            "agents": {
                "x": self.pos[:, 0].tolist(),
                "y": self.pos[:, 1].tolist(),
                "heading": self.heading.tolist(),
                "ball-x": self.obs_x.tolist(),
                "ball-size": self.obs_size.tolist(),
                "ball-visible": self.obs_visible.tolist(),
                "touched": self.touched.tolist(),
            },
        }

    def scene(self) -> dict[str, Any]:
        fx, fy = FIELD
        return {
            "t": self.t,
            "bounds": [-fx, -fy, fx, fy],
            "agents": {
                "x": self.pos[:, 0].tolist(),
                "y": self.pos[:, 1].tolist(),
                "heading": self.heading.tolist(),
                "success": (self.distance() <= REACH).tolist(),
            },
            "objects": [
                {"x": 0.0, "y": 0.0, "r": 6.0, "label": "ball", "color": "rgba(255,140,0,0.8)"}
            ],
            "targets": {},
        }


def _pose_arrays(pose: Pose | tuple[float, float, float]) -> tuple[FloatArray, float]:
    x, y, h = pose.place() if isinstance(pose, Pose) else pose
    return np.array([x, y], dtype=np.float64), float(h) % (2 * math.pi)


def _servo(w: World) -> Servo:
    if not isinstance(w, Servo):
        raise HitabError(f"servo behavior run on world {w.name!r}")
    return w


def _command(code: int) -> Any:
    def step(w: World, idx: IntArray, args: tuple[str, ...]) -> None:
        _servo(w).command[idx] = code

    return step


def _ball_x(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return _servo(w).obs_x[idx].copy()


def _ball_size(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return _servo(w).obs_size[idx].copy()


def _ball_visible(w: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    return _servo(w).obs_visible[idx].astype(np.float64)


Servo.VOCABULARY = Vocabulary.build(
    features=[
        FeatureSpec(
            "ball-x",
            Domain.continuous(0.0, IMAGE_WIDTH),
            _ball_x,
            doc="x-coordinate of the ball in the image, px (160 when not seen)",
        ),
        FeatureSpec(
            "ball-size",
            Domain.continuous(0.0, IMAGE_WIDTH * IMAGE_HEIGHT),
            _ball_size,
            doc="pixels in the ball's bounding box (0 when not seen)",
        ),
        FeatureSpec("ball-visible", Domain.boolean(), _ball_visible, doc="the ball is detected"),
    ],
    behaviors=[
        FunctionBehavior("turn-left", _command(_LEFT), doc="turn left in place, 10 degrees a step"),
        FunctionBehavior(
            "turn-right", _command(_RIGHT), doc="turn right in place, 10 degrees a step"
        ),
        FunctionBehavior("walk-forward", _command(_FORWARD), doc="walk forward, 3 cm a step"),
        FunctionBehavior("stop", _command(_STOP), doc="stand still"),
    ],
    targets=[TargetSpec("ball", "the ball on its pillar")],
)


# -- the automata the experiment trains (their structure; the transitions are learned) ----------

S, B, A = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON
FORWARD_STATES = ("forwardL", "forwardR")


def stateful_draft(name: str = "servo") -> Automaton:
    """The "stateful" automaton of Figure 4.5: left, right, forwardL and forwardR.

    forwardL and forwardR both walk forward; the demonstrator uses forwardL while the ball is in
    the left half of the image and forwardR in the right half, so that when the ball disappears
    the state remembers which way to turn. It reads the ball's position in the image only.
    """
    return Automaton(
        name,
        (
            State("start", S),
            State("left", B, Ref("turn-left")),
            State("right", B, Ref("turn-right")),
            State("forwardL", B, Ref("walk-forward")),
            State("forwardR", B, Ref("walk-forward")),
        ),
        (Ref("ball-visible"), Ref("ball-x")),
    )


def stateless_draft(name: str = "servo-stateless") -> Automaton:
    """The stateless version: left, right and one forward state.

    With one forward state the automaton is a policy of the features alone: it cannot know on
    which side the ball left the image, so its demonstrator turns one fixed way (left) whenever
    the ball is not seen. ``right`` stays unused and is trimmed when the automaton is saved.
    """
    return Automaton(
        name,
        (
            State("start", S),
            State("left", B, Ref("turn-left")),
            State("right", B, Ref("turn-right")),
            State("forward", B, Ref("walk-forward")),
        ),
        (Ref("ball-visible"), Ref("ball-x")),
    )


def monolithic_draft(name: str = "approach-stop-flat") -> Automaton:
    """Approach the ball and stop when it is close, in one automaton (Figure 4.5 plus stop)."""
    base = stateful_draft(name)
    return base.replace(
        states=(*base.states, State("stop", B, Ref("stop"))),
        features=(Ref("ball-visible"), Ref("ball-x"), Ref("ball-size")),
    )


def hierarchical_draft(approach: str = "servo", name: str = "approach-stop") -> Automaton:
    """Approach the ball with the library automaton ``approach``, then stop when it is large."""
    return Automaton(
        name,
        (
            State("start", S),
            State("approach", A, Ref(approach)),
            State("stop", B, Ref("stop")),
        ),
        (Ref("ball-size"),),
    )


def training_pose(rng: np.random.Generator, episode: int) -> Pose:
    """Where a demonstrator puts the robot for training episode ``episode``.

    Like the students of the experiment, who could place robot and ball as they liked, the
    demonstrator covers the cases in turn: the ball seen in the left part of the image, in the
    right part, and out of sight; 60 to 200 cm away, from any direction.
    """
    distance = float(rng.uniform(60.0, 200.0))
    around = float(rng.uniform(0.0, 2 * math.pi))
    edge = math.degrees(FOV / 2)
    case = episode % 3
    if case == 2:
        bearing = math.radians(float(rng.uniform(edge + 5.0, 180.0)) * float(rng.choice([-1, 1])))
    else:
        side = 1.0 if case == 0 else -1.0
        bearing = side * math.radians(float(rng.uniform(8.0, edge - 2.0)))
    return Pose(distance, around, bearing)
