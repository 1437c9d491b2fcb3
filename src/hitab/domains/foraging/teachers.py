"""Box foraging: the automata's drafts, their scripted teachers, and the controllers' statistics.

Every automaton of the box-foraging experiments (dissertation section 7.4) is drafted here and
scripted by one rule (:class:`~hitab.runtime.policies.Script`). The rule is the scripted teacher
that trains the automaton (:mod:`hitab.domains.foraging.training`) and, run directly, the
hand-coded equivalent the trained automaton is compared with.

Agents (library in training order):

- ``wander``: a random walk, one probabilistic leaf per state biased to ``forward``;
- ``goto(X)``: servo to X with ``forward``/``rotate-left``/``rotate-right``, then ``done``;
- ``return-with-box``: ``goto(box)``, ``grab-box``, ``goto(deposit)`` while holding the box, then
  ``release-box-and-finish`` and the flag ``finished`` once the box is delivered (``failed`` when
  no box is in sight);
- ``join(X)``: let go of a box held away from X (one held next to X is kept), then ``goto(X)``
  and ``done``. This one is not in the dissertation: controllers command it instead of
  ``goto(X)``, because an agent holding a box too heavy to move cannot walk anywhere, so a
  subordinate that held some other box would never arrive and its group would wait forever;
- ``forage``: ``wander`` until a box is in sight, then ``return-with-box`` until it is finished or
  failed.

Controllers (the same features and targets at every level, statistics over the agents under
each controller; :func:`controller_spec`):

- ``control-forage-1`` (level 1): ``forage`` until someone is attached to a box, then
  ``gather``: ``goto(closest-attached-agent)`` (or ``join``, by the :class:`Design`) until
  everyone is done (or, by the design's ``until``, enough agents are at the box, or a holder has
  waited long enough), then ``return-with-box`` until someone is finished, then ``release-box``
  and ``forage`` again;
- ``control-forage-N`` (levels N >= 2, one script, renamed per level by :func:`for_level`): run
  the level below's ``control-forage`` until someone needs help (holds a box that needs more
  agents than one subordinate commands; with ``help="lacking"`` also fewer holders than it
  needs), then ``gather`` at ``biggest-attached-agent`` until everyone is done, then
  ``return-with-box`` while help is needed.
"""

from __future__ import annotations

import math

import numpy as np

from hitab.domains.foraging import kernels
from hitab.domains.foraging.design import Design
from hitab.domains.foraging.world import BOX, DEPOSIT, Foraging
from hitab.model.automaton import Automaton, State, StateKind
from hitab.model.behaviors import TargetSpec
from hitab.model.compiled import CompiledFeature
from hitab.model.features import BOOLEAN, FeatureSpec, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import SUPERIOR_TARGET, World
from hitab.runtime.jit import kernel
from hitab.runtime.policies import Decision, Features, Script, signed_angle
from hitab.teams import statistics
from hitab.teams.hierarchy import ControllerSpec

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG

ARRIVE = 1.5
"""``goto(X)`` is done within this distance of X."""
AIM = 0.15
"""``goto(X)`` steps forward while X is within this many radians of straight ahead (more than
half a turn step, so that turning can always bring X into the cone)."""
GRAB_AT = 4.0
"""``return-with-box`` grabs once the box's edge is this close (the grab range is 5)."""
REACH = 15.0
"""``join(X)`` keeps a box held within this distance of X (X is at the same box)."""
NEAR_HOME = 25.0
"""A box lost this close to the deposit was delivered: ``return-with-box`` finishes."""
WANDER_MIX = {"forward": 0.94, "left": 0.03, "right": 0.03}
"""The random walk the teacher demonstrates and the hand-coded ``wander`` runs."""
CLOSEST = "closest-attached-agent"
BIGGEST = "biggest-attached-agent"
ENOUGH = "enough-at-the-box"
"""The controllers' feature of ``until=enough``."""
WAITED = "someone-waited"
"""The controllers' feature of ``until=T`` (a timeout)."""


def _on(f: Features, name: str) -> np.ndarray:
    return np.asarray(f[name] > 0.5)


