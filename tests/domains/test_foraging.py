"""The box-foraging world: physics, vision, scripts, controller statistics, runtime agreement."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from hitab.domains import check_world
from hitab.domains.foraging.design import Design
from hitab.domains.foraging.teachers import AGENT_SCRIPTS, control_forage_1_draft
from hitab.domains.foraging.teams import build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import GRAB_RANGE, NO_BOX, SPEED, VISION, Foraging
from hitab.errors import HitabError
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.runtime.policies import HandCoded, Script
from hitab.teams.hierarchy import Hierarchy

BEHAVIORS = Foraging.VOCABULARY.behaviors
ONE = np.array([0])


def do(world: Foraging, name: str, idx: np.ndarray) -> None:
    BEHAVIORS[name].step(world, idx, ())


@pytest.mark.parametrize("rules", ["", "radius=linear,leave=3,pull=walkers"])
def test_conforms_with_visible_boxes(rules: str) -> None:
    """The conformance check, in a field small enough for agents to see and grab boxes (under
    the default world rules and the others)."""
    from hitab.domains.foraging.rules import Rules

    r = Rules.parse(rules)
    check_world(lambda n, s: Foraging(n, s, size=(50.0, 50.0), boxes=(1, 2, 5), rules=r), steps=40)


def test_bad_configuration_is_a_clear_error() -> None:
    with pytest.raises(HitabError, match="too small"):
        Foraging(3, 0, size=(20.0, 20.0), boxes=(125,))
    with pytest.raises(HitabError, match="needs >= 1"):
        Foraging(3, 0, boxes=(0,))
    with pytest.raises(HitabError, match="no target 'home'"):
        Foraging(3, 0).resolve("home", ONE)


def test_grab_only_within_range_and_step_to_the_rim() -> None:
    w = Foraging(1, 0, size=(60.0, 60.0), boxes=(1,))
    w.place("box", 0, 10.0, 10.0)
    r = float(w.box_r[0])
    w.place("agent", 0, 10.0 + r + GRAB_RANGE + 0.5, 10.0)
    assert w.feature("i-can-see-a-box")[0] == 1.0
    do(w, "grab-box", ONE)
    assert w.attached[0] == -1  # seen, but out of reach
    w.place("agent", 0, 10.0 + r + GRAB_RANGE - 0.5, 10.0)
    do(w, "grab-box", ONE)
    assert w.attached[0] == 0
    np.testing.assert_allclose(w.pos[0], [10.0 + r, 10.0])
    assert w.feature("distance-to(box)")[0] == 0.0
    do(w, "release-box", ONE)
    assert w.attached[0] == -1


def test_box_moves_only_with_enough_holders_who_wait_otherwise() -> None:
    w = Foraging(3, 0, size=(80.0, 80.0), boxes=(3,))
    w.place("box", 0, 20.0, 20.0)
    for i, x in enumerate((18.0, 19.0, 21.0)):
        w.place("agent", i, x, 22.0)
    w.heading[:] = 0.0
    do(w, "grab-box", np.array([0, 1]))
    before = w.pos.copy()
    do(w, "forward", np.arange(3))
    w.advance()
    np.testing.assert_allclose(w.box_pos[0], [20.0, 20.0])
    np.testing.assert_allclose(w.pos[:2], before[:2])  # holders wait at the immobile box
    assert w.pos[2, 0] == pytest.approx(before[2, 0] + SPEED)  # a free agent walks
    do(w, "grab-box", np.array([2]))
    holders = w.pos.copy()
    do(w, "forward", np.array([0, 1]))  # two of three pull; the box moves by the mean intent
    w.advance()
    np.testing.assert_allclose(w.box_pos[0], [20.0 + 2 * SPEED / 3, 20.0])
    np.testing.assert_allclose(w.pos - holders, [[2 * SPEED / 3, 0.0]] * 3)


def test_delivery_collects_respawns_and_lets_go() -> None:
    w = Foraging(1, 4, size=(60.0, 60.0), boxes=(1,))
    r = float(w.box_r[0])
    w.place("box", 0, 30.0 + r + 3.05, 30.0)
    w.place("agent", 0, 30.0 + 2 * r + 3.05, 30.0)
    do(w, "grab-box", ONE)
    w.heading[0] = np.pi
    do(w, "forward", ONE)
    w.advance()
    assert w.collected == 1
    assert w.collected_by_need == {1: 1}
    assert w.attached[0] == -1
    assert np.hypot(*(w.box_pos[0] - w.deposit)) - r >= 20.0  # a new box, away from home
    assert w.snapshot()["collected"] == 1


def test_features_without_a_box_in_sight() -> None:
    w = Foraging(1, 0, size=(100.0, 100.0), boxes=(1,))
    w.place("box", 0, 90.0, 90.0)
    w.place("agent", 0, 10.0, 10.0)
    assert w.feature("distance-to(box)")[0] == NO_BOX
    assert w.feature("direction-to(box)")[0] == 0.0
    assert w.feature("i-can-see-a-box")[0] == 0.0
    w.heading[0] = 0.0
    assert w.feature("direction-to(deposit)")[0] == pytest.approx(np.pi / 4)
    assert w.feature("distance-to(deposit)")[0] == pytest.approx(np.hypot(40.0, 40.0))


def test_lazy_vision_equals_brute_force() -> None:
    """Rechecking only agents that may see a box, and only the rows asked for, gives exactly
    the full computation."""
    w = Foraging(60, 3, size=(70.0, 70.0), boxes=(1, 1, 2, 5))
    rng = np.random.default_rng(0)
    names = ["forward", "rotate-left", "rotate-right", "grab-box", "release-box"]
    held = 0
    for t in range(400):
        if t % 100 == 99:  # a box jumps (as after a delivery): everyone is rechecked
            w.place("box", t % 4, *rng.uniform(10.0, 60.0, size=2))
        pick = rng.integers(0, len(names) + 3, size=w.n_agents)  # mostly forward
        for k, name in enumerate(names):
            idx = np.flatnonzero((pick == k) | ((k == 0) & (pick >= len(names))))
            if idx.size:
                do(w, name, idx)
        w.advance()
        asked = None if t % 3 == 0 else np.flatnonzero(rng.random(w.n_agents) < 0.3)
        box, dist = w._vision(asked)  # some steps only some rows: the rest stay due
        rows = np.arange(w.n_agents) if asked is None else asked
        edge = np.hypot(*(w.pos[:, None, :] - w.box_pos[None]).transpose(2, 0, 1)) - w.box_r
        nearest = np.where(w.attached >= 0, w.attached, edge.argmin(axis=1))
        d = np.maximum(edge[np.arange(w.n_agents), nearest], 0.0)
        seen = (w.attached >= 0) | (d <= VISION)
        np.testing.assert_array_equal(box[rows], np.where(seen, nearest, -1)[rows])
        np.testing.assert_allclose(dist[rows], np.where(seen, d, NO_BOX)[rows], rtol=0, atol=1e-12)
        held += int((w.attached >= 0).sum())
    assert held > 0


def test_script_as_hand_coded_policy() -> None:
    goto = AGENT_SCRIPTS[1]
    names = goto.draft.state_names
    X = np.array([[1.0, 0.0], [9.0, 0.05], [9.0, 1.0], [9.0, 5.0]])
    policy = HandCoded(goto, "forward", _names(goto))
    assert [names[i] for i in policy.choose(X, np.zeros(4))] == ["done", "forward", "left", "right"]
    # A rule that reads a feature its columns do not have is an error that names it.
    blind = HandCoded(goto, "forward", ["distance-to(X)"])
    with pytest.raises(HitabError, match="reads feature"):
        blind.choose(X[:, :1], np.zeros(4))
    with pytest.raises(HitabError, match="X must have shape"):
        policy.choose(X[:, :1], np.zeros(4))


@pytest.mark.parametrize(("which", "state"), [(0, "forward"), (0, "start"), (1, "forward")])
def test_hand_coded_choose_draws_from_the_scripts_probabilities(which: int, state: str) -> None:
    """The fast ``choose`` of a mix (wander) and of a rule (goto) equals drawing from
    ``Script.proba`` with the uniforms, as a learned classifier draws from its probabilities."""
    script = AGENT_SCRIPTS[which]
    policy = HandCoded(script, state, _names(script))
    rng = np.random.default_rng(4)
    n = 500
    X = np.column_stack([rng.uniform(0, 10, n), rng.uniform(0, 2 * np.pi, n)])[
        :, : len(policy.columns)
    ]
    u = rng.random(n)
    u[:3] = [0.0, 0.94, np.nextafter(1.0, 0.0)]  # the edges of the mix's intervals
    fast = policy.choose(X, u)
    proba = script.proba(state, {c: X[:, j] for j, c in enumerate(policy.columns)}, n)
    cum = np.cumsum(proba, axis=1)
    cum[:, -1] = np.inf
    slow = np.argmax(cum > u[:, None], axis=1)
    np.testing.assert_array_equal(fast, slow)
    assert len(np.unique(fast)) > 1
    # A rule ignores the uniforms (the runtime may skip it on repeated inputs); a mix does not.
    assert policy.ignores_u == (script.mix is None)
    if policy.ignores_u:
        np.testing.assert_array_equal(policy.choose(X, rng.random(n)), fast)
    with pytest.raises(HitabError, match="u must have shape"):
        policy.choose(X, u[:-1])


def test_stateless_scripts_share_one_classifier_per_node() -> None:
    """wander (a mix) and goto (a stateless rule) get one classifier for all their states;
    state-dependent rules one per state. The runtimes agreeing on foraging (below) covers the
    vectorised runtime's single call for a shared classifier."""
    w = Foraging(5, 0, size=(60.0, 60.0), boxes=(5,))
    h = build_hierarchy(w, hand_coded_behaviors(), (5,))
    for node in h.runtimes[0].program.nodes:
        clfs = [c for c in node.classifiers if c is not None]
        distinct = len({id(c) for c in clfs})
        shared = node.automaton.name in ("wander", "goto")
        assert distinct == (1 if shared else len(clfs)), node.automaton.name
        # The vectorised runtime then decides the node's agents in one call, ungrouped.
        assert (node.shared_classifier is clfs[0]) if shared else node.shared_classifier is None
        if shared:
            node.classifiers = (None,) * len(node.classifiers)  # replaced: recomputed
            assert node.shared_classifier is None
            assert not node.has_classifiers


