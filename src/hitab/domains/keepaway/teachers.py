"""Keepaway's two decompositions (dissertation chapter 6): drafts and scripted demonstrators.

Every automaton of Figures 6.1 and 6.2 is drafted here and scripted by one rule (a
:class:`~hitab.runtime.policies.Script`). The rule is what the scripted demonstrator does when
it drives a keeper (:mod:`hitab.domains.keepaway.training`) and, run directly as a hand-coded
automaton, what the trained one is compared with (what it was taught).

**Decomposition A** (lines 1393-1428, Figure 6.1), basic behaviors GoFast, GoMedium, GoSlow,
Stop, Pass, GetOpen and TurnToBall:

- ``approach-ball``: a P-controller over ``go-fast``, ``go-medium``, ``go-slow`` and ``stop`` on
  ``distance-to(ball)``: the farther the ball, the faster;
- ``goto-ball``: ``approach-ball`` while the ball is ahead, ``turn-to-ball`` when it is more
  than :attr:`Thresholds.turn_beyond` off the body; stateless (``direction-to(ball)`` only);
- ``control-ball``: ``goto-ball`` until the ball is kickable, then ``stop`` and wait until a
  taker is within :attr:`Thresholds.pass_within`, then ``pass`` and ``done``; error handling:
  back to ``goto-ball`` whenever the ball is not kickable (it rolled away before the pass);
- ``keepaway-a``: ``get-open`` (decomposition A's, ``get-open-field``) if a teammate is closer
  to the ball, else ``control-ball``; ``get-open`` once ``control-ball`` is done (the pass is
  away); ``control-ball`` when yelled at (a pass is coming).

**Decomposition B** (lines 1436-1478, Figure 6.2), the keepaway framework's basic behaviors:

- ``freeze-and-hold``: ``freeze`` the ball, then ``done`` if a taker is close
  (``defender-close``: within 4 m), else ``hold-ball`` until one is; ``fail`` whenever
  possession is lost;
- ``hold-and-pass``: ``pass-and-yell`` if a taker is close, else ``freeze-and-hold`` (then pass
  once it is done); ``done`` after the pass, ``fail`` when ``freeze-and-hold`` failed;
- ``get-ball``: ``done`` if not the keeper closest to the ball; else ``intercept``, and
  ``hold-and-pass`` once in possession (``done`` when it is done; ``intercept`` again when it
  failed);
- ``wait-for-ball``: ``receive`` until the ball is within 6 m, then ``done``;
- ``keepaway-b``: ``get-ball`` if closest to the ball, else ``get-open``; ``wait-for-ball`` when
  yelled at; ``get-ball`` once the ball is near (``wait-for-ball`` done); ``get-open`` once
  ``get-ball`` is done.

**Choices** (the thresholds of Figure 6.1 are shown only in the figure, which the text does
not carry; :class:`Thresholds` holds ours): the P-controller dashes fast beyond 5 m, medium
beyond 2.5 m, slow beyond 0.9 m and stops within 0.9 m (inside the kickable distance, 1.085 m,
by one cycle of a slow dash's braking); the keeper turns to the ball when it is more than 20
degrees off the body; it passes once a taker is within 5 m (the framework's hand-coded
keeper's threshold for holding). Decomposition B's thresholds are the dissertation's (4 m, 6
m). ``freeze`` is one-shot (a single kick, line 1440), so the demonstrator freezes once and
decides at the next step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace

import numpy as np

from hitab.domains.keepaway.world import BALL, CLOSEST_TAKER
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, State, StateKind
from hitab.model.refs import Ref
from hitab.runtime.policies import Decision, Features, Script, signed_angle
from hitab.training.teacher import Teacher, View

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG

DIST_BALL = f"distance-to({BALL})"
DIR_BALL = f"direction-to({BALL})"
DIST_TAKER = f"distance-to({CLOSEST_TAKER})"
KICKABLE = "ball-is-kickable"
CLOSER = "a-teammate-is-closer-to-ball"
CLOSEST = "closest-to-ball"
YELLED = "i-was-yelled-at"
DEFENDER = "defender-close"
POSSESS = "possess-ball"
DONE, FAILED = "done", "failed"


@dataclass(frozen=True)
class Thresholds:
    """The demonstrator's thresholds (see the module docstring for why these values).

    Attributes:
        fast_beyond: ``approach-ball`` dashes fast beyond this distance to the ball, metres.
        medium_beyond: ... medium beyond this one.
        stop_within: ... slow beyond this one, and stops within it.
        turn_beyond: ``goto-ball`` turns to the ball beyond this bearing, radians.
        pass_within: ``control-ball`` passes once the nearest taker is this close, metres.
        receive_within: ``wait-for-ball`` is done once the ball is this close (line 1462).
    """

    fast_beyond: float = 5.0
    medium_beyond: float = 2.5
    stop_within: float = 0.9
    turn_beyond: float = math.radians(20.0)
    pass_within: float = 5.0
    receive_within: float = 6.0

    def scaled(self, factor: float) -> Thresholds:
        """Every threshold multiplied by ``factor`` (a demonstrator's tolerance)."""
        return replace(self, **{f.name: getattr(self, f.name) * factor for f in fields(self)})


def _on(f: Features, name: str) -> np.ndarray:
    return np.asarray(f[name] > 0.5)


# -- decomposition A --------------------------------------------------------------------------


def approach_ball_draft() -> Automaton:
    """``approach-ball``: the P-controller."""
    return Automaton(
        "approach-ball",
        (
            State("start", S),
            State("fast", B, Ref("go-fast")),
            State("medium", B, Ref("go-medium")),
            State("slow", B, Ref("go-slow")),
            State("stop", B, Ref("stop")),
        ),
        (Ref.parse(DIST_BALL),),
    )


def approach_ball_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """The faster the farther: a function of the distance alone."""

    def rule(state: str, f: Features) -> Decision:
        d = np.asarray(f[DIST_BALL])
        return Decision(
            (
                (d > th.fast_beyond, "fast"),
                (d > th.medium_beyond, "medium"),
                (d > th.stop_within, "slow"),
            ),
            "stop",
        )

    return rule


def goto_ball_draft() -> Automaton:
    """``goto-ball``: approach while the ball is ahead, else turn to it."""
    return Automaton(
        "goto-ball",
        (
            State("start", S),
            State("approach", A, Ref("approach-ball")),
            State("turn", B, Ref("turn-to-ball")),
        ),
        (Ref.parse(DIR_BALL),),
    )


def goto_ball_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Turn when the ball is off the body by more than ``turn_beyond``, else approach."""

    def rule(state: str, f: Features) -> Decision:
        off = np.abs(signed_angle(np.asarray(f[DIR_BALL]))) > th.turn_beyond
        return Decision(((off, "turn"),), "approach")

    return rule


def control_ball_draft() -> Automaton:
    """``control-ball``: get the ball, wait for a taker, pass."""
    return Automaton(
        "control-ball",
        (
            State("start", S),
            State("goto", A, Ref("goto-ball")),
            State("stop", B, Ref("stop")),
            State("pass", B, Ref("pass")),
            State("done", F),
        ),
        (Ref.parse(KICKABLE), Ref.parse(DIST_TAKER)),
    )


def control_ball_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Go to the ball until it is kickable; stop there until a taker is close; pass; done."""

    def rule(state: str, f: Features) -> Decision:
        kick = _on(f, KICKABLE)
        if state == "pass":
            return Decision(((kick, "pass"),), "done")
        near = np.asarray(f[DIST_TAKER]) < th.pass_within
        return Decision(((~kick, "goto"), (near, "pass")), "stop")

    return rule


def keepaway_a_draft() -> Automaton:
    """``keepaway-a``: decomposition A's top level."""
    return Automaton(
        "keepaway-a",
        (
            State("start", S),
            State("get-open", B, Ref("get-open-field")),
            State("control", A, Ref("control-ball")),
        ),
        (Ref.parse(CLOSER), Ref.parse(YELLED), Ref.parse(DONE)),
    )


def keepaway_a_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Control the ball if nobody is closer (or when yelled at), get open once it is passed."""

    def rule(state: str, f: Features) -> Decision:
        if state == "control":
            return Decision(((_on(f, DONE), "get-open"),), "control")
        if state == "get-open":
            return Decision(((_on(f, YELLED), "control"),), "get-open")
        return Decision(((_on(f, CLOSER), "get-open"),), "control")

    return rule


# -- decomposition B --------------------------------------------------------------------------


def freeze_and_hold_draft() -> Automaton:
    """``freeze-and-hold``: stop the ball, hold it while no taker is close."""
    return Automaton(
        "freeze-and-hold",
        (
            State("start", S),
            State("freeze", B, Ref("freeze")),
            State("hold", B, Ref("hold-ball")),
            State("done", F),
            State("fail", F),
        ),
        (Ref.parse(DEFENDER), Ref.parse(POSSESS)),
    )


def freeze_and_hold_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Freeze first; then done if a taker is close, else hold until one is; fail without the
    ball."""

    def rule(state: str, f: Features) -> Decision:
        lost = ~_on(f, POSSESS)
        if state == "start":
            return Decision(((lost, "fail"),), "freeze")
        close = _on(f, DEFENDER)
        if state == "hold":  # stop the ball before letting go of it (see the module docstring)
            return Decision(((lost, "fail"), (close, "freeze")), "hold")
        return Decision(((lost, "fail"), (close, "done")), "hold")

    return rule


def freeze_and_hold_literal_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """The literal reading of line 1451, an ablation: ``done`` straight from ``hold`` once a
    taker is close, without freezing the ball first."""

    def rule(state: str, f: Features) -> Decision:
        lost = ~_on(f, POSSESS)
        if state == "start":
            return Decision(((lost, "fail"),), "freeze")
        return Decision(((lost, "fail"), (_on(f, DEFENDER), "done")), "hold")

    return rule


def hold_and_pass_draft() -> Automaton:
    """``hold-and-pass``: pass if a taker is close, else freeze and hold first."""
    return Automaton(
        "hold-and-pass",
        (
            State("start", S),
            State("freeze-and-hold", A, Ref("freeze-and-hold")),
            State("pass", B, Ref("pass-and-yell")),
            State("done", F),
            State("fail", F),
        ),
        (Ref.parse(DEFENDER), Ref.parse(POSSESS), Ref.parse(DONE), Ref.parse(FAILED)),
    )


def hold_and_pass_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Pass when a taker is close (directly, or once ``freeze-and-hold`` is done); done after
    the pass; fail when ``freeze-and-hold`` failed."""

    def rule(state: str, f: Features) -> Decision:
        if state == "pass":
            return Decision(((_on(f, POSSESS), "pass"),), "done")
        if state == "freeze-and-hold":
            return Decision(((_on(f, FAILED), "fail"), (_on(f, DONE), "pass")), "freeze-and-hold")
        lost = ~_on(f, POSSESS)
        return Decision(((lost, "fail"), (_on(f, DEFENDER), "pass")), "freeze-and-hold")

    return rule


def get_ball_draft() -> Automaton:
    """``get-ball``: intercept, then hold and pass; done when another keeper is closer."""
    return Automaton(
        "get-ball",
        (
            State("start", S),
            State("intercept", B, Ref("intercept")),
            State("hold-and-pass", A, Ref("hold-and-pass")),
            State("done", F),
        ),
        (Ref.parse(CLOSEST), Ref.parse(POSSESS), Ref.parse(DONE), Ref.parse(FAILED)),
    )


def get_ball_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Intercept while closest to the ball; hold and pass in possession; done otherwise."""

    def rule(state: str, f: Features) -> Decision:
        far = ~_on(f, CLOSEST)
        if state == "hold-and-pass":
            failed = _on(f, FAILED)
            return Decision(
                ((_on(f, DONE), "done"), (failed & far, "done"), (failed, "intercept")),
                "hold-and-pass",
            )
        return Decision(((far, "done"), (_on(f, POSSESS), "hold-and-pass")), "intercept")

    return rule


def wait_for_ball_draft() -> Automaton:
    """``wait-for-ball``: receive until the ball is near."""
    return Automaton(
        "wait-for-ball",
        (State("start", S), State("receive", B, Ref("receive")), State("done", F)),
        (Ref.parse(DIST_BALL),),
    )


def wait_for_ball_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Receive until the ball is within ``receive_within``."""

    def rule(state: str, f: Features) -> Decision:
        near = np.asarray(f[DIST_BALL]) < th.receive_within
        return Decision(((near, "done"),), "receive")

    return rule


def keepaway_b_draft() -> Automaton:
    """``keepaway-b``: decomposition B's top level."""
    return Automaton(
        "keepaway-b",
        (
            State("start", S),
            State("get-open", B, Ref("get-open")),
            State("get-ball", A, Ref("get-ball")),
            State("wait", A, Ref("wait-for-ball")),
        ),
        (Ref.parse(CLOSEST), Ref.parse(YELLED), Ref.parse(DONE)),
    )


def keepaway_b_rule(th: Thresholds) -> Callable[[str, Features], Decision]:
    """Get the ball if closest, wait for it when yelled at, get open otherwise."""

    def rule(state: str, f: Features) -> Decision:
        done = _on(f, DONE)
        if state == "get-ball":
            return Decision(((done, "get-open"),), "get-ball")
        if state == "wait":
            return Decision(((done, "get-ball"),), "wait")
        return Decision(((_on(f, CLOSEST), "get-ball"), (_on(f, YELLED), "wait")), "get-open")

    return rule


# -- the two decompositions -------------------------------------------------------------------

RuleMaker = Callable[[Thresholds], Callable[[str, Features], Decision]]


@dataclass(frozen=True)
class Part:
    """One automaton of a decomposition: its draft and the demonstrator's rule.

    Attributes:
        draft: makes the automaton's draft.
        rule: makes the rule for given thresholds.
        stateless: the rule ignores the current state.
    """

    draft: Callable[[], Automaton]
    rule: RuleMaker
    stateless: bool = False

    @property
    def name(self) -> str:
        """The automaton's name."""
        return self.draft().name

    def script(self, th: Thresholds | None = None) -> Script:
        """The script with thresholds ``th`` (default: :class:`Thresholds`)."""
        th = th if th is not None else Thresholds()
        return Script(self.draft(), self.rule(th), stateless=self.stateless)


DECOMPOSITIONS: Mapping[str, tuple[Part, ...]] = {
    "A": (
        Part(approach_ball_draft, approach_ball_rule, stateless=True),
        Part(goto_ball_draft, goto_ball_rule, stateless=True),
        Part(control_ball_draft, control_ball_rule),
        Part(keepaway_a_draft, keepaway_a_rule),
    ),
    "B": (
        Part(freeze_and_hold_draft, freeze_and_hold_rule),
        Part(hold_and_pass_draft, hold_and_pass_rule),
        Part(get_ball_draft, get_ball_rule),
        Part(wait_for_ball_draft, wait_for_ball_rule, stateless=True),
        Part(keepaway_b_draft, keepaway_b_rule),
    ),
}
"""Each decomposition's automata in training order (the last is the top level)."""

LITERAL_B = "B, done from hold"
RULES: Mapping[str, tuple[Part, ...]] = {
    **DECOMPOSITIONS,
    LITERAL_B: (
        Part(freeze_and_hold_draft, freeze_and_hold_literal_rule),
        *DECOMPOSITIONS["B"][1:],
    ),
}
"""Rule sets that can run as hand-coded keepers: the decompositions, and the ablation of
decomposition B whose ``freeze-and-hold`` is done straight from ``hold``."""


def scripts(rules: str, th: Thresholds | None = None) -> tuple[Script, ...]:
    """The scripts of a rule set (a key of :data:`RULES`), in training order.

    Raises:
        HitabError: no such rule set.
    """
    parts = RULES.get(rules)
    if parts is None:
        raise HitabError(f"unknown keepaway rules {rules!r}, expected one of {list(RULES)}")
    return tuple(part.script(th) for part in parts)


class Demonstrator(Teacher):
    """A scripted demonstrator of one automaton, with a tolerance and a focus.

    It chooses what the script's rule says. Watching the learned automaton (testing mode) it
    lets a decision pass when the rule would make it with every threshold up to ``tolerance``
    larger or smaller (a human does not correct a keeper that slows down a few centimetres
    early), and it corrects only from the states it is teaching now (``teaches``), as a
    demonstrator bootstrapping one transition at a time leaves the rest alone.

    Args:
        part: the automaton.
        thresholds: the thresholds.
        tolerance: the relative tolerance.
        teaches: the from-states it corrects (None: all).
    """

    def __init__(
        self,
        part: Part,
        thresholds: Thresholds | None = None,
        *,
        tolerance: float = 0.15,
        teaches: frozenset[str] | None = None,
    ) -> None:
        th = thresholds if thresholds is not None else Thresholds()
        self.script = part.script(th)
        self.variants = (
            self.script,
            part.script(th.scaled(1 - tolerance)),
            part.script(th.scaled(1 + tolerance)),
        )
        self.teaches = teaches
        self._rng = np.random.default_rng(0)  # rules are deterministic; Script.choose wants one

    def choose(self, view: View) -> str:
        return self.script.choose(view.state, view.features, self._rng)

    def accepts(self, view: View, state: str) -> bool:
        if self.teaches is not None and view.state not in self.teaches:
            return True
        return any(v.choose(view.state, view.features, self._rng) == state for v in self.variants)


__all__ = [
    "DECOMPOSITIONS",
    "LITERAL_B",
    "RULES",
    "Demonstrator",
    "Part",
    "Thresholds",
    "scripts",
]
