"""Training the decompositions and measuring every cell of the keepaway experiment.

:func:`train_all` trains both decompositions with bootstrapping (every training seed) and the
no-bootstrapping controls with the same number of examples; :func:`plan` lists every cell with
the keepers it runs; :func:`measure_all` measures them, chunk by chunk.

A cell of ``n`` episodes is ``n / CHUNK`` chunks (or one chunk of ``n`` episodes if ``n`` is
smaller): chunk ``c`` plays :data:`~hitab.experiments.keepaway.design.CHUNK` episodes on its own
fields, its worlds seeded from the test seed and ``c`` (the same for every cell, so treatments
meet the same placements). A chunk is a pure function of its keepers, settings, size and seed,
so it is kept in a run store (:mod:`hitab.experiments.runstore`) as soon as it ends and reused
when an interrupted experiment runs again with the same code. The main table's cells come first,
in rounds (every main cell's chunk 0, then every main cell's chunk 1, ...), then every other
cell, in rounds too: a store that holds ``k`` rounds of the main table has ``k`` chunks of every
main cell, and the headline is complete before any ablation is measured.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from hitab.domains.keepaway.episodes import Episodes
from hitab.domains.keepaway.evaluation import Keepers, measure
from hitab.domains.keepaway.teachers import LITERAL_B, Thresholds
from hitab.domains.keepaway.training import (
    TRAIN_SPEED,
    Trained,
    train,
    train_without_bootstrap,
)
from hitab.errors import HitabError
from hitab.experiments.keepaway.design import (
    CHUNK,
    CHUNK_FIELDS,
    COLLISIONS,
    FRAMEWORK_PASS_A,
    HELD_PATH,
    MAIN,
    NO_NOISE,
    NO_SENSOR_NOISE,
    ONE_TOUCH,
    RULES,
    SPEEDS,
    TEST_SEED,
    TRAINED,
    ZERO_PASS_B,
    Cell,
    Treatment,
)
from hitab.experiments.runstore import RunStore, digest, run_key, typed

DECOMPOSITIONS = ("A", "B")
ROUND_CAP = 600.0
"""Seconds after which an episode of the bootstrapping rounds' cells is cut: a top level
after an early round may keep the ball from slow takers indefinitely (A after round 0, whose
passer chases his own pass), and a cell must end. Cut episodes are counted in the report;
no other cell is capped."""
CAPPED = ("rounds", "no-bootstrap")
"""The groups whose episodes are cut at :data:`ROUND_CAP`."""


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

    def seeds(self, decomposition: str) -> tuple[Trained, ...]:
        """The decomposition trained with every seed, the training seed first."""
        return (self.trained[decomposition], *self.sweep.get(decomposition, ()))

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


def plan(behaviors: Behaviors) -> list[tuple[Cell, Keepers]]:
    """Every cell of the experiment with its keepers, the main table's first."""
    b = behaviors
    out: list[tuple[Cell, Keepers]] = []
    first = {d: Keepers(document=b.trained[d].document) for d in DECOMPOSITIONS}
    baseline = {t.key: Keepers(baseline=t.name) for t in MAIN if t.kind == "baseline"}
    for speed in SPEEDS:
        for t in MAIN:
            if t.kind == "trained":
                for tr in b.seeds(t.name):
                    cell = Cell("main", t, speed, variant=f"seed {tr.seed}")
                    out.append((cell, Keepers(document=tr.document)))
            else:
                out.append((Cell("main", t, speed), baseline[t.key]))
    for speed in SPEEDS:
        for name in DECOMPOSITIONS:
            out.append((Cell("rules", RULES[name], speed), Keepers(rules=name)))
        out += [
            (Cell("pass", TRAINED["A"], speed, FRAMEWORK_PASS_A), first["A"]),
            (Cell("pass", RULES["A"], speed, FRAMEWORK_PASS_A), Keepers(rules="A")),
            (Cell("pass", TRAINED["B"], speed, ZERO_PASS_B), first["B"]),
        ]
        hand = next(t for t in MAIN if t.key == "hand-coded")
        hold = next(t for t in MAIN if t.key == "hold")
        for settings in (NO_SENSOR_NOISE, NO_NOISE):
            out.append((Cell("noise", hand, speed, settings), baseline["hand-coded"]))
            for d in DECOMPOSITIONS:
                out.append((Cell("noise", TRAINED[d], speed, settings), first[d]))
        out += [
            (Cell("takers", hand, speed, HELD_PATH), baseline["hand-coded"]),
            (Cell("takers", hold, speed, HELD_PATH), baseline["hold"]),
            (Cell("collisions", hand, speed, COLLISIONS), baseline["hand-coded"]),
        ]
        for d in DECOMPOSITIONS:
            out.append((Cell("collisions", TRAINED[d], speed, COLLISIONS), first[d]))
        out.append(
            (
                Cell("one-touch", ONE_TOUCH, speed),
                Keepers(rules="A", thresholds=Thresholds(pass_within=math.inf)),
            )
        )
        out.append((Cell("freeze", RULES[LITERAL_B], speed), Keepers(rules=LITERAL_B)))
    for d in DECOMPOSITIONS:
        speed = TRAIN_SPEED[d]
        for r in b.trained[d].rounds:
            t = _round_treatment(d, f"after round {r.round}", f"round{r.round}")
            cell = Cell("rounds", t, speed, variant=f"round {r.round}")
            out.append((cell, Keepers(document=r.document)))
        t = _round_treatment(d, "without bootstrapping", "no-bootstrap")
        out.append((Cell("no-bootstrap", t, speed), Keepers(document=b.controls[d].document)))
    return out