def _names(script: Script) -> list[str]:
    return [str(f) for f in script.draft.features]


def test_scripts_read_only_selected_features() -> None:
    bad = Script(control_forage_1_draft().replace(features=()), AGENT_SCRIPTS[4].rule)
    with pytest.raises(HitabError, match="does not select"):
        bad.proba("wander", {}, 1)


def test_hand_coded_independent_agents_collect_boxes() -> None:
    """The scripted policy solves the world: hand-coded foragers deliver light boxes."""
    w = Foraging(6, 1, size=(60.0, 60.0), boxes=(1, 1, 1, 1))
    h = build_hierarchy(w, hand_coded_behaviors())
    h.run(2500)
    assert w.collected >= 4


def test_hand_coded_controllers_collect_heavy_boxes() -> None:
    """Five agents under a hand-coded controller deliver boxes that need all five."""
    w = Foraging(5, 2, size=(60.0, 60.0), boxes=(5, 5))
    h = build_hierarchy(w, hand_coded_behaviors(), (5,))
    h.run(4000)
    assert w.collected >= 2


def _two_groups_of_holders(rules: Any = None) -> Foraging:
    w = Foraging(5, 0, size=(80.0, 80.0), boxes=(5, 5), rules=rules)
    w.place("box", 0, 15.0, 15.0)
    w.place("box", 1, 65.0, 65.0)
    w.place("agent", 0, 15.0, 17.0)
    w.place("agent", 1, 65.0, 67.0)
    do(w, "grab-box", np.array([0, 1]))
    return w


