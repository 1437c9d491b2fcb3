"""The curricula train exactly what the training code before them trained.

Servo, foraging and keepaway each had their own way of writing a curriculum (teacher subclasses
driven by ``teach``, functions driving ``run_teacher`` and ``coach``, and ``Lesson``/``Round``
records driving ``teach`` and ``bootstrap``); all three now write a
:class:`~hitab.training.curriculum.Curriculum`. The same seeds must give the same examples:
``golden-curricula.json`` holds, for seed 0, the sample counts and digests (:func:`digest`) of
every automaton the old code trained, recorded by that code at commit fce9267, before the port,
with the digests below, from the same calls as here (``train_all`` of the servo experiment, the
old ``train_behaviors``, ``train_controllers`` with the legacy design, and keepaway's ``train``
and ``train_without_bootstrap`` with the experiment's budget). The old code is gone, so comparing
old and new in one run is impossible: the file is committed instead, and must never be
regenerated from the new code to make this test pass. Foraging is recorded at the reduced effort
its tests use (0.1); servo and keepaway have no effort to reduce. The foraging controllers' four
digests (and the foraging document's) were recorded again by the old code at commit b05c1c0,
after the controllers gained a statistic (``agents-done``) that every controller example
records: their sample counts did not move, and the old and the new code give the same digests
there. The keepaway entries were recorded again at commit f6594c8, by the curriculum, after the
keepaway world itself changed (what the players sense, the passes' end speed, the takers'
interception): on that world, too, the old and the new training code had been checked to give the
same documents before the old code went. From here on the file guards the trainings against any
change nobody meant: a change that alters what a world does records its entries again and says so
here.

A digest is the SHA-256 of an automaton's ``hitab.automaton/1`` object (its states, features,
classifier and every example with every feature value) as canonical JSON, each float rounded to
:data:`SIGNIFICANT` significant digits: the same training gives the same digest, while the last
bits of a float, which another build of numpy or libm may change, do not count (the keepaway
behaviors committed in ``docs/results``, made on another machine, differ from this machine's in
the last digit of some values, and digest the same).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pytest

from hitab.domains.foraging.design import LEGACY
from hitab.domains.foraging.training import train_behaviors
from hitab.domains.keepaway.training import train, train_without_bootstrap
from hitab.domains.servo import Servo
from hitab.experiments.servo import train_all
from hitab.model.document import automaton_to_dict
from hitab.training.library import Library
from hitab.training.storage import Database

SIGNIFICANT = 10
"""Significant digits of each float in a digest."""


def canonical(x: Any) -> Any:
    """``x`` with every float rounded to :data:`SIGNIFICANT` significant digits."""
    if isinstance(x, bool) or x is None or isinstance(x, (int, str)):
        return x
    if isinstance(x, float):
        return float(f"{x:.{SIGNIFICANT}g}")
    if isinstance(x, Mapping):
        return {str(k): canonical(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [canonical(v) for v in x]
    raise TypeError(f"cannot digest a {type(x).__name__}")


def digest(x: Any) -> str:
    """The digest of JSON-able data (first 16 hex digits of the SHA-256)."""
    text = json.dumps(canonical(x), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def automata(objects: Iterable[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per automaton object (``automaton_to_dict``): its sample counts and digest, by name."""
    out: dict[str, dict[str, Any]] = {}
    for a in objects:
        examples = a["examples"]
        out[a["name"]] = {
            "total": len(examples),
            "provided": sum(e.get("provided", True) for e in examples),
            "digest": digest(a),
        }
    return out


GOLDEN: dict[str, Any] = json.loads((Path(__file__).with_name("golden-curricula.json")).read_text())


def test_servo() -> None:
    lib = Library(Database(":memory:"), Servo)
    trained = train_all(lib, 0, curve_trials=None)
    got = {
        "automata": automata(automaton_to_dict(lib.get(n)) for n in trained),
        "episodes": {n: [len(t.logs), t.corrections, t.saved.version] for n, t in trained.items()},
        "documents": {n: digest(lib.export(n)) for n in trained},
    }
    assert got == GOLDEN["servo"]


def test_servo_learning_curve() -> None:
    curve = train_all(Library(Database(":memory:"), Servo), 0, curve_trials=1)["servo"].curve
    got = [[p.episode, p.counts.total, p.counts.provided, p.successes] for p in curve]
    assert got == GOLDEN["servo-curve"]


@pytest.mark.slow
def test_foraging() -> None:
    d = train_behaviors(0, GOLDEN["foraging"]["effort"]).to_dict()
    assert automata([*d["agents"], d["level1"], d["upper"]]) == GOLDEN["foraging"]["automata"]
    assert digest(d) == GOLDEN["foraging"]["digest"]
    legacy = train_behaviors(0, GOLDEN["foraging-legacy"]["effort"], LEGACY).to_dict()
    got = automata([legacy["level1"], legacy["upper"]])
    assert got == GOLDEN["foraging-legacy"]["automata"]


@pytest.mark.slow
@pytest.mark.parametrize("decomposition", ["A", "B"])
def test_keepaway(decomposition: str) -> None:
    trained = train(decomposition, 0)
    d = trained.to_dict()
    want = GOLDEN[f"keepaway-{decomposition}"]
    assert automata(d["document"]["automata"]) == want["automata"]
    rounds = [
        [r["round"], r["trainee"], *r["counts"], r["corrections"], digest(r["document"])]
        for r in d["rounds"]
    ]
    assert rounds == want["rounds"]
    assert digest(d) == want["digest"]
    control = GOLDEN[f"keepaway-{decomposition}-control"]
    budget = trained.counts[list(trained.counts)[-1]].total
    assert budget == control["budget"]
    c = train_without_bootstrap(decomposition, budget, 0).to_dict()
    assert automata(c["document"]["automata"]) == control["automata"]
    assert digest(c) == control["digest"]
