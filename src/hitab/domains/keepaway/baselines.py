"""The keepaway framework's keeper policies, as hand-coded HiTAB automata.

Each baseline is a :class:`~hitab.runtime.policies.Script`: an automaton draft over the world's
features and basic behaviors plus the rule a demonstrator would follow, installed on a runtime
with :func:`~hitab.runtime.policies.install_hand_coded`, so that it runs through the same
runtime as trained behaviors do. All three share the framework's structure
(``KeepawayPlayer::keeper`` in tjpalmer/keepaway ``player/KeepawayPlayer.cc``):

- a keeper with the ball within kickable distance picks a macro-action, ``hold`` (HoldBall) or
  ``pass-1`` / ``pass-2`` (PassBall to the nearer / farther teammate), and keeps passing while
  the ball stays kickable once it started to (the framework follows a pass through, since a
  pass may take several kicks);
- a keeper without the ball intercepts it if he is the keeper fastest to it, else gets open.

The macro-action (``HandCodedAgent::step`` in ``player/HandCodedAgent.cc``):

- **Random**: uniform over the three, drawn afresh at each decision (``random-draw``);
- **Always Hold**: hold;
- **Hand-coded**: hold while the nearest taker is farther than 5 m; else the best of hold
  (scored 90) and each teammate (4 x its distance to the nearer taker + its smallest angle
  to a taker at the passer, degrees), the first best on ties.

The framework's state variables are computed from the viewpoint of the keeper closest to the
ball; here every keeper computes them from its own, which is the same keeper whenever the
decision is taken (he has the ball).
"""

from __future__ import annotations

import numpy as np

from hitab.domains.keepaway.world import CLOSEST_KEEPER, CLOSEST_TAKER, SECOND_KEEPER
from hitab.model.automaton import Automaton, State, StateKind
from hitab.model.refs import Ref
from hitab.runtime.policies import Decision, Features, Script

HOLD_DISTANCE = 5.0
"""``HandCodedAgent::handCoded``: hold while no taker is within 5 m."""
HOLD_SCORE = 90.0
"""The hand-coded policy's score of holding (alpha in Stone et al. 2005)."""
DIST_WEIGHT = 4.0
"""The weight of a teammate's taker distance against its angle (beta)."""
PASSES = ("pass-1", "pass-2")
"""The states that pass to the nearer and the farther teammate."""

KICKABLE = "ball-is-kickable"
FASTEST = "fastest-to-ball"
NEAREST_TAKER = f"distance-to({CLOSEST_TAKER})"
DRAW = "random-draw"


def _score_features() -> tuple[Ref, ...]:
    return tuple(
        Ref(name, (mate,))
        for mate in (CLOSEST_KEEPER, SECOND_KEEPER)
        for name in ("min-taker-distance", "min-taker-angle")
    )


def keeper_draft(name: str, features: tuple[Ref, ...] = ()) -> Automaton:
    """A keeper automaton of the framework's structure (see the module docstring).

    Args:
        name: the automaton's name.
        features: what the macro-action reads, besides ``ball-is-kickable`` and
            ``fastest-to-ball``.
    """
    b = StateKind.BEHAVIOR
    return Automaton(
        name,
        (
            State("start", StateKind.START),
            State("hold", b, Ref("hold-ball")),
            State("pass-1", b, Ref("pass-ball", (CLOSEST_KEEPER,))),
            State("pass-2", b, Ref("pass-ball", (SECOND_KEEPER,))),
            State("intercept", b, Ref("intercept")),
            State("get-open", b, Ref("get-open")),
        ),
        (Ref(KICKABLE), Ref(FASTEST), *features),
    )


def _decide(state: str, f: Features, choice: list[tuple[np.ndarray, str]]) -> Decision:
    """The framework's keeper: follow a pass through, else the macro-action ``choice`` (cases
    over rows that have the ball, the last one unconditional), else intercept or get open."""
    kick = np.asarray(f[KICKABLE] > 0.5)
    cases: list[tuple[np.ndarray | bool, str]] = []
    if state in PASSES:
        cases.append((kick, state))
    cases += [(kick & cond, to) for cond, to in choice]
    cases.append((np.asarray(f[FASTEST] > 0.5), "intercept"))
    return Decision(cases, "get-open")


def _random_rule(state: str, f: Features) -> Decision:
    u = np.asarray(f[DRAW])
    every = np.ones(len(u), dtype=bool)
    return _decide(state, f, [(u < 1 / 3, "hold"), (u < 2 / 3, "pass-1"), (every, "pass-2")])


def _hold_rule(state: str, f: Features) -> Decision:
    return _decide(state, f, [(np.ones(len(f[KICKABLE]), dtype=bool), "hold")])


def hand_coded_choice(
    nearest_taker: np.ndarray, scores: tuple[np.ndarray, np.ndarray]
) -> list[tuple[np.ndarray, str]]:
    """The hand-coded macro-action as cases: hold if the nearest taker is farther than 5 m,
    else the first best of hold (90), pass-1 and pass-2 (their scores)."""
    s1, s2 = scores
    calm = nearest_taker > HOLD_DISTANCE
    two = (s2 > HOLD_SCORE) & (s2 > s1)
    one = (s1 > HOLD_SCORE) & ~two
    return [(calm, "hold"), (two, "pass-2"), (one, "pass-1"), (np.ones(len(s1), bool), "hold")]


def _hand_rule(state: str, f: Features) -> Decision:
    s1, s2 = (
        DIST_WEIGHT * np.asarray(f[f"min-taker-distance({mate})"])
        + np.asarray(f[f"min-taker-angle({mate})"])
        for mate in (CLOSEST_KEEPER, SECOND_KEEPER)
    )
    return _decide(state, f, hand_coded_choice(np.asarray(f[NEAREST_TAKER]), (s1, s2)))


def random_script() -> Script:
    """The Random baseline."""
    return Script(keeper_draft("keepaway-random", (Ref(DRAW),)), _random_rule)


def hold_script() -> Script:
    """The Always Hold baseline."""
    return Script(keeper_draft("keepaway-hold"), _hold_rule)


def hand_coded_script() -> Script:
    """The framework's hand-coded policy."""
    features = (Ref("distance-to", (CLOSEST_TAKER,)), *_score_features())
    return Script(keeper_draft("keepaway-hand-coded", features), _hand_rule)


BASELINES = {"random": random_script, "hold": hold_script, "hand-coded": hand_coded_script}
"""The baselines by name (a function building each script)."""