def test_join_lets_go_of_a_box_held_elsewhere() -> None:
    """Two agents of a group hold different heavy boxes: with ``gather="join"`` the group
    gathers at one of them and delivers it."""
    w = _two_groups_of_holders()
    h = build_hierarchy(w, hand_coded_behaviors(Design(gather="join")), (5,))
    for _ in range(4000):
        h.step()
        if w.collected:
            break
    assert w.collected >= 1


def test_goto_leaves_a_group_waiting_at_two_boxes() -> None:
    """The same scene with the text's ``Goto(closest-attached-agent)``: the agent holding the
    other box cannot walk (its box needs five), so the group never has everyone done and
    delivers nothing (the cost of the text's reading that the ablation measures)."""
    w = _two_groups_of_holders()
    h = build_hierarchy(w, hand_coded_behaviors(Design(gather="goto")), (5,))
    h.run(4000)
    assert w.collected == 0
    assert (w.attached[:2] == [0, 1]).all()  # both still hold their boxes
    names = [s.name for s in h.runtimes[1].program.root.states]
    assert names[int(h.stacks()[1][0, 0])] == "gather"


@pytest.mark.parametrize("help_", ["any", "lacking"])
def test_someone_needs_help_until_the_box_has_its_holders(help_: str) -> None:
    """A level-2 controller's agent holds a box for 25 (more than one group of five): help is
    needed while fewer than 25 hold it; once it has them, only under ``help="any"``; a box for
    five never needs help."""
    w = Foraging(50, 0, size=(200.0, 200.0), boxes=(25, 5))
    w.place("box", 0, 50.0, 50.0)
    w.place("box", 1, 150.0, 150.0)
    h = build_hierarchy(w, hand_coded_behaviors(Design(help=help_)), (5, 5))
    top = h.layers[1]  # two controllers, agents 0-24 and 25-49

    def help_now() -> list[float]:
        return top.feature("someone-needs-help").tolist()

    assert help_now() == [0.0, 0.0]
    w.place("agent", 30, 150.0, 152.0)
    do(w, "grab-box", np.array([30]))
    assert w.attached[30] == 1
    assert help_now() == [0.0, 0.0]
    w.place("agent", 3, 50.0, 54.0)
    do(w, "grab-box", np.array([3]))
    assert help_now() == [1.0, 0.0]
    others = np.r_[10:24, 31:41]  # 24 more, from both groups
    for i in others[:-1]:
        w.place("agent", int(i), 50.0, 54.0)
    do(w, "grab-box", others[:-1])
    assert (w.attached == 0).sum() == 24
    assert help_now() == [1.0, 1.0]
    w.place("agent", int(others[-1]), 50.0, 54.0)
    do(w, "grab-box", others[-1:])
    assert (w.attached == 0).sum() == 25
    # It has its 25 holders and moves: help is still "needed" only under the text's reading.
    assert help_now() == ([1.0, 1.0] if help_ == "any" else [0.0, 0.0])


