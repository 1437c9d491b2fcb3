"""The hand-coded box foraging of ``hitab.domains.foraging.world`` written as a Mesa 3 model.

Written for ``benchmarks/foraging.py`` only, the way a Mesa user would write it: one ``Agent``
object per forager and per controller, each with its own nested state machines in plain Python,
and the physics of :mod:`hitab.domains.foraging.world` (same constants, same pulling, delivery
and edge bouncing rules). The state machines follow the scripts of
:mod:`hitab.domains.foraging.teachers` rule for rule, with the same timestep order: controllers
decide and command top-down, the agents decide and act, then the world advances. Random draws
come from the model's generator, so the trajectories are not those of the hitab run, only the
logic and the work per step are.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import mesa

from hitab.domains.foraging import teachers as ft
from hitab.domains.foraging import world as fw

Point = tuple[float, float]


def _signed(a: float) -> float:
    return a - 2 * math.pi if a > math.pi else a


class Machine:
    """One running automaton instance of a forager: state, flags, current child."""

    states: ClassVar[dict[str, str]] = {}  # state -> "leaf:<behavior>", "child" or "flag"
    one_shot: ClassVar[frozenset[str]] = frozenset(
        {"grab-box", "release-box", "release-box-and-finish"}
    )

    def __init__(self, target: Callable[[Forager], Point] | None = None) -> None:
        self.state = "start"
        self.flags: set[str] = set()
        self.child: Machine | None = None
        self.target = target
        self.entered = False

    def rule(self, a: Forager) -> str:
        raise NotImplementedError

    def make_child(self, state: str) -> Machine:
        raise NotImplementedError

    def decide(self, a: Forager) -> None:
        new = self.rule(a)
        if new != self.state:
            kind = self.states.get(new, "")
            self.child = None
            if kind == "flag":
                self.flags.add(new)
                new = "start"
            self.state = new
            self.entered = True
            if self.states.get(new, "").startswith("child"):
                self.child = self.make_child(new)
        else:
            self.entered = False
        if self.child is not None:
            self.child.decide(a)

    def act(self, a: Forager) -> None:
        if self.child is not None:
            self.child.act(a)
            return
        kind = self.states.get(self.state, "")
        if kind.startswith("leaf:"):
            name = kind[5:]
            if name not in self.one_shot or self.entered:
                a.perform(name)


class Wander(Machine):
    states: ClassVar[dict[str, str]] = {
        "forward": "leaf:forward",
        "left": "leaf:rotate-left",
        "right": "leaf:rotate-right",
    }

    def rule(self, a: Forager) -> str:
        u = a.model.random.random()
        return "forward" if u < 0.94 else ("left" if u < 0.97 else "right")


class Goto(Machine):
    states: ClassVar[dict[str, str]] = {
        "forward": "leaf:forward",
        "left": "leaf:rotate-left",
        "right": "leaf:rotate-right",
        "done": "flag",
    }

    def rule(self, a: Forager) -> str:
        assert self.target is not None
        tx, ty = self.target(a)
        d = math.hypot(tx - a.x, ty - a.y)
        ang = _signed(a.bearing(tx, ty))
        if d < ft.ARRIVE:
            return "done"
        if abs(ang) <= ft.AIM:
            return "forward"
        return "left" if ang > 0 else "right"


class GotoBox(Goto):
    def rule(self, a: Forager) -> str:
        box, dist = a.vision()
        if box < 0:
            return "forward"  # nothing to face: ahead, as distance-to(box) is 350
        if dist < ft.ARRIVE:
            return "done"
        m = a.model
        ang = _signed(a.bearing(m.box_x[box], m.box_y[box]))
        if abs(ang) <= ft.AIM:
            return "forward"
        return "left" if ang > 0 else "right"


def _deposit(a: Forager) -> Point:
    return a.model.deposit


class ReturnWithBox(Machine):
    states: ClassVar[dict[str, str]] = {
        "approach": "child",
        "grab": "leaf:grab-box",
        "pull": "child",
        "release": "leaf:release-box-and-finish",
        "finished": "flag",
        "failed": "flag",
    }

    def make_child(self, state: str) -> Machine:
        return GotoBox() if state == "approach" else Goto(_deposit)

    def rule(self, a: Forager) -> str:
        box, dist = a.vision()
        held = a.attached >= 0
        if self.state == "pull":
            if not held:
                d = math.hypot(a.model.deposit[0] - a.x, a.model.deposit[1] - a.y)
                return "failed" if d > ft.NEAR_HOME else "release"
            return "pull"
        if self.state == "release":
            return "finished"
        if held:
            return "pull"
        if box < 0:
            return "failed"
        return "grab" if dist <= ft.GRAB_AT else "approach"


class Join(Machine):
    states: ClassVar[dict[str, str]] = {
        "release": "leaf:release-box",
        "go": "child",
        "done": "flag",
    }

    def make_child(self, state: str) -> Machine:
        return Goto(self.target)

    def rule(self, a: Forager) -> str:
        assert self.target is not None
        tx, ty = self.target(a)
        d = math.hypot(tx - a.x, ty - a.y)
        if self.state == "go":
            return "done" if self.child is not None and "done" in self.child.flags else "go"
        if self.state == "release":
            return "done" if d < ft.ARRIVE else "go"
        held = a.attached >= 0
        if held and d <= ft.REACH:
            return "done"
        if held:
            return "release"
        return "done" if d < ft.ARRIVE else "go"


class Forage(Machine):
    states: ClassVar[dict[str, str]] = {"wander": "child", "return": "child"}

    def make_child(self, state: str) -> Machine:
        return Wander() if state == "wander" else ReturnWithBox()

    def rule(self, a: Forager) -> str:
        if self.state == "return":
            flags = self.child.flags if self.child is not None else set()
            return "wander" if ("finished" in flags or "failed" in flags) else "return"
        return "return" if a.vision()[0] >= 0 else "wander"


class Commanded(Machine):
    """The root of a forager under a controller: runs whatever it is commanded."""

    states: ClassVar[dict[str, str]] = {
        "forage": "child",
        "join": "child",
        "return-with-box": "child",
        "release-box": "leaf:release-box",
    }

    def __init__(self) -> None:
        super().__init__()
        self.command = "start"

    def make_child(self, state: str) -> Machine:
        if state == "forage":
            return Forage()
        if state == "join":
            return Join(lambda a: a.target)
        return ReturnWithBox()

    def rule(self, a: Forager) -> str:
        return self.command


class Forager(mesa.Agent):
    """One agent of the field."""

    model: ForagingModel

    def __init__(self, model: ForagingModel, commanded: bool) -> None:
        super().__init__(model)
        r = model.random
        self.x, self.y = r.uniform(0, model.width), r.uniform(0, model.height)
        self.heading = r.uniform(0, 2 * math.pi)
        self.attached = -1
        self.moving = False
        self.target: Point = (0.0, 0.0)
        self.root: Machine = Commanded() if commanded else Forage()
        self._seen: tuple[int, float] | None = None

    def bearing(self, tx: float, ty: float) -> float:
        if tx == self.x and ty == self.y:
            return 0.0
        return (math.atan2(ty - self.y, tx - self.x) - self.heading) % (2 * math.pi)

    def vision(self) -> tuple[int, float]:
        """The visible box (the held one if any) and its edge distance, once per step."""
        if self._seen is None:
            m = self.model
            best, gap = -1, math.inf
            for b in range(len(m.box_x)):
                e = math.hypot(self.x - m.box_x[b], self.y - m.box_y[b]) - m.box_r[b]
                if e < gap:
                    best, gap = b, e
            if self.attached >= 0:
                b = self.attached
                e = math.hypot(self.x - m.box_x[b], self.y - m.box_y[b]) - m.box_r[b]
                self._seen = (b, max(e, 0.0))
            elif gap <= fw.VISION:
                self._seen = (best, max(gap, 0.0))
            else:
                self._seen = (-1, fw.NO_BOX)
        return self._seen

    def perform(self, name: str) -> None:
        if name == "forward":
            self.moving = True
        elif name == "rotate-left":
            self.heading = (self.heading + fw.TURN) % (2 * math.pi)
        elif name == "rotate-right":
            self.heading = (self.heading - fw.TURN) % (2 * math.pi)
        elif name == "grab-box":
            box, dist = self.vision()
            if self.attached < 0 and box >= 0 and dist <= fw.GRAB_RANGE:
                m = self.model
                dx, dy = self.x - m.box_x[box], self.y - m.box_y[box]
                n = math.hypot(dx, dy) or 1.0
                self.x = m.box_x[box] + dx / n * m.box_r[box]
                self.y = m.box_y[box] + dy / n * m.box_r[box]
                self.attached = box
        else:  # release-box, release-box-and-finish
            self.attached = -1

    def step(self) -> None:
        self.root.decide(self)
        self.root.act(self)


class Controller(mesa.Agent):
    """A controller of one level: hand-coded control-forage, commanding its subordinates."""

    model: ForagingModel

    def __init__(
        self, model: ForagingModel, level: int, subs: list[mesa.Agent], leaves: list[Forager]
    ) -> None:
        super().__init__(model)
        self.level = level
        self.subs = subs
        self.leaves = leaves
        self.per_sub = len(leaves) // len(subs)
        self.state = "start"
        self.command = "start"  # commanded by the level above (unused at the top)
        self.target: Point = (0.0, 0.0)
        self.machine_fresh = True

    def _flags(self, a: Forager) -> set[str]:
        root = a.root
        return root.child.flags if root.child is not None else set()

    def statistics(self) -> dict[str, bool]:
        held = any(a.attached >= 0 for a in self.leaves)
        done = all("done" in self._flags(a) for a in self.leaves)
        fin = any("finished" in self._flags(a) for a in self.leaves)
        fail = any("failed" in self._flags(a) for a in self.leaves)
        need = self.model.box_need
        holders = self.model.holders
        help_ = any(
            a.attached >= 0
            and need[a.attached] > self.per_sub
            and holders[a.attached] < need[a.attached]
            for a in self.leaves
        )
        return {"held": held, "done": done, "fin": fin, "fail": fail, "help": help_}

    def pick(self, biggest: bool) -> Point:
        cx = sum(a.x for a in self.leaves) / len(self.leaves)
        cy = sum(a.y for a in self.leaves) / len(self.leaves)
        held = [a for a in self.leaves if a.attached >= 0]
        if not held:
            return (cx, cy)
        if biggest:
            top = max(self.model.box_need[a.attached] for a in held)
            held = [a for a in held if self.model.box_need[a.attached] == top]
        best = min(held, key=lambda a: (a.x - cx) ** 2 + (a.y - cy) ** 2)
        return (best.x, best.y)

    def own_rule(self, s: dict[str, bool]) -> str:
        st = self.state
        if self.level == 1:
            if st == "join":
                return "forage" if not s["held"] else ("return" if s["done"] else "join")
            if st == "return":
                if s["fin"]:
                    return "release"
                if s["fail"]:
                    return "join" if s["held"] else "forage"
                return "return"
            if st == "forage":
                return "join" if s["held"] else "forage"
            return "forage"
        if st == "join":
            return "control" if not s["help"] else ("return" if s["done"] else "join")
        if st == "return":
            if not s["help"]:
                return "control"
            return "join" if (s["fin"] or s["fail"]) else "return"
        if st == "control":
            return "join" if s["help"] else "control"
        return "control"

    def decide(self, commanded: bool) -> None:
        """Choose this step's state (own automaton, or the command from above) and command."""
        if commanded and self.command != "control-forage":
            order, target = self.command, self.target  # a wrapper of the level above
            self.machine_fresh = True
        else:
            if commanded and self.machine_fresh:
                self.state, self.machine_fresh = "start", False
            s = self.statistics()
            self.state = self.own_rule(s)
            order = self.state
            target = self.pick(self.level >= 2) if order == "join" else (0.0, 0.0)
        if self.level == 1:
            sub_order = {"return": "return-with-box", "release": "release-box"}
            name = sub_order.get(order, order)
        else:
            name = {"control": "control-forage", "return": "return-with-box"}.get(order, order)
        for sub in self.subs:
            sub.target = target
            if isinstance(sub, Forager):
                root = sub.root
                if isinstance(root, Commanded):
                    root.command = name
            else:
                assert isinstance(sub, Controller)
                sub.command = name