def _over(f: Features) -> np.ndarray:
    """The gathering is over: everyone is done, or the design's ``until`` feature holds."""
    over = _on(f, "everyone-is-done")
    for extra in (ENOUGH, WAITED):
        if extra in f:
            over = over | _on(f, extra)
    return over


def _until(design: Design | None) -> tuple[Ref, ...]:
    """The feature the design's ``until`` adds to the controllers' drafts (none by default)."""
    d = design or Design()
    if d.until == "enough":
        return (Ref(ENOUGH),)
    return (Ref(WAITED),) if d.timeout is not None else ()


def _ix(draft: Automaton, *names: str) -> tuple[int, ...]:
    """State indices of ``draft``, for the compiled rules (which choose by index)."""
    return tuple(draft.index(n) for n in names)


# -- agents ----------------------------------------------------------------------------------


def wander_draft() -> Automaton:
    """``wander``: three basic behaviors and no features (single-leaf trees)."""
    return Automaton(
        "wander",
        (
            State("start", S),
            State("forward", B, Ref("forward")),
            State("left", B, Ref("rotate-left")),
            State("right", B, Ref("rotate-right")),
        ),
    )


def goto_draft() -> Automaton:
    """``goto(X)``: servo with the distance and bearing of X."""
    return Automaton(
        "goto",
        (
            State("start", S),
            State("forward", B, Ref("forward")),
            State("left", B, Ref("rotate-left")),
            State("right", B, Ref("rotate-right")),
            State("done", F),
        ),
        (Ref("distance-to", ("X",)), Ref("direction-to", ("X",))),
        ("X",),
    )


def goto_rule(state: str, f: Features) -> Decision:
    """Done when close; forward when X is ahead; otherwise turn toward X."""
    d = f["distance-to(X)"]
    a = signed_angle(f["direction-to(X)"])
    return Decision(((d < ARRIVE, "done"), (np.abs(a) <= AIM, "forward"), (a > 0, "left")), "right")


_G_FORWARD, _G_LEFT, _G_RIGHT, _G_DONE = _ix(goto_draft(), "forward", "left", "right", "done")


@kernel
def goto_compiled(state: int, x: FloatArray) -> int:
    """:func:`goto_rule` for one row ``(distance-to(X), direction-to(X))``."""
    a = x[1] - 2 * math.pi if x[1] > math.pi else x[1]
    if x[0] < ARRIVE:
        return _G_DONE
    if abs(a) <= AIM:
        return _G_FORWARD
    return _G_LEFT if a > 0 else _G_RIGHT


def return_with_box_draft() -> Automaton:
    """``return-with-box``: approach, grab, pull home, release and finish."""
    return Automaton(
        "return-with-box",
        (
            State("start", S),
            State("approach", A, Ref("goto", (BOX,))),
            State("grab", B, Ref("grab-box")),
            State("pull", A, Ref("goto", (DEPOSIT,))),
            State("release", B, Ref("release-box-and-finish")),
            State("finished", F),
            State("failed", F),
        ),
        (
            Ref("i-can-see-a-box"),
            Ref("i-am-attached-to-a-box"),
            Ref("distance-to", (BOX,)),
            Ref("distance-to", (DEPOSIT,)),
        ),
    )


def return_with_box_rule(state: str, f: Features) -> Decision:
    """Hold on and pull home; once the box is gone near home, release and finish."""
    see = _on(f, "i-can-see-a-box")
    held = _on(f, "i-am-attached-to-a-box")
    if state == "pull":
        lost = ~held & (f["distance-to(deposit)"] > NEAR_HOME)
        return Decision(((lost, "failed"), (~held, "release")), "pull")
    if state == "release":
        return Decision((), "finished")
    close = f["distance-to(box)"] <= GRAB_AT
    return Decision(((held, "pull"), (~see, "failed"), (close, "grab")), "approach")


_R_APPROACH, _R_GRAB, _R_PULL, _R_RELEASE, _R_FINISHED, _R_FAILED = _ix(
    return_with_box_draft(), "approach", "grab", "pull", "release", "finished", "failed"
)