@pytest.mark.parametrize("design", [Design(), Design("join", "lacking")], ids=lambda d: d.label)
@pytest.mark.parametrize("branching", [(), (5,), (5, 5)])
def test_runtimes_agree_on_foraging_hierarchies(branching: tuple[int, ...], design: Design) -> None:
    """Hand-coded foraging: the vectorised runtime follows the reference interpreter exactly."""

    def make(runtime: type[Runtime]) -> tuple[Foraging, Hierarchy]:
        w = Foraging(25, 7, size=(60.0, 60.0), boxes=(1, 5, 5, 25))
        return w, build_hierarchy(w, hand_coded_behaviors(design), branching, runtime=runtime)

    wr, hr = make(ReferenceInterpreter)
    wv, hv = make(VectorisedRuntime)
    for t in range(250):
        hr.step()
        hv.step()
        for a, b in zip(hr.stacks(), hv.stacks(), strict=True):
            np.testing.assert_array_equal(a, b, err_msg=f"step {t}")
    np.testing.assert_array_equal(wr.pos, wv.pos)
    np.testing.assert_array_equal(wr.attached, wv.attached)


def test_settled_nodes_skip_classification_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    """Nodes whose agents, states and features repeat a step where nothing changed skip their
    deterministic classifiers, without changing the trajectory."""
    from hitab.runtime import vectorised
    from hitab.runtime.program import Node

    monkeypatch.setenv("HITAB_BACKEND", "numpy")  # the numpy backend's loop skips nodes
    calls = [0]
    classify = vectorised._classify

    def counting(*args: Any) -> Any:
        calls[0] += 1
        return classify(*args)

    monkeypatch.setattr(vectorised, "_classify", counting)

    def run() -> tuple[int, list[np.ndarray]]:
        calls[0] = 0
        w = Foraging(25, 7, size=(60.0, 60.0), boxes=(1, 5, 5, 25))
        h = build_hierarchy(w, hand_coded_behaviors(), (5, 5))
        trace = []
        for _ in range(250):
            h.step()
            trace += [*h.stacks(), w.pos.copy(), w.attached.copy()]
        return calls[0], trace

    skipping, a = run()
    monkeypatch.setattr(Node, "deterministic", property(lambda self: False))
    full, b = run()
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert skipping < 0.8 * full  # the path is taken, often


