"""Training the decompositions and measuring every cell of the keepaway experiment.

:func:`train_all` trains both decompositions with bootstrapping (the training seed), the
no-bootstrapping controls with the same number of examples, and the other training seeds;
:func:`plan` lists every cell with the keepers it runs; :func:`measure_all` measures them. A cell
is a pure function of its settings and the test seed, so the same settings give the same
figures.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hitab.domains.keepaway.evaluation import Keepers, measure
from hitab.domains.keepaway.teachers import LITERAL_B, Thresholds
from hitab.domains.keepaway.training import (
    TRAIN_SPEED,
    Trained,
    train,
    train_without_bootstrap,
)
from hitab.domains.keepaway.world import Episodes
from hitab.errors import HitabError
from hitab.experiments.keepaway.design import (
    FIELDS,
    MAIN,
    PASS_SPEEDS,
    QUARTER,
    RULES,
    SLOW_PASS,
    SPEEDS,
    TEST_SEED,
    TRAINED,
    Cell,
    Treatment,
)

DECOMPOSITIONS = ("A", "B")


@dataclass(frozen=True)
class Behaviors:
    """Everything trained for the experiment.

    Attributes:
        trained: each decomposition trained with bootstrapping (the training seed).
        controls: each decomposition's top level trained without bootstrapping, to the same
            number of examples.
        sweep: each decomposition trained with the other seeds.
    """

    trained: Mapping[str, Trained]
    controls: Mapping[str, Trained]
    sweep: Mapping[str, tuple[Trained, ...]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (:meth:`from_dict` reads it back)."""
        return {
            "trained": {k: t.to_dict() for k, t in self.trained.items()},
            "controls": {k: t.to_dict() for k, t in self.controls.items()},
            "sweep": {k: [t.to_dict() for t in ts] for k, ts in self.sweep.items()},
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Behaviors:
        """Read :meth:`to_dict`'s form."""
        try:
            return cls(
                {k: Trained.from_dict(v) for k, v in d["trained"].items()},
                {k: Trained.from_dict(v) for k, v in d["controls"].items()},
                {k: tuple(Trained.from_dict(t) for t in v) for k, v in d["sweep"].items()},
            )
        except (KeyError, TypeError, ValueError) as e:
            raise HitabError(f"not a keepaway behaviors file: {e!r}") from None


def train_all(
    seed: int = 0, seeds: int = 1, progress: Callable[[str], None] | None = None
) -> Behaviors:
    """Train both decompositions (``seed``), their controls, and ``seeds - 1`` more seeds.

    Args:
        seed: the training seed of the main results.
        seeds: training seeds in all (``seed``, ``seed + 1``, ...).
        progress: called with a line after each training.
    """
    say = progress or (lambda _: None)
    trained, controls, sweep = {}, {}, {}
    for d in DECOMPOSITIONS:
        t0 = time.perf_counter()
        trained[d] = train(d, seed)
        budget = trained[d].counts[list(trained[d].counts)[-1]].total
        say(f"trained {d} (seed {seed}): {trained[d].total.total} examples")
        controls[d] = train_without_bootstrap(d, budget, seed)
        got = controls[d].counts[list(controls[d].counts)[-1]].total
        say(f"trained {d} without bootstrapping ({got} top-level examples, budget {budget})")
        sweep[d] = tuple(train(d, s) for s in range(seed + 1, seed + seeds))
        if seeds > 1:
            say(f"trained {d} with {seeds - 1} more seeds in {time.perf_counter() - t0:.0f} s")
    return Behaviors(trained, controls, sweep)


def _round_treatment(decomposition: str, label: str, key: str) -> Treatment:
    return Treatment(
        f"{decomposition}-{key}", f"{decomposition}, {label}", "trained", decomposition
    )


def plan(behaviors: Behaviors, *, long: Collection[float] = ()) -> list[tuple[Cell, Keepers]]:
    """Every cell of the experiment with its keepers (the long version's at the takers' speeds
    in ``long`` only)."""
    b = behaviors
    out: list[tuple[Cell, Keepers]] = []

    def main_keepers(t: Treatment) -> Keepers:
        if t.kind == "trained":
            return Keepers(document=b.trained[t.name].document)
        return Keepers(baseline=t.name)

    for speed in SPEEDS:
        for t in MAIN:
            out.append((Cell("main", t, speed), main_keepers(t)))
        for name in ("A", "B"):
            out.append((Cell("rules", RULES[name], speed), Keepers(rules=name)))
        if speed in long:
            for t in MAIN:
                out.append((Cell("long", t, speed), main_keepers(t)))
        one_touch = Treatment("A-one-touch", "A's rules, passing whenever kickable", "rules", "A")
        out.append(
            (
                Cell("one-touch", one_touch, speed),
                Keepers(rules="A", thresholds=Thresholds(pass_within=math.inf)),
            )
        )
        out.append((Cell("freeze", RULES[LITERAL_B], speed), Keepers(rules=LITERAL_B)))
        for d in DECOMPOSITIONS:
            for other in b.sweep.get(d, ()):
                cell = Cell("seeds", TRAINED[d], speed, variant=f"seed {other.seed}")
                out.append((cell, Keepers(document=other.document)))
    for es in PASS_SPEEDS[1:]:
        out.append((Cell("pass-speed", RULES["A"], QUARTER, es), Keepers(rules="A")))
        out.append(
            (
                Cell("pass-speed", TRAINED["A"], QUARTER, es),
                Keepers(document=b.trained["A"].document),
            )
        )
    for d in DECOMPOSITIONS:
        speeds = [(TRAIN_SPEED[d], PASS_SPEEDS[0])] + ([(QUARTER, SLOW_PASS)] if d == "A" else [])
        for speed, es in speeds:
            for r in b.trained[d].rounds:
                t = _round_treatment(d, f"after round {r.round}", f"round{r.round}")
                cell = Cell("rounds", t, speed, es, variant=f"round {r.round}")
                out.append((cell, Keepers(document=r.document)))
            t = _round_treatment(d, "without bootstrapping", "no-bootstrap")
            out.append(
                (Cell("no-bootstrap", t, speed, es), Keepers(document=b.controls[d].document))
            )
    return out


@dataclass(frozen=True)
class Measured:
    """One measured cell.

    Attributes:
        cell: its settings.
        episodes: the episodes (the first to start, :func:`~hitab.domains.keepaway.evaluation.
            run_episodes`).
        seconds: wall-clock time the measurement took.
    """

    cell: Cell
    episodes: Episodes
    seconds: float


def fields_for(episodes: int, workers: int) -> int:
    """Fields played side by side for ``episodes`` episodes: half as many (100 for 200, at
    most 1,000), at least one per worker."""
    return max(workers, min(episodes // 2, 10 * FIELDS))


def measure_all(
    cells: Sequence[tuple[Cell, Keepers]],
    *,
    episodes: int,
    long_episodes: Mapping[float, int],
    workers: int = 1,
    seed: int = TEST_SEED,
    done: Callable[[Measured, int, int], None] | None = None,
) -> list[Measured]:
    """Measure every cell: ``long_episodes[speed]`` episodes for the long version, else
    ``episodes``.

    Args:
        cells: the cells and their keepers (:func:`plan`).
        episodes: episodes per cell.
        long_episodes: episodes per cell of the ``long`` group, by the takers' speed.
        workers: worker processes per measurement.
        seed: the test worlds' seed (the same for every cell).
        done: called after each cell with the result, its index and the number of cells.
    """
    out = []
    for i, (cell, keepers) in enumerate(cells):
        n = long_episodes[cell.speed] if cell.group == "long" else episodes
        t0 = time.perf_counter()
        e = measure(
            keepers,
            episodes=n,
            fields=fields_for(n, workers),
            taker_speed=cell.speed,
            seed=seed,
            workers=min(workers, n),
            pass_end_speed=cell.pass_end_speed,
        )
        m = Measured(cell, e, time.perf_counter() - t0)
        out.append(m)
        if done is not None:
            done(m, i, len(cells))
    return out


@dataclass(frozen=True)
class Result:
    """The experiment: its settings, what was trained, every measured cell.

    Attributes:
        settings: the command's settings (seeds, episodes, workers).
        behaviors: the trained behaviors.
        measured: every cell, in plan order.
        seconds: wall-clock time of the whole experiment.
    """

    settings: Mapping[str, Any]
    behaviors: Behaviors
    measured: tuple[Measured, ...]
    seconds: float

    def cell(self, group: str, key: str, speed: float, **kw: Any) -> Measured:
        """The measured cell of ``group`` whose treatment key is ``key`` at ``speed``.

        Raises:
            HitabError: no such cell.
        """
        for m in self.measured:
            c = m.cell
            if (c.group, c.treatment.key, c.speed) == (group, key, speed) and all(
                getattr(c, k) == v for k, v in kw.items()
            ):
                return m
        raise HitabError(f"no measured cell {group}/{key} at speed {speed} {kw}")

    def group(self, group: str) -> list[Measured]:
        """The measured cells of a group, in plan order."""
        return [m for m in self.measured if m.cell.group == group]


__all__ = [
    "DECOMPOSITIONS",
    "Behaviors",
    "Measured",
    "Result",
    "fields_for",
    "measure_all",
    "plan",
    "train_all",
]