@kernel
def return_with_box_compiled(state: int, x: FloatArray) -> int:
    """:func:`return_with_box_rule` for one row (see, held, distance-to box, to deposit)."""
    see, held = x[0] > 0.5, x[1] > 0.5
    if state == _R_PULL:
        if not held and x[3] > NEAR_HOME:
            return _R_FAILED
        return _R_RELEASE if not held else _R_PULL
    if state == _R_RELEASE:
        return _R_FINISHED
    if held:
        return _R_PULL
    if not see:
        return _R_FAILED
    return _R_GRAB if x[2] <= GRAB_AT else _R_APPROACH


def join_draft() -> Automaton:
    """``join(X)``: let go of a box held away from X, then go to X."""
    return Automaton(
        "join",
        (
            State("start", S),
            State("release", B, Ref("release-box")),
            State("go", A, Ref("goto", ("X",))),
            State("done", F),
        ),
        (Ref("i-am-attached-to-a-box"), Ref("distance-to", ("X",)), Ref("done")),
        ("X",),
    )


def join_rule(state: str, f: Features) -> Decision:
    """Keep a box held next to X; release one held elsewhere; go to X; done on arrival."""
    held = _on(f, "i-am-attached-to-a-box")
    d = f["distance-to(X)"]
    if state == "go":
        return Decision(((_on(f, "done"), "done"),), "go")
    if state == "release":
        return Decision(((d < ARRIVE, "done"),), "go")
    return Decision(((held & (d <= REACH), "done"), (held, "release"), (d < ARRIVE, "done")), "go")


_J_RELEASE, _J_GO, _J_DONE = _ix(join_draft(), "release", "go", "done")


@kernel
def join_compiled(state: int, x: FloatArray) -> int:
    """:func:`join_rule` for one row (held, distance-to(X), done)."""
    held, d = x[0] > 0.5, x[1]
    if state == _J_GO:
        return _J_DONE if x[2] > 0.5 else _J_GO
    if state == _J_RELEASE:
        return _J_DONE if d < ARRIVE else _J_GO
    if held and d <= REACH:
        return _J_DONE
    if held:
        return _J_RELEASE
    return _J_DONE if d < ARRIVE else _J_GO


def forage_draft() -> Automaton:
    """``forage``: wander, and return with any box seen."""
    return Automaton(
        "forage",
        (
            State("start", S),
            State("wander", A, Ref("wander")),
            State("return", A, Ref("return-with-box")),
        ),
        (Ref("i-can-see-a-box"), Ref("flag", ("finished",)), Ref("failed")),
    )


def forage_rule(state: str, f: Features) -> Decision:
    """Return with a box as soon as one is in sight; wander again once finished or failed."""
    if state == "return":
        over = _on(f, "flag(finished)") | _on(f, "failed")
        return Decision(((over, "wander"),), "return")
    return Decision(((_on(f, "i-can-see-a-box"), "return"),), "wander")


_F_WANDER, _F_RETURN = _ix(forage_draft(), "wander", "return")


@kernel
def forage_compiled(state: int, x: FloatArray) -> int:
    """:func:`forage_rule` for one row (see, flag(finished), failed)."""
    if state == _F_RETURN:
        return _F_WANDER if x[1] > 0.5 or x[2] > 0.5 else _F_RETURN
    return _F_RETURN if x[0] > 0.5 else _F_WANDER


AGENT_SCRIPTS: tuple[Script, ...] = (
    Script(wander_draft(), mix=WANDER_MIX, keep_every=1),
    Script(goto_draft(), goto_rule, stateless=True, compiled=goto_compiled),
    Script(return_with_box_draft(), return_with_box_rule, compiled=return_with_box_compiled),
    Script(join_draft(), join_rule, compiled=join_compiled),
    Script(forage_draft(), forage_rule, compiled=forage_compiled),
)
"""The agents' scripts, in training order (each automaton runs only earlier ones)."""


# -- controllers ------------------------------------------------------------------------------


def control_forage_name(level: int) -> str:
    """Library name of the level-``level`` controllers' automaton."""
    return f"control-forage-{level}"


def control_forage_1_draft(design: Design | None = None) -> Automaton:
    """``control-forage-1``: the level-1 controllers' automaton."""
    gather = (design or Design()).gather
    return Automaton(
        control_forage_name(1),
        (
            State("start", S),
            State("forage", B, Ref("forage")),
            State("gather", B, Ref(gather, (CLOSEST,))),
            State("return", B, Ref("return-with-box")),
            State("release", B, Ref("release-box")),
        ),
        (
            Ref("someone-is-attached-to-a-box"),
            Ref("everyone-is-done"),
            Ref("someone-is-finished"),
            Ref("someone-failed"),
            *_until(design),
        ),
    )


