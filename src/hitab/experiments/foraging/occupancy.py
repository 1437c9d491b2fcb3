"""What a foraging team's agents and controllers are doing over a run: occupancy, stalls and
deadlocks, sampled.

:func:`occupancy` runs one setup and structure (under some world rules) and samples, every
``every`` steps, the shares of agents in each situation, so that a reader can tell a loss that
comes from a deadlock from one that is the cost of trading small boxes for large ones:

- *commanded*: level-1 controllers commanded from above (their root runs a wrapper of the level
  above, not their own ``control-forage-1``);
- *gathering*: agents whose commanded behavior is the design's gather behavior;
- *holding*, by need: agents holding a box, and holding a box of each need;
- *waiting*: agents holding a box that has fewer holders than it needs;
- *stalled*: agents that moved less than :data:`STALL_DISTANCE` over the last
  :data:`STALL_STEPS` steps (parked: waiting at a box, or arrived at a gathering that does not
  end);
- *stranded*: agents that hold a box lacking holders other than the box their controller gathers
  at, while it gathers (the team waits for them elsewhere, and they cannot come: the deadlock of
  ``gather=goto`` under the default world rules); and how often some gathering waits so;
- the boxes by need at the end, the longest stretch without a delivery, and how long the
  gatherings that ended lasted.

A gathering controller is one that runs its own ``control-forage-k`` in its ``gather`` state
(commanded by nobody to gather: a controller gathering because its superior gathers is part of
its superior's gathering). At most one level gathers over an agent at a time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hitab.domains.foraging.rules import Rules
from hitab.domains.foraging.teachers import control_forage_name, picked
from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.experiments.foraging.analysis import need_weighted
from hitab.experiments.foraging.setups import SETUPS
from hitab.runtime.base import Runtime
from hitab.teams.hierarchy import Hierarchy, parse_structure

TRAINED = "trained"
HAND_CODED = "hand-coded"
STALL_STEPS = 1000
"""An agent that moved less than :data:`STALL_DISTANCE` over this many steps is stalled."""
STALL_DISTANCE = 1.0
"""Units (ten steps of walking)."""

SHARES = ("commanded", "gathering", "holding", "waiting", "stalled", "stranded")
"""The sampled shares of :class:`Occupancy`, in the report's order."""


@dataclass(frozen=True)
class Occupancy:
    """What one run's agents and level-1 controllers were doing, sampled over time.

    Attributes:
        setup, structure, behaviors, seed, steps: the run.
        times: sample times.
        commanded: share of level-1 controllers commanded from above (0 without levels >= 2).
        gathering: share of agents whose commanded behavior is the design's gather behavior
            (``goto`` or ``join`` of an agent that holds a box: walking to a gathering point).
        holding: share of agents holding a box.
        waiting: share of agents holding a box that has fewer holders than it needs.
        collected: boxes collected by each sample time.
        rules: the world rules that differ from the default (:attr:`Rules.changes`).
        stalled: share of agents that moved less than :data:`STALL_DISTANCE` over the last
            :data:`STALL_STEPS` steps (0 before that many steps).
        stranded: share of agents holding a box that lacks holders, other than the box their
            gathering controller gathers at.
        team_waits: whether some gathering controller had a stranded agent, at each sample.
        holding_by_need: share of agents holding a box of each need (by need as text).
        by_need: boxes delivered by the end, by need.
        drought: the longest stretch of steps without a delivery (sampled, with the end).
        gatherings: how many steps each gathering that ended lasted (sampled).
        design: the controllers' design where it is not the default (:attr:`Design.changes`).
    """

    setup: str
    structure: str
    behaviors: str
    seed: int
    steps: int
    times: list[int]
    commanded: list[float]
    gathering: list[float]
    holding: list[float]
    waiting: list[float]
    collected: list[int]
    rules: str = ""
    stalled: list[float] = field(default_factory=list)
    stranded: list[float] = field(default_factory=list)
    team_waits: list[bool] = field(default_factory=list)
    holding_by_need: dict[str, list[float]] = field(default_factory=dict)
    by_need: dict[str, int] = field(default_factory=dict)
    drought: int = 0
    gatherings: list[int] = field(default_factory=list)
    design: str = ""

    @property
    def reading(self) -> str:
        """The design and rules that are not the default ("default" if none)."""
        return ",".join(x for x in (self.design, self.rules) if x) or "default"

    def mean(self, name: str) -> float:
        """Time average of one sampled share."""
        values: list[float] = getattr(self, name)
        return float(np.mean(values)) if values else 0.0