def test_design_options_parse_and_refuse() -> None:
    assert Design.parse("") == Design() == Design("goto", "any")
    assert Design.parse("gather=join, help=lacking") == Design("join", "lacking")
    assert Design.parse(Design("join").label) == Design("join")
    assert Design.from_dict(Design("join", "lacking").to_dict()) == Design("join", "lacking")
    for bad, msg in (
        ("gather=walk", "gather must be one of goto, join"),
        ("help", "option=value"),
        ("colour=red", "unknown option"),
    ):
        with pytest.raises(HitabError, match=msg):
            Design.parse(bad)


def test_behaviors_keep_their_design() -> None:
    """Saved behaviors record their design; a file from before the options had the legacy one."""
    from hitab.domains.foraging.design import LEGACY
    from hitab.domains.foraging.teams import ForagingBehaviors

    hand = hand_coded_behaviors(Design("join", "any"))
    gather = next(s.run for s in hand.level1.states if s.name == "gather")
    assert gather is not None
    assert gather.name == "join"
    back = ForagingBehaviors.from_dict(hand.to_dict())
    assert back.design == Design("join", "any")
    old = hand.to_dict()
    del old["design"]
    assert ForagingBehaviors.from_dict(old).design == LEGACY


# -- the open world rules (hitab.domains.foraging.rules) and the gathering's end -------------


def test_rules_parse_label_and_refuse() -> None:
    from hitab.domains.foraging.rules import Rules

    assert Rules.parse("") == Rules() == Rules("0.6sqrt", 0, "mean")
    assert Rules.parse("leave=100, radius=2sqrt") == Rules("2sqrt", 100, "mean")
    assert Rules().label == "radius=0.6sqrt,leave=never,pull=mean"
    assert Rules().changes == ""
    assert Rules().to_dict() == {}
    assert Rules(pull="walkers", leave=5).changes == "leave=5,pull=walkers"
    assert Rules.from_dict(Rules("linear", 7, "walkers").to_dict()) == Rules("linear", 7, "walkers")
    for bad, msg in (
        ("radius=huge", "radius must be one of 0.6sqrt, 2sqrt, linear"),
        ("leave=0", "leave must be 'never' or a number"),
        ("leave=soon", "leave must be 'never' or a number"),
        ("pull", "option=value"),
        ("colour=red", "unknown option"),
    ):
        with pytest.raises(HitabError, match=msg):
            Rules.parse(bad)
    assert Design.parse("until=enough").until == "enough"
    assert Design(until="300").timeout == 300
    assert Design().label == "gather=goto,help=any"  # as before the option existed
    assert Design(until="300").label == "gather=goto,help=any,until=300"
    with pytest.raises(HitabError, match="until must be one of everyone, enough or a number"):
        Design.parse("until=later")