def control_forage_1_rule(state: str, f: Features) -> Decision:
    """Forage; gather at the box found; pull it home; release and forage again."""
    held = _on(f, "someone-is-attached-to-a-box")
    done = _over(f)
    finished = _on(f, "someone-is-finished")
    failed = _on(f, "someone-failed")
    if state == "gather":
        return Decision(((~held, "forage"), (done, "return")), "gather")
    if state == "return":
        return Decision(
            ((finished, "release"), (failed & held, "gather"), (failed, "forage")), "return"
        )
    if state == "forage":
        return Decision(((held, "gather"),), "forage")
    return Decision((), "forage")  # start and release


_C_FORAGE, _C_GATHER, _C_RETURN, _C_RELEASE = _ix(
    control_forage_1_draft(), "forage", "gather", "return", "release"
)


@kernel
def control_forage_1_compiled(state: int, x: FloatArray) -> int:
    """:func:`control_forage_1_rule` for one row (attached, done, finished, failed, and the
    design's ``until`` feature if it has one)."""
    held, finished, failed = x[0] > 0.5, x[2] > 0.5, x[3] > 0.5
    done = x[1] > 0.5 or (x.size > 4 and x[4] > 0.5)
    if state == _C_GATHER:
        return _C_FORAGE if not held else (_C_RETURN if done else _C_GATHER)
    if state == _C_RETURN:
        if finished:
            return _C_RELEASE
        if failed:
            return _C_GATHER if held else _C_FORAGE
        return _C_RETURN
    if state == _C_FORAGE:
        return _C_GATHER if held else _C_FORAGE
    return _C_FORAGE


def control_forage_upper_draft(level: int = 2, design: Design | None = None) -> Automaton:
    """``control-forage-N`` for a level N >= 2."""
    gather = (design or Design()).gather
    if level < 2:
        raise ValueError(f"the upper controllers' automaton is for levels >= 2, got {level}")
    return Automaton(
        control_forage_name(level),
        (
            State("start", S),
            State("control", B, Ref(control_forage_name(level - 1))),
            State("gather", B, Ref(gather, (BIGGEST,))),
            State("return", B, Ref("return-with-box")),
        ),
        (
            Ref("someone-needs-help"),
            Ref("everyone-is-done"),
            Ref("someone-is-finished"),
            Ref("someone-failed"),
            *_until(design),
        ),
    )


def control_forage_upper_rule(state: str, f: Features) -> Decision:
    """Let the level below forage; when a box needs more than one subordinate, bring everyone."""
    help_ = _on(f, "someone-needs-help")
    done = _over(f)
    over = _on(f, "someone-is-finished") | _on(f, "someone-failed")
    if state == "gather":
        return Decision(((~help_, "control"), (done, "return")), "gather")
    if state == "return":
        return Decision(((~help_, "control"), (over, "gather")), "return")
    if state == "control":
        return Decision(((help_, "gather"),), "control")
    return Decision((), "control")


_U_CONTROL, _U_GATHER, _U_RETURN = _ix(control_forage_upper_draft(), "control", "gather", "return")


@kernel
def control_forage_upper_compiled(state: int, x: FloatArray) -> int:
    """:func:`control_forage_upper_rule` for one row (help, done, finished, failed, and the
    design's ``until`` feature if it has one)."""
    help_, over = x[0] > 0.5, x[2] > 0.5 or x[3] > 0.5
    done = x[1] > 0.5 or (x.size > 4 and x[4] > 0.5)
    if state == _U_GATHER:
        return _U_CONTROL if not help_ else (_U_RETURN if done else _U_GATHER)
    if state == _U_RETURN:
        return _U_CONTROL if not help_ else (_U_GATHER if over else _U_RETURN)
    if state == _U_CONTROL:
        return _U_GATHER if help_ else _U_CONTROL
    return _U_CONTROL