@dataclass(frozen=True)
class Measured:
    """One measured cell.

    Attributes:
        cell: its settings.
        episodes: the episodes, chunk by chunk (each chunk's the first to start,
            :func:`~hitab.domains.keepaway.evaluation.run_episodes`; fields numbered across
            chunks).
        seconds: wall-clock time the measurement took (for stored chunks, when they were run).
        stored: chunks loaded from the run store.
        chunks: chunks in all.
        planned: the episodes the cell's size needs (more than it has in a report of a run
            under way, :func:`measure_all`'s ``stored_only``; 0: what it has).
    """

    cell: Cell
    episodes: Episodes
    seconds: float
    stored: int = 0
    chunks: int = 1
    planned: int = 0

    @property
    def partial(self) -> bool:
        """Whether the cell has fewer episodes than its size needs."""
        return len(self.episodes) < self.planned


@dataclass(frozen=True)
class Chunk:
    """One chunk's episodes, as the run store keeps them.

    Attributes:
        field: each episode's field (within the chunk).
        seconds: its length.
        passes: its completed passes.
        taken: whether the takers ended it.
        ended_at: the world's time when it ended.
        cut: whether it was cut at the length cap (:data:`ROUND_CAP`).
        wall_s: the wall-clock time the chunk took.
    """

    field: list[int]
    seconds: list[float]
    passes: list[int]
    taken: list[bool]
    ended_at: list[int]
    cut: list[bool]
    wall_s: float

    def episodes(self) -> Episodes:
        """As :class:`Episodes`."""
        return Episodes(
            np.asarray(self.field, dtype=np.intp),
            np.asarray(self.seconds, dtype=np.float64),
            np.asarray(self.passes, dtype=np.intp),
            np.asarray(self.taken, dtype=bool),
            np.asarray(self.ended_at, dtype=np.intp),
            np.asarray(self.cut, dtype=bool),
        )