@pytest.mark.parametrize(
    ("radius", "expected"),
    [("0.6sqrt", 0.6 * np.sqrt([5, 25, 125])), ("2sqrt", 2 * np.sqrt([5, 25, 125])),
     ("linear", np.array([5, 25, 125]) / (2 * np.pi))],
)  # fmt: skip
def test_box_radius_rule_sets_the_boxes_and_what_is_seen(radius: str, expected: Any) -> None:
    """Each radius reading gives its radii; vision is to the edge, so a bigger box is seen
    from farther away."""
    from hitab.domains.foraging.rules import Rules

    w = Foraging(1, 0, size=(255.0, 225.0), boxes=(5, 25, 125), rules=Rules(radius=radius))
    np.testing.assert_allclose(w.box_r, expected)
    w.place("box", 1, 100.0, 100.0)
    w.place("box", 2, 220.0, 60.0)
    w.place("box", 0, 30.0, 190.0)
    w.place("agent", 0, 100.0 + 14.0, 100.0)  # 14 from the centre of the box for 25
    seen = w.feature("i-can-see-a-box")[0] == 1.0
    assert seen == (radius == "2sqrt")  # only the 2 sqrt(k) box is that big
    assert seen == (14.0 - expected[1] <= VISION)


def _holders(rules: Any, need: int = 3, n: int = 3) -> Foraging:
    """``n`` agents facing east next to a box needing ``need``; all but the last grab it."""
    w = Foraging(n, 0, size=(80.0, 80.0), boxes=(need,), rules=rules)
    w.place("box", 0, 20.0, 20.0)  # away from the deposit at the centre
    for i in range(n):
        w.place("agent", i, 20.0 - 1.0 + 0.5 * i, 22.0)
    w.heading[:] = 0.0
    do(w, "grab-box", np.arange(n - 1))
    return w


def test_a_waiting_holder_that_tries_to_walk_lets_go_after_leave_steps() -> None:
    """``leave=N``: a holder of a box that lacks holders, trying to step forward, lets go at
    its N-th try and walks; one that only turns keeps holding; under ``never`` it waits."""
    from hitab.domains.foraging.rules import Rules

    w = _holders(Rules(leave=4))
    held = w.pos.copy()
    for k in range(1, 4):
        do(w, "forward", np.array([0]))  # agent 0 tries to walk away
        do(w, "rotate-left", np.array([1]))  # agent 1 only turns
        w.advance()
        assert w.attached[:2].tolist() == [0, 0]
        assert w.strained[:2].tolist() == [k, 0]
        assert w.waited[:2].tolist() == [k, k]
        np.testing.assert_array_equal(w.pos[:2], held[:2])  # both wait at the immobile box
    do(w, "forward", np.array([0]))
    w.advance()
    assert w.attached[:2].tolist() == [-1, 0]  # the fourth try: agent 0 let go
    assert w.pos[0, 0] == pytest.approx(held[0, 0] + SPEED)  # and walked off
    assert w.waited[:2].tolist() == [0, 4]
    np.testing.assert_array_equal(w.box_pos[0], [20.0, 20.0])  # the box stays where it was
    never = _holders(Rules())
    for _ in range(50):
        do(never, "forward", np.array([0]))
        never.advance()
    assert never.attached[0] == 0
    assert never.strained[0] == 50


