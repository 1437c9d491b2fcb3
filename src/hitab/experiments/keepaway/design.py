"""The keepaway experiment as data: treatments, speeds, settings, the published figures.

Every measurement is a :class:`Cell`: one set of keepers (:class:`Treatment`) with the takers at
one speed, in worlds set up one way (:class:`~hitab.domains.keepaway.evaluation.Settings`), in a
group (the main table, an ablation, bootstrapping, ...). The measurements that explain a result
(ablations) are cells too, so the report never states a figure that no cell measured. A cell's
episodes are measured in chunks of :data:`CHUNK` episodes, each kept in the run store as it
ends (:mod:`hitab.experiments.keepaway.run`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from hitab.domains.keepaway.evaluation import Settings
from hitab.domains.keepaway.skills import PASS_END_SPEED
from hitab.domains.keepaway.teachers import LITERAL_B

FULL, QUARTER = 1.0, 0.25
SPEEDS = (FULL, QUARTER)
"""The takers' speed factors of the experiment: the framework's takers and the dissertation's
first experiment's (line 1420)."""
EPISODES = 10_000
"""Test episodes per cell of the main table (the dissertation's count is 200, line 1418)."""
ABLATION_EPISODES = 1_000
"""Test episodes per cell of everything else (ablations, rules, bootstrapping rounds)."""
CHUNK = 1_000
"""Episodes per chunk: a cell of more episodes is measured as chunks of this many, each on its
own fields with its own seed, and each kept in the run store as soon as it is done."""
CHUNK_FIELDS = 100
"""Fields played side by side in a chunk (ten episodes per field; a smaller cell plays one
field per two episodes)."""
SEEDS = 5
"""Training seeds of the main table."""
TEST_SEED = 421
"""Seed of the test worlds (never a training seed: those are below 1,000 x 1,000)."""

FRAMEWORK_PASS_A = Settings(pass_end_speed=PASS_END_SPEED)
"""Decomposition A passing as the framework's keepers do (``directPass``: end speed 1.2)."""
ZERO_PASS_B = Settings(pass_and_yell_end_speed=0.0)
"""Decomposition B's PassAndYell stopping the ball at the receiver (line 1442's wording)."""
NO_SENSOR_NOISE = Settings(noise="actions")
NO_NOISE = Settings(noise="none")
COLLISIONS = Settings(ball_collisions=True)
HELD_PATH = Settings(held_ball_at_rest=False)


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
ONE_TOUCH = Treatment("A-one-touch", "A's rules, passing whenever kickable", "rules", "A")
MAIN = (TRAINED["A"], TRAINED["B"], *BASELINES)
"""The treatments of the main table."""


@dataclass(frozen=True)
class Cell:
    """One measurement's settings.

    Attributes:
        group: which part of the report it belongs to (see :data:`GROUPS`).
        treatment: the keepers.
        speed: the takers' speed factor.
        settings: how the worlds are set up (default: the headline's).
        variant: what else distinguishes it within its group (a training seed, a round).
    """

    group: str
    treatment: Treatment
    speed: float
    settings: Settings = field(default_factory=Settings)
    variant: str = ""

    @property
    def key(self) -> str:
        """A unique name: group, treatment, variant, speed, settings."""
        extra = f"/{self.variant}" if self.variant else ""
        label = self.settings.label()
        return f"{self.group}/{self.treatment.key}{extra}/{self.speed:g}" + (
            f"/{label}" if label else ""
        )


GROUPS: Mapping[str, str] = {
    "main": "the main table (both decompositions with every training seed, the baselines)",
    "rules": "the demonstrators' rules run directly",
    "pass": "ablation: the readings of the passes' end speed",
    "noise": "ablation: the server's noise",
    "takers": "ablation: the takers' view of a held ball",
    "collisions": "ablation: the server's ball-player collisions",
    "one-touch": "ablation: decomposition A passing as soon as the ball is kickable",
    "freeze": "ablation: decomposition B's freeze-and-hold done straight from hold",
    "rounds": "bootstrapping: the top level after each round",
    "no-bootstrap": "bootstrapping: the same number of examples without rounds",
}
"""The groups of cells, in the report's order."""

PUBLISHED_A = {"seconds": 14.6, "half_width": 0.87, "passes": 3.8}
"""Decomposition A, takers at 1/4 speed, 200 episodes (line 1420; the interval's kind is not
stated)."""
PUBLISHED_ROUNDS = {"A": 3, "B": 2}
"""Bootstrapping rounds in the dissertation: A's three steps (line 1416), B's two (line 1465)."""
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
PREVIOUS = {
    ("A", QUARTER): 5.00,
    ("A", FULL): 2.27,
    ("B", QUARTER): 63.65,
    ("B", FULL): 6.28,
    ("random", QUARTER): 17.67,
    ("random", FULL): 5.19,
    ("hold", QUARTER): 11.50,
    ("hold", FULL): 2.80,
    ("hand-coded", QUARTER): 145.70,
    ("hand-coded", FULL): 10.63,
}
"""The previous report's main table (``docs/results/keepaway.md`` before these changes: 200
episodes per cell, training seed 0, test seed 421; A's pass ending at 1.2 m per cycle, no sensor
noise, the takers running at the ball whenever a keeper had it within kickable distance), mean
possession in seconds, for "what changed"."""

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
    "ABLATION_EPISODES",
    "BASELINES",
    "CHUNK",
    "CHUNK_FIELDS",
    "COLLISIONS",
    "COMPARISONS",
    "DISSERTATION_NAMES",
    "EPISODES",
    "FRAMEWORK_PASS_A",
    "FULL",
    "GROUPS",
    "HELD_PATH",
    "MAIN",
    "NO_NOISE",
    "NO_SENSOR_NOISE",
    "ONE_TOUCH",
    "PREVIOUS",
    "PUBLISHED_A",
    "PUBLISHED_COUNTS",
    "PUBLISHED_ROUNDS",
    "QUARTER",
    "RULES",
    "SEEDS",
    "SPEEDS",
    "TEST_SEED",
    "TRAINED",
    "ZERO_PASS_B",
    "Cell",
    "Settings",
    "Treatment",
]