def chunks_of(episodes: int) -> list[tuple[int, int]]:
    """The chunks of a cell of ``episodes`` episodes: (episodes, fields) each.

    Raises:
        HitabError: more than one chunk's worth that is not a whole number of chunks.
    """
    if episodes < 1:
        raise HitabError(f"a cell needs at least one episode, got {episodes}")
    if episodes <= CHUNK:
        return [(episodes, max(1, min(episodes // 2, CHUNK_FIELDS)))]
    if episodes % CHUNK:
        raise HitabError(
            f"a cell of more than {CHUNK:,} episodes is whole chunks of {CHUNK:,}, got {episodes:,}"
        )
    return [(CHUNK, CHUNK_FIELDS)] * (episodes // CHUNK)


def chunk_seed(test_seed: int, chunk: int) -> int:
    """The test worlds' seed of chunk ``chunk``, drawn from the test seed (the same for every
    cell)."""
    return int(np.random.SeedSequence([test_seed, chunk]).generate_state(1)[0])


def _keepers_fields(k: Keepers) -> dict[str, Any]:
    return {
        "baseline": k.baseline,
        "document": digest(k.document) if k.document is not None else None,
        "rules": k.rules,
        "thresholds": asdict(k.thresholds) if k.thresholds is not None else None,
    }


def chunk_key(
    keepers: Keepers,
    cell: Cell,
    size: tuple[int, int],
    seed: int,
    workers: int,
    code: str | None = None,
) -> str:
    """The run store's key of one chunk: everything its episodes depend on, and the code."""
    fields = {
        "experiment": "keepaway",
        "keepers": _keepers_fields(keepers),
        "taker_speed": cell.speed,
        "settings": cell.settings.to_dict(),
        "episodes": size[0],
        "fields": size[1],
        "seed": seed,
        "workers": workers,
        "max_seconds": ROUND_CAP if cell.group in CAPPED else None,
    }
    return run_key(fields, code)


def _stored_chunk(stored: Mapping[str, Any], size: tuple[int, int]) -> Chunk:
    """A stored chunk, refused (:class:`HitabError`) unless it is one of ``size``."""
    c = typed(Chunk, stored)
    n, f = size
    lengths = {len(x) for x in (c.field, c.seconds, c.passes, c.taken, c.ended_at, c.cut)}
    if lengths != {n}:
        raise HitabError(f"a chunk of {n} episodes has columns of lengths {sorted(lengths)}")
    if any(not 0 <= x < f for x in c.field) or any(s <= 0 for s in c.seconds):
        raise HitabError(f"a chunk's fields are not in [0, {f}) or an episode is not positive")
    return c


def _schedule(groups: Sequence[str], counts: Sequence[int]) -> list[tuple[int, int]]:
    """The order the chunks are measured in, as (cell index, chunk index): the main cells'
    chunks in rounds, then the other cells' in rounds (a cell's chunks in their order)."""
    order = []
    for main in (True, False):
        cells = [i for i, g in enumerate(groups) if (g == "main") == main]
        for round_ in range(max((counts[i] for i in cells), default=0)):
            order += [(i, round_) for i in cells if round_ < counts[i]]
    return order


def measure_all(
    cells: Sequence[tuple[Cell, Keepers]],
    *,
    episodes: Mapping[str, int],
    store: RunStore,
    workers: int = 1,
    seed: int = TEST_SEED,
    resume: bool = True,
    code: str | None = None,
    stored_only: bool = False,
    done: Callable[[Cell, int, int, float, bool], None] | None = None,
) -> list[Measured]:
    """Measure every cell, chunk by chunk, keeping each chunk in ``store`` as it ends.

    Args:
        cells: the cells and their keepers (:func:`plan`).
        episodes: episodes per cell by group (``"main"`` and ``"other"`` for every other).
        store: the run store.
        workers: worker processes per chunk.
        seed: the test seed.
        resume: reuse the chunks the store holds (same keepers, settings, size, seed, code).
        code: the code digest of another version: load its stored chunks and run nothing
            (every chunk must be in the store, unless ``stored_only``).
        stored_only: run nothing and take what the store holds: each cell's stored chunks
            from its first up to the first missing one (a report of a run under way; a cell
            with none is left out, the others say how many they have).
        done: called after each chunk with its cell, index, the cell's chunk count, its
            wall-clock seconds and whether it came from the store.

    Returns:
        the measured cells, in the order of ``cells`` (without the cells ``stored_only``
        found no chunk of).
    """
    if code is not None and (len(code) != 64 or any(c not in "0123456789abcdef" for c in code)):
        raise HitabError(f"a code digest is 64 hexadecimal digits, got {code!r}")
    sizes = [chunks_of(episodes.get(c.group, episodes["other"])) for c, _ in cells]
    parts: list[list[Chunk]] = [[] for _ in cells]
    loaded = [0] * len(cells)
    gap = [False] * len(cells)
    for i, round_ in _schedule([c.group for c, _ in cells], [len(s) for s in sizes]):
        (cell, keepers), chunks = cells[i], sizes[i]
        if gap[i]:
            continue
        size = chunks[round_]
        s = chunk_seed(seed, round_)
        key = chunk_key(keepers, cell, size, s, workers, code)
        got = (
            store.load(key, functools.partial(_stored_chunk, size=size))
            if resume or code or stored_only
            else None
        )
        from_store = got is not None
        if got is None:
            if stored_only:
                gap[i] = True
                continue
            if code is not None:
                raise HitabError(
                    f"chunk {round_} of cell {cell.key} is not in {store.path} for code "
                    f"{code[:12]}: a report of stored runs needs all"
                )
            t0 = time.perf_counter()
            e = measure(
                keepers,
                episodes=size[0],
                fields=size[1],
                taker_speed=cell.speed,
                seed=s,
                workers=min(workers, size[1]),
                settings=cell.settings,
                max_seconds=ROUND_CAP if cell.group in CAPPED else None,
            )
            got = Chunk(
                e.field.tolist(),
                e.seconds.tolist(),
                e.passes.tolist(),
                e.taken.tolist(),
                e.ended_at.tolist(),
                e.cut.tolist(),
                time.perf_counter() - t0,
            )
            store.put(key, asdict(got))
        else:
            loaded[i] += 1
        parts[i].append(got)
        if done is not None:
            done(cell, round_, len(chunks), got.wall_s, from_store)
    out = []
    for i, (cell, _) in enumerate(cells):
        if not parts[i]:
            continue
        fields = [sz[1] for sz in sizes[i][: len(parts[i])]]
        offsets = [int(o) for o in np.cumsum([0, *fields[:-1]])]
        merged = Episodes.concatenate([c.episodes() for c in parts[i]], offsets)
        wall = float(sum(c.wall_s for c in parts[i]))
        planned = sum(sz[0] for sz in sizes[i])
        out.append(Measured(cell, merged, wall, loaded[i], len(parts[i]), planned))
    return out


class MissingCellError(HitabError):
    """A cell the report asks for is not measured (a report of a run under way)."""


@dataclass(frozen=True)
class Result:
    """The experiment: its settings, what was trained, every measured cell.

    Attributes:
        settings: the command's settings (seeds, episodes, workers).
        behaviors: the trained behaviors.
        measured: every cell, in plan order.
        seconds: wall-clock time of the whole experiment.
        missing: the planned cells with no episode yet (a report of a run under way).
    """

    settings: Mapping[str, Any]
    behaviors: Behaviors
    measured: tuple[Measured, ...]
    seconds: float
    missing: tuple[Cell, ...] = ()

    @property
    def partial(self) -> bool:
        """Whether a planned cell is missing or has fewer episodes than its size needs."""
        return bool(self.missing) or any(m.partial for m in self.measured)

    def cell(self, group: str, key: str, speed: float, **kw: Any) -> Measured:
        """The measured cell of ``group`` whose treatment key is ``key`` at ``speed`` (and
        whose other attributes, e.g. ``variant`` or ``settings``, are ``kw``).

        Raises:
            MissingCellError: no such cell (a planned one not yet measured, or none planned).
        """
        for m in self.measured:
            c = m.cell
            if (c.group, c.treatment.key, c.speed) == (group, key, speed) and all(
                getattr(c, k) == v for k, v in kw.items()
            ):
                return m
        what = "".join(
            f", {v.label()}" if hasattr(v, "label") else f", {k} {v}" for k, v in kw.items()
        )
        raise MissingCellError(f"no measured cell {group}/{key} at taker speed {speed:g}{what}")

    def group(self, group: str) -> list[Measured]:
        """The measured cells of a group, in plan order."""
        return [m for m in self.measured if m.cell.group == group]


__all__ = [
    "CAPPED",
    "DECOMPOSITIONS",
    "ROUND_CAP",
    "Behaviors",
    "Chunk",
    "Measured",
    "MissingCellError",
    "Result",
    "chunk_key",
    "chunk_seed",
    "chunks_of",
    "measure_all",
    "plan",
    "train_all",
]