def behaviors_of(label: str, trained: dict[str, Any] | None) -> ForagingBehaviors:
    """The trained behaviors, or the hand-coded ones of the same controllers' design."""
    if label == HAND_CODED:
        if trained is None:
            return hand_coded_behaviors()
        return hand_coded_behaviors(ForagingBehaviors.from_dict(trained).design)
    if trained is None:
        raise HitabError("the trained behaviors are needed (--behaviors FILE)")
    return ForagingBehaviors.from_dict(trained)


def _state(rt: Runtime, automaton: str, state: str) -> tuple[int, int]:
    """Where ``automaton``'s ``state`` shows in a level's stacks: (the root's state running
    ``automaton``, or -1 when the root is ``automaton`` itself; the index of ``state``)."""
    root = rt.program.nodes[0].automaton
    if root.name == automaton:
        return -1, root.index(state)
    own = next(
        (i for i, s in enumerate(root.states) if s.run is not None and s.run.name == automaton),
        None,
    )
    node = next((n for n in rt.program.nodes if n.automaton.name == automaton), None)
    if own is None or node is None:
        return -2, -1  # this level never runs it
    return own, node.automaton.index(state)


def _gathering(h: Hierarchy) -> list[tuple[int, np.ndarray]]:
    """Per controller level ``k`` (1 first): ``(k, controllers gathering on their own)``."""
    out = []
    for k in range(1, len(h.runtimes)):
        rt = h.runtimes[k]
        own, gather = _state(rt, control_forage_name(k), "gather")
        stacks = rt.stacks()
        if own == -1:
            mine = np.flatnonzero(stacks[:, 0] == gather)
        elif own >= 0 and stacks.shape[1] > 1:
            mine = np.flatnonzero((stacks[:, 0] == own) & (stacks[:, 1] == gather))
        else:
            mine = np.zeros(0, dtype=np.intp)
        out.append((k, mine))
    return out