def test_leave_does_not_touch_the_holders_of_a_box_that_moves() -> None:
    from hitab.domains.foraging.rules import Rules

    w = _holders(Rules(leave=1), need=2)
    do(w, "grab-box", np.array([1]))  # two holders for a box needing two: it moves
    for _ in range(5):
        do(w, "forward", np.array([0, 1]))
        w.advance()
    assert w.attached[:2].tolist() == [0, 0]
    assert w.waited[:2].tolist() == [0, 0]
    assert w.box_pos[0, 0] == pytest.approx(20.0 + 5 * SPEED)


def test_pull_rule_sets_the_speed_of_a_box_with_its_holders() -> None:
    """``pull=mean``: a box moves by the mean of every holder's step (a turning holder slows
    it); ``pull=walkers``: by the mean of the stepping holders' steps."""
    from hitab.domains.foraging.rules import Rules

    for pull, speed in (("mean", SPEED / 4), ("walkers", SPEED)):
        w = _holders(Rules(pull=pull), need=3, n=4)
        do(w, "grab-box", np.array([3]))
        do(w, "forward", np.array([0]))  # one of the four holders steps, the others turn
        do(w, "rotate-left", np.array([1, 2]))
        w.advance()
        assert w.box_pos[0, 0] == pytest.approx(20.0 + speed)


def test_a_holder_commanded_away_walks_and_releases_the_box() -> None:
    """The group of two holders at two heavy boxes (the deadlock of ``gather=goto`` above):
    with ``leave=100`` the holder commanded to the other box lets go of its own, walks there,
    and the group delivers."""
    from hitab.domains.foraging.rules import Rules

    w = _two_groups_of_holders(Rules(leave=100))
    h = build_hierarchy(w, hand_coded_behaviors(Design(gather="goto")), (5,))
    released = None
    for t in range(4000):
        h.step()
        if released is None and (w.attached[:2] == -1).any():
            released = t
        if w.collected:
            break
    assert released is not None
    assert released >= 100  # it tried for 100 steps first
    assert w.collected >= 1


def _physics(rules: Any, numpy_move: bool) -> list[np.ndarray]:
    """A busy random scene stepped by the numpy movement or the compiled one."""
    w = Foraging(40, 5, size=(60.0, 60.0), boxes=(1, 2, 3, 5, 8), rules=rules)
    rng = np.random.default_rng(1)
    trace = []
    for _ in range(300):
        pick = rng.integers(0, 6, size=w.n_agents)
        for k, name in enumerate(["forward", "rotate-left", "grab-box", "release-box"]):
            idx = np.flatnonzero((pick == k) | ((k == 0) & (pick >= 4)))
            if idx.size:
                do(w, name, idx)
        if numpy_move:
            w._move()
            w._deliver()
            w.t += 1
        else:
            w.advance()
        trace += [w.pos.copy(), w.heading.copy(), w.attached.copy(), w.box_pos.copy()]
        trace += [w.waited.copy(), w.strained.copy()]
    return trace


@pytest.mark.parametrize(
    "rules", ["", "leave=3", "pull=walkers", "radius=linear,leave=1,pull=walkers"]
)
def test_compiled_physics_equals_numpy_under_every_rule(rules: str) -> None:
    from hitab.domains.foraging.rules import Rules
    from hitab.runtime.jit import UNAVAILABLE

    if UNAVAILABLE is not None:
        pytest.skip(UNAVAILABLE)
    the_rules = Rules.parse(rules)
    a, b = _physics(the_rules, True), _physics(the_rules, False)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert sum(int((s > 0).sum()) for s in a[4::6]) > 0  # agents did wait