def for_level(upper: Automaton, level: int) -> Automaton:
    """The level-2 form of ``control-forage-N`` renamed for ``level`` (examples unchanged)."""
    states = tuple(
        State(s.name, s.kind, Ref(control_forage_name(level - 1))) if s.name == "control" else s
        for s in upper.states
    )
    return upper.replace(name=control_forage_name(level), states=states)


def controller_scripts(levels: int, design: Design | None = None) -> tuple[Script, ...]:
    """The controllers' scripts for a hierarchy with ``levels`` controller levels."""
    out = [
        Script(
            control_forage_1_draft(design),
            control_forage_1_rule,
            compiled=control_forage_1_compiled,
        )
    ]
    out += [
        Script(
            control_forage_upper_draft(k, design),
            control_forage_upper_rule,
            compiled=control_forage_upper_compiled,
        )
        for k in range(2, levels + 1)
    ]
    return tuple(out)


def _foraging(world: World) -> Foraging:
    if not isinstance(world, Foraging):
        raise ValueError(f"foraging controllers over world {world.name!r}")
    return world


def _held(world: World) -> np.ndarray:
    return np.asarray(_foraging(world).attached >= 0)


def _needs_help(world: World, idx: IntArray, lacking: bool) -> FloatArray:
    """Some agent under me holds a box that one subordinate cannot pull (it needs more agents
    than each of my subordinates commands); with ``lacking`` (``help="lacking"``), also a box
    that fewer agents than it needs hold now.

    Without the second condition every controller with an agent on a big box keeps calling all
    its agents to it after the box has enough holders and moves (with 625 agents, four groups
    of 125 were seen converging on the one box for 125).
    """
    layer = statistics.controller_layer(world)
    base = _foraging(layer.base)
    need = layer.per_pass(("foraging:need", lacking), lambda: _held_need(base, lacking))
    most = layer.leaf_values(need, idx).max(axis=1)
    return np.asarray(most > statistics.agents_per_subordinate(layer), dtype=np.float64)


def _held_need(base: Foraging, lacking: bool) -> IntArray:
    """Per agent: the need of the box it holds (with ``lacking``, only if that box lacks
    holders), else 0."""
    held = base.waiting() if lacking else base.attached >= 0
    return np.where(held, base.box_need[np.maximum(base.attached, 0)], 0)


def picked(world: World, idx: IntArray, biggest: bool) -> tuple[IntArray, FloatArray]:
    """The attached agent each controller of ``idx`` gathers at, and its agents' centroid.

    The attached agent closest to the centroid of the controller's agents (among those holding
    the largest box, when ``biggest``).

    Returns:
        agent indices of shape (len(idx),), -1 where no agent under the controller holds a box,
        and the centroids, shape (len(idx), 2).
    """
    layer = statistics.controller_layer(world)
    base = _foraging(layer.base)
    pos = layer.leaf_values(base.pos, idx)
    centre = pos.sum(axis=1) / pos.shape[1]  # the mean, without np.mean's overhead
    held = layer.leaf_values(base.attached, idx)
    d = pos - centre[:, None, :]
    gap = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]  # a sum over the short last axis is slow
    score = np.where(held >= 0, gap, np.inf)
    if biggest:
        need = np.where(held >= 0, base.box_need[np.maximum(held, 0)], 0)
        score = np.where(need == need.max(axis=1, keepdims=True), score, np.inf)
    best = score.argmin(axis=1)
    rows = np.arange(len(idx))
    agents = layer.leaf_values(np.arange(base.n_agents), idx)[rows, best]
    found = np.isfinite(score[rows, best])
    return np.where(found, agents, -1), centre


def _pick(world: World, idx: IntArray, biggest: bool) -> FloatArray:
    """Position of an attached agent under each controller (:func:`picked`): shape
    (len(idx), 2); the centroid of the controller's agents when no agent is attached."""
    agents, centre = picked(world, idx, biggest)
    base = _foraging(statistics.controller_layer(world).base)
    out: FloatArray = np.where(
        (agents >= 0)[:, None], base.pos.take(np.maximum(agents, 0), axis=0), centre
    )
    return out