def occupancy(
    setup: str,
    structure: str,
    label: str,
    trained: dict[str, Any] | None,
    *,
    steps: int,
    seed: int,
    every: int,
    rules: dict[str, str] | None = None,
) -> Occupancy:
    """Run one setup and structure with ``label`` behaviors under ``rules``
    (:meth:`Rules.to_dict`; default: the default rules), sampling every ``every`` steps."""
    s = SETUPS[setup]
    the_rules = Rules.from_dict(rules or {})
    branching = parse_structure(structure)
    world = s.field.world(seed, rules=the_rules)
    behaviors = behaviors_of(label, trained)
    h = build_hierarchy(world, behaviors, branching)
    own = None
    if len(branching) >= 2:
        own = _state(h.runtimes[1], control_forage_name(1), "gather")[0]
    gathers = np.zeros(0, dtype=np.intp)
    if branching:
        # Under a controller the agents' root has a state per command; those running the
        # design's gather behavior (goto or join, of a held box) are the gathering.
        gather = behaviors.design.gather
        agent_root = h.runtimes[0].program.nodes[0].automaton
        gathers = np.array(
            [i for i, st in enumerate(agent_root.states) if st.run and st.run.name == gather],
            dtype=np.intp,
        )
    needs = sorted({int(k) for k in world.box_need})
    series: dict[str, list[Any]] = {name: [] for name in (*SHARES, "times", "collected", "waits")}
    by_need: dict[str, list[float]] = {str(k): [] for k in needs}
    back = max(1, STALL_STEPS // every)
    history: list[np.ndarray] = []
    started: dict[tuple[int, int], int] = {}
    lasted: list[int] = []
    last_delivery, drought = 0, 0
    for t in range(1, steps + 1):
        before = world.collected
        h.step()
        if world.collected != before:
            drought = max(drought, t - last_delivery)
            last_delivery = t
        if t % every:
            continue
        n = world.n_agents
        held = world.attached >= 0
        series["times"].append(t)
        roots = h.runtimes[1].stacks()[:, 0] if own is not None else None
        series["commanded"].append(float(np.mean(roots != own)) if roots is not None else 0.0)
        series["gathering"].append(float(np.isin(h.runtimes[0].stacks()[:, 0], gathers).mean()))
        series["holding"].append(float(held.mean()))
        waiting = world.waiting()
        series["waiting"].append(float(waiting.mean()))
        need = np.where(held, world.box_need[np.maximum(world.attached, 0)], 0)
        for k in needs:
            by_need[str(k)].append(float(np.mean(need == k)))
        history.append(world.pos.copy())
        if len(history) > back:
            moved = np.hypot(*(history[-1] - history[-1 - back]).T)
            series["stalled"].append(float(np.mean(moved < STALL_DISTANCE)))
            history.pop(0)
        else:
            series["stalled"].append(0.0)
        stranded, waits = _stranded(h, world, waiting, started, lasted, t)
        series["stranded"].append(stranded / n)
        series["waits"].append(waits)
        series["collected"].append(world.collected)
    drought = max(drought, steps - last_delivery)
    return Occupancy(
        setup,
        structure,
        label,
        seed,
        steps,
        series["times"],
        series["commanded"],
        series["gathering"],
        series["holding"],
        series["waiting"],
        series["collected"],
        the_rules.changes,
        series["stalled"],
        series["stranded"],
        series["waits"],
        by_need,
        {str(k): v for k, v in sorted(world.collected_by_need.items())},
        drought,
        lasted,
        behaviors.design.changes,
    )


def _stranded(
    h: Hierarchy,
    world: Foraging,
    waiting: np.ndarray,
    started: dict[tuple[int, int], int],
    lasted: list[int],
    t: int,
) -> tuple[int, bool]:
    """The agents stranded away from their gathering now, and whether some gathering waits
    for one; keeps ``started`` (when each gathering began) and ``lasted`` (how long each that
    ended lasted) up to date."""
    count, waits = 0, False
    now: set[tuple[int, int]] = set()
    for k, controllers in _gathering(h):
        if controllers.size == 0:
            continue
        layer = h.layers[k - 1]
        agents = picked(layer, controllers, k >= 2)[0]
        box = np.where(agents >= 0, world.attached[np.maximum(agents, 0)], -1)
        leaves = layer.leaves[controllers]
        held = world.attached[leaves]
        away = (held >= 0) & (held != box[:, None]) & waiting[leaves]
        count += int(away.sum())
        waits = waits or bool(away.any())
        now.update((k, int(c)) for c in controllers)
    for key in now - set(started):
        started[key] = t
    for key in set(started) - now:
        lasted.append(t - started.pop(key))
    return count, waits


def _pct_by_need(rows: Sequence[Occupancy], need: str) -> str:
    """The share of agents holding a box of ``need``, averaged over time and rows."""
    return (
        f"{100 * float(np.mean([np.mean(o.holding_by_need.get(need, [0.0])) for o in rows])):.0f} %"
    )


def table(rows: Sequence[Occupancy]) -> list[str]:
    """A markdown table of occupancy runs: one row per (structure, behaviors, rules), the
    shares averaged over time and over the rows' seeds."""
    groups: dict[tuple[str, str, str], list[Occupancy]] = {}
    for o in rows:
        groups.setdefault((o.structure, o.behaviors, o.reading), []).append(o)
    needs = sorted({k for o in rows for k in o.holding_by_need}, key=int)
    lines = [
        "| structure | behaviors | reading | seeds | level-1 groups commanded from above "
        "| agents gathering | agents holding a box (of which, by need) | agents waiting at a "
        "box that lacks holders | agents stalled | agents stranded away from their gathering "
        "| samples at which a gathering waits for a stranded agent | longest stretch without "
        "a delivery (steps) | boxes by the end (by need; need-weighted) |",
        "| --- | --- | --- | ---: |" + " ---: |" * 9,
    ]
    for (structure, behaviors, reading), mine in groups.items():

        def pct(name: str, group: list[Occupancy] = mine) -> str:
            return f"{100 * float(np.mean([o.mean(name) for o in group])):.0f} %"

        held = ", ".join(f"{k}: {_pct_by_need(mine, k)}" for k in needs)
        waits = 100 * float(np.mean([sum(o.team_waits) / max(len(o.team_waits), 1) for o in mine]))
        drought = float(np.mean([o.drought for o in mine]))
        boxes = float(np.mean([o.collected[-1] if o.collected else 0 for o in mine]))
        by_need = {
            k: float(np.mean([o.by_need.get(k, 0) for o in mine]))
            for k in sorted({k for o in mine for k in o.by_need}, key=int)
        }
        need_text = ", ".join(f"{k}: {v:.1f}" for k, v in by_need.items())
        lines.append(
            f"| {structure} | {behaviors} | {reading} | {len(mine)} | "
            f"{pct('commanded')} | {pct('gathering')} | {pct('holding')} ({held}) | "
            f"{pct('waiting')} | {pct('stalled')} | {pct('stranded')} | {waits:.0f} % | "
            f"{drought:,.0f} | {boxes:.1f} ({need_text}; {need_weighted(by_need):.0f}) |"
        )
    return lines


__all__ = [
    "HAND_CODED",
    "SHARES",
    "STALL_DISTANCE",
    "STALL_STEPS",
    "TRAINED",
    "Occupancy",
    "behaviors_of",
    "occupancy",
    "table",
]