def test_enough_at_the_box_counts_every_group_holding_it() -> None:
    """``until=enough``: a controller's gathering may end once the box it gathers at has as
    many agents at it as it needs, of any group; ``until=T``: once one of its agents has held
    a box lacking holders for T steps."""
    from hitab.domains.foraging.rules import Rules

    w = Foraging(10, 0, size=(80.0, 80.0), boxes=(5, 5), rules=Rules())
    w.place("box", 0, 20.0, 20.0)
    w.place("box", 1, 60.0, 60.0)
    h = build_hierarchy(w, hand_coded_behaviors(Design(until="enough")), (5,))
    layer = h.layers[0]  # two level-1 controllers: agents 0-4 and 5-9
    w.place("agent", 0, 20.0, 22.0)
    do(w, "grab-box", np.array([0]))
    assert layer.feature("enough-at-the-box").tolist() == [0.0, 0.0]
    for i in (5, 6, 7):
        w.place("agent", i, 20.0, 22.0)
    do(w, "grab-box", np.array([5, 6, 7]))
    assert layer.feature("enough-at-the-box").tolist() == [0.0, 0.0]  # four hold it
    w.place("agent", 8, 20.0, 22.0)
    do(w, "grab-box", np.array([8]))
    assert layer.feature("enough-at-the-box").tolist() == [1.0, 1.0]  # five, of two groups
    timed = Foraging(5, 0, size=(80.0, 80.0), boxes=(5,))
    t = build_hierarchy(timed, hand_coded_behaviors(Design(until="3")), (5,))
    timed.place("box", 0, 20.0, 20.0)
    timed.place("agent", 0, 20.0, 22.0)
    do(timed, "grab-box", np.array([0]))
    for _ in range(3):
        assert t.layers[0].feature("someone-waited").tolist() == [0.0]
        timed.advance()
    assert t.layers[0].feature("someone-waited").tolist() == [1.0]


@pytest.mark.parametrize(
    ("design", "rules"),
    [
        (Design(until="enough"), "leave=20"),
        (Design(until="150"), "pull=walkers"),
        (Design("join", "lacking", "enough"), "radius=2sqrt,leave=5"),
    ],
    ids=lambda x: x.label if isinstance(x, Design) else x,
)
def test_every_backend_follows_the_reference_under_the_options(
    design: Design, rules: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Hand-coded foraging under two levels with the new options: the numpy and the compiled
    backends follow the reference interpreter step for step (the options reach the compiled
    step: physics, statistics and rules)."""
    from functools import partial

    from hitab.domains.foraging.rules import Rules
    from hitab.runtime.backend import available_backends

    monkeypatch.setenv("HITAB_COMPILE", "wait")  # the compiled step from the first step

    def make(runtime: Any) -> tuple[Foraging, Hierarchy]:
        w = Foraging(50, 7, size=(90.0, 90.0), boxes=(5, 5, 5, 25), rules=Rules.parse(rules))
        return w, build_hierarchy(w, hand_coded_behaviors(design), (5, 5), runtime=runtime)

    backends = available_backends()
    runs = [make(ReferenceInterpreter)]
    runs += [make(partial(VectorisedRuntime, backend=b)) for b in backends]
    (wr, hr), others = runs[0], runs[1:]
    held = 0
    for t in range(400):
        for _, h in runs:
            h.step()
        for w, h in others:
            for a, b in zip(hr.stacks(), h.stacks(), strict=True):
                np.testing.assert_array_equal(a, b, err_msg=f"step {t}")
            np.testing.assert_array_equal(wr.pos, w.pos)
            np.testing.assert_array_equal(wr.attached, w.attached)
        held += int((wr.attached >= 0).sum())
    assert held > 0
    if "numba" in backends:
        compiled = others[backends.index("numba")][1]
        assert all(rt.compiled for rt in compiled.runtimes)


@pytest.mark.parametrize("design", [Design(until="enough"), Design(until="30")], ids=str)
def test_compiled_controller_rules_follow_their_rules_under_until(design: Design) -> None:
    """The compiled controller rules read the design's ``until`` feature as the rules do."""
    from hitab.domains.checks import check_scripts
    from hitab.domains.foraging.teachers import controller_scripts, controller_spec
    from hitab.runtime.jit import UNAVAILABLE

    if UNAVAILABLE is not None:
        pytest.skip(UNAVAILABLE)
    features = [*Foraging.VOCABULARY.features.values(), *controller_spec(design).features]
    check_scripts(list(controller_scripts(3, design)), features)