def _enough(world: World, idx: IntArray) -> FloatArray:
    """``enough-at-the-box``: the agents at the box each controller gathers at (its agents
    that are done, and every agent that holds that box, of any group) are at least its need.

    The box is the one :func:`picked` points to: of the closest attached agent at level 1, of
    the biggest at levels >= 2, as the controllers' ``gather`` states point.
    """
    layer = statistics.controller_layer(world)
    base = _foraging(layer.base)
    agents = picked(world, idx, layer.level >= 2)[0]
    box = np.where(agents >= 0, base.attached[np.maximum(agents, 0)], -1)
    held = base.attached >= 0
    holders = np.bincount(base.attached[held], minlength=base.box_need.size)
    done = layer.leaf_values(statistics.agent_runtime(layer).child_flag("done"), idx)
    elsewhere = layer.leaf_values(base.attached, idx) != box[:, None]
    count = holders[np.maximum(box, 0)] + (done & elsewhere).sum(axis=1)
    enough = (box >= 0) & (count >= base.box_need[np.maximum(box, 0)])
    return np.asarray(enough, dtype=np.float64)


def _until_features(design: Design) -> tuple[FeatureSpec, ...]:
    """The controllers' feature of the design's ``until`` (none for ``everyone``)."""
    if design.until == "enough":

        def rows(world: World, args: tuple[str, ...]) -> list[int]:
            layer = statistics.controller_layer(world)
            return [layer.flag_row("done"), layer.level]

        return (
            FeatureSpec(
                ENOUGH,
                BOOLEAN,
                lambda layer, idx, args: _enough(layer, idx),
                (),
                "the agents at the box I gather at (mine that are done, and its holders) are "
                "as many as it needs",
                CompiledFeature(kernels.enough_at_the_box, rows),
            ),
        )
    steps = design.timeout
    if steps is None:
        return ()

    def long_wait(world: World) -> np.ndarray:
        return np.asarray(_foraging(world).waited >= steps)

    return (
        statistics.any_leaf(
            WAITED,
            long_wait,
            f"an agent under me has held a box that lacks holders for {steps} steps",
            CompiledFeature(kernels.someone_waited, lambda world, args: [steps]),
        ),
    )


def controller_spec(design: Design | None = None) -> ControllerSpec:
    """Features and targets of the foraging controllers (the same at every level)."""
    d = design or Design()
    lacking = d.help == "lacking"
    return ControllerSpec(
        features=(
            statistics.any_leaf(
                "someone-is-attached-to-a-box",
                _held,
                "an agent under me holds a box",
                CompiledFeature(kernels.someone_attached),
            ),
            statistics.all_leaf_flag(
                "everyone-is-done", "done", "every agent under me finished its goto or join"
            ),
            statistics.any_leaf_flag(
                "someone-is-finished", "finished", "an agent under me delivered its box"
            ),
            statistics.any_leaf_flag(
                "someone-failed", "failed", "an agent under me lost sight of its box"
            ),
            FeatureSpec(
                "someone-needs-help",
                BOOLEAN,
                lambda layer, idx, args: _needs_help(layer, idx, lacking),
                (),
                "an agent under me holds a box needing more agents than one subordinate has"
                + (", and fewer than it needs hold it" if lacking else ""),
                CompiledFeature(kernels.needs_help_lacking if lacking else kernels.needs_help),
            ),
            # Offered to trainers; no scripted controller reads it. The bound scales only.
            statistics.count_leaf_flag(
                "agents-done", "done", 5.0, "how many agents under me finished their goto or join"
            ),
            *_until_features(d),
        ),
        targets=(
            (
                TargetSpec(CLOSEST, "the attached agent closest to my agents' centroid"),
                lambda layer, idx: _pick(layer, idx, False),
            ),
            (
                TargetSpec(BIGGEST, "an agent attached to the largest box my agents hold"),
                lambda layer, idx: _pick(layer, idx, True),
            ),
        ),
        compiled_targets={
            CLOSEST: kernels.closest_attached,
            BIGGEST: kernels.biggest_attached,
        },
    )


__all__ = [
    "AGENT_SCRIPTS",
    "ARRIVE",
    "BIGGEST",
    "CLOSEST",
    "ENOUGH",
    "SUPERIOR_TARGET",
    "WAITED",
    "control_forage_1_draft",
    "control_forage_name",
    "control_forage_upper_draft",
    "controller_scripts",
    "controller_spec",
    "for_level",
    "picked",
]