class ForagingModel(mesa.Model):
    """The field, its boxes and its agents, under ``len(branching)`` controller levels."""

    def __init__(
        self,
        n_agents: int,
        *,
        size: Point = (225.0, 225.0),
        boxes: tuple[int, ...] = (5,) * 25 + (25,) * 5 + (125,),
        branching: tuple[int, ...] = (5, 5, 5, 5),
        seed: int = 0,
    ) -> None:
        super().__init__(seed=seed)
        self.width, self.height = size
        self.deposit: Point = (self.width / 2, self.height / 2)
        self.box_need = list(boxes)
        self.box_r = [fw.BOX_RADIUS_PER_ROOT_NEED * math.sqrt(k) for k in boxes]
        self.box_x = [0.0] * len(boxes)
        self.box_y = [0.0] * len(boxes)
        for b in range(len(boxes)):
            self._spawn(b)
        self.collected = 0
        self.holders = [0] * len(boxes)
        self.foragers = [Forager(self, bool(branching)) for _ in range(n_agents)]
        self.levels: list[list[Controller]] = []
        below: list[mesa.Agent] = list(self.foragers)
        leaves: list[list[Forager]] = [[a] for a in self.foragers]
        for k, b in enumerate(branching):
            level = []
            new_leaves = []
            for i in range(0, len(below), b):
                group = [x for g in leaves[i : i + b] for x in g]
                level.append(Controller(self, k + 1, below[i : i + b], group))
                new_leaves.append(group)
            self.levels.append(level)
            below, leaves = list(level), new_leaves

    def _spawn(self, b: int) -> None:
        r = self.box_r[b]
        while True:
            x = self.random.uniform(r, self.width - r)
            y = self.random.uniform(r, self.height - r)
            if math.hypot(x - self.deposit[0], y - self.deposit[1]) - r >= fw.SPAWN_CLEARANCE:
                self.box_x[b], self.box_y[b] = x, y
                return

    def step(self) -> None:
        self.holders = [0] * len(self.box_x)
        for a in self.foragers:
            a._seen = None
            if a.attached >= 0:
                self.holders[a.attached] += 1
        for k in range(len(self.levels) - 1, -1, -1):
            for c in self.levels[k]:
                c.decide(commanded=k < len(self.levels) - 1)
        self.agents_by_type[Forager].do("step")  # Mesa's AgentSet, in creation order
        self._advance()

    def _advance(self) -> None:
        n = len(self.box_x)
        count = [0] * n
        push_x = [0.0] * n
        push_y = [0.0] * n
        steps = {}
        for a in self.foragers:
            sx = fw.SPEED * math.cos(a.heading) if a.moving else 0.0
            sy = fw.SPEED * math.sin(a.heading) if a.moving else 0.0
            steps[a] = (sx, sy)
            if a.attached >= 0:
                count[a.attached] += 1
                push_x[a.attached] += sx
                push_y[a.attached] += sy
        shift = [(0.0, 0.0)] * n
        for b in range(n):
            if count[b] and count[b] >= self.box_need[b]:
                r = self.box_r[b]
                nx = min(max(self.box_x[b] + push_x[b] / count[b], r), self.width - r)
                ny = min(max(self.box_y[b] + push_y[b] / count[b], r), self.height - r)
                shift[b] = (nx - self.box_x[b], ny - self.box_y[b])
                self.box_x[b], self.box_y[b] = nx, ny
        for a in self.foragers:
            sx, sy = shift[a.attached] if a.attached >= 0 else steps[a]
            x, y = a.x + sx, a.y + sy
            cx, cy = min(max(x, 0.0), self.width), min(max(y, 0.0), self.height)
            if a.attached < 0:
                if cx != x:
                    a.heading = (math.pi - a.heading) % (2 * math.pi)
                if cy != y:
                    a.heading = (-a.heading) % (2 * math.pi)
            a.x, a.y = cx, cy
            a.moving = False
        for b in range(n):
            gap = math.hypot(self.box_x[b] - self.deposit[0], self.box_y[b] - self.deposit[1])
            if gap - self.box_r[b] <= fw.DELIVERY_RANGE:
                self.collected += 1
                for a in self.foragers:
                    if a.attached == b:
                        a.attached = -1
                self._spawn(b)
