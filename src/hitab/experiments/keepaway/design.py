"""The keepaway experiment as data: treatments, speeds, the published figures, the comparisons.

Every measurement is a :class:`Cell`: one set of keepers (:class:`Treatment`) with the takers at
one speed, in a group (the main table, an ablation, bootstrapping, ...). The measurements that
explain a result (ablations) are cells too, so the report never states a figure that no cell
measured.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from hitab.domains.keepaway.skills import PASS_END_SPEED
from hitab.domains.keepaway.teachers import LITERAL_B

FULL, QUARTER = 1.0, 0.25
SPEEDS = (FULL, QUARTER)
"""The takers' speed factors of the experiment: the framework's takers and the dissertation's
first experiment's (line 1420)."""
EPISODES = 200
"""Test episodes per treatment (the dissertation's count, line 1418)."""
LONG_EPISODES = 10_000
"""Episodes per treatment of the long version."""
FIELDS = 100
"""Fields played side by side in a measurement of :data:`EPISODES` (1,000 for the long one)."""
TEST_SEED = 421
"""Seed of the test worlds (never a training seed: those are below 1,000 x 1,000)."""
PASS_SPEEDS = (PASS_END_SPEED, 0.6, 0.3, 0.1)
"""End speeds of decomposition A's pass in the ablation, metres per cycle (the framework's
first)."""
SLOW_PASS = 0.1
"""The pass end speed at which bootstrapping is measured again (the ablation's slowest)."""


@dataclass(frozen=True)
class Treatment:
    """Keepers of one kind.

    Attributes:
        key: short name (CSV, JSON).
        label: the report's name.
        kind: ``"trained"`` (a decomposition trained by its demonstrator), ``"rules"`` (a
            decomposition's demonstrator rules run directly, hand-coded) or ``"baseline"``.
        name: the decomposition, rule set or baseline.
    """

    key: str
    label: str
    kind: str
    name: str


TRAINED = {
    "A": Treatment("A", "decomposition A (trained)", "trained", "A"),
    "B": Treatment("B", "decomposition B (trained)", "trained", "B"),
}
BASELINES = (
    Treatment("random", "Random", "baseline", "random"),
    Treatment("hold", "Always Hold", "baseline", "hold"),
    Treatment("hand-coded", "hand-coded (framework)", "baseline", "hand-coded"),
)
RULES = {
    "A": Treatment("A-rules", "A, the demonstrator's rules run directly", "rules", "A"),
    "B": Treatment("B-rules", "B, the demonstrator's rules run directly", "rules", "B"),
    LITERAL_B: Treatment(
        "B-literal", "B's rules, freeze-and-hold done straight from hold", "rules", LITERAL_B
    ),
}
MAIN = (TRAINED["A"], TRAINED["B"], *BASELINES)
"""The treatments of the main table (and of the long version)."""


@dataclass(frozen=True)
class Cell:
    """One measurement's settings.

    Attributes:
        group: which part of the report it belongs to (see :data:`GROUPS`).
        treatment: the keepers.
        speed: the takers' speed factor.
        pass_end_speed: the end speed of decomposition A's pass.
        variant: what else distinguishes it within its group (a round, a seed, ...).
    """

    group: str
    treatment: Treatment
    speed: float
    pass_end_speed: float = PASS_END_SPEED
    variant: str = ""

    @property
    def key(self) -> str:
        """A unique name: group, treatment, variant, speeds."""
        extra = f"/{self.variant}" if self.variant else ""
        return f"{self.group}/{self.treatment.key}{extra}/{self.speed:g}/{self.pass_end_speed:g}"


GROUPS: Mapping[str, str] = {
    "main": "the main table",
    "long": "the long version",
    "rules": "the demonstrators' rules run directly",
    "pass-speed": "ablation: the end speed of decomposition A's pass",
    "one-touch": "ablation: decomposition A passing as soon as the ball is kickable",
    "freeze": "ablation: decomposition B's freeze-and-hold done straight from hold",
    "rounds": "bootstrapping: the top level after each round",
    "no-bootstrap": "bootstrapping: the same number of examples without rounds",
    "seeds": "other training seeds",
}
"""The groups of cells, in the report's order."""

PUBLISHED_A = {"seconds": 14.6, "half_width": 0.87, "passes": 3.8}
"""Decomposition A, takers at 1/4 speed, 200 episodes (line 1420; the interval's kind is not
stated)."""
PUBLISHED_COUNTS: Mapping[str, Mapping[str, int]] = {
    "A": {"approach-ball": 18, "goto-ball": 10, "control-ball": 11, "keepaway-a": 10},
    "B": {
        "freeze-and-hold": 11,
        "hold-and-pass": 9,
        "get-ball": 11,
        "wait-for-ball": 3,
        "keepaway-b": 8,
    },
}
"""Tables 6.1 and 6.2: examples per automaton, by our automata's names."""
DISSERTATION_NAMES = {
    "approach-ball": "ApproachBall",
    "goto-ball": "GotoBall",
    "control-ball": "ControlBall",
    "keepaway-a": "Keepaway",
    "freeze-and-hold": "FreezeAndHold",
    "hold-and-pass": "HoldAndPass",
    "get-ball": "GetBall",
    "wait-for-ball": "WaitForBall",
    "keepaway-b": "Keepaway",
}

COMPARISONS = (
    ("A", "B"),
    ("A", "random"),
    ("A", "hold"),
    ("A", "hand-coded"),
    ("B", "random"),
    ("B", "hold"),
    ("B", "hand-coded"),
)
"""The comparisons that matter, at each speed, on possession time (Welch's t-test, Bonferroni
over all of them at both speeds): the two decompositions (line 1469: B "clearly superior"), and
each against each baseline."""


__all__ = [
    "BASELINES",
    "COMPARISONS",
    "DISSERTATION_NAMES",
    "EPISODES",
    "FIELDS",
    "FULL",
    "GROUPS",
    "LONG_EPISODES",
    "MAIN",
    "PASS_SPEEDS",
    "PUBLISHED_A",
    "PUBLISHED_COUNTS",
    "QUARTER",
    "RULES",
    "SLOW_PASS",
    "SPEEDS",
    "TEST_SEED",
    "TRAINED",
    "Cell",
    "Treatment",
]
