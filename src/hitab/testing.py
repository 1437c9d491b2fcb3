"""Random automata for property tests: nested libraries with flags, counters and mixed leaves.

:func:`random_library` builds, from one seed, a library of automata nested ``depth`` levels deep
over a world's vocabulary, with random states (behaviors with target or parameter bindings,
sub-automata, flag and counter states), random feature selections (world features and the
built-ins) and random examples. Duplicated feature vectors with different next states give
probabilistic leaves. The tests feed it seeds from hypothesis and run the result through both
runtimes; users can do the same with their own worlds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hitab.model.automaton import (
    COUNTER_DOMAIN,
    Automaton,
    Catalog,
    ClassifierSpec,
    Example,
    State,
    StateKind,
    Vocabulary,
)
from hitab.model.behaviors import TargetSpec
from hitab.model.features import Domain, FeatureKind, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.teams.hierarchy import ControllerLayer, ControllerSpec
from hitab.teams.statistics import (
    all_flag,
    any_feature,
    any_flag,
    count_feature,
    count_flag,
    count_leaf_flag,
    mean_feature,
)


@dataclass(frozen=True)
class RandomCase:
    """A generated library and the automaton to run."""

    catalog: Catalog
    root: Automaton


def _value(domain: Domain, rng: np.random.Generator) -> float:
    if domain.kind is FeatureKind.CONTINUOUS:
        if domain == COUNTER_DOMAIN:
            return float(rng.integers(0, 4))
        return float(rng.uniform(domain.low or 0.0, domain.high or 1.0))
    if domain.kind is FeatureKind.TOROIDAL:
        return float(rng.uniform(0, domain.period or 1.0))
    return float(rng.integers(0, domain.n_values))


def _classifier(rng: np.random.Generator, allow_svm: bool) -> ClassifierSpec:
    """A random classifier spec, its sampling rule (``docs/model.md``) drawn too."""
    r = rng.random()
    sampling = "majority" if rng.random() < 0.25 else "proportional"
    if r < 0.7:
        return ClassifierSpec(
            "c45",
            {
                "min_samples_leaf": int(rng.integers(1, 3)),
                "max_depth": None if rng.random() < 0.6 else int(rng.integers(1, 4)),
                "pruning": "pep" if rng.random() < 0.3 else "none",
                "sampling": sampling,
            },
        )
    if r < 0.95 or not allow_svm:
        return ClassifierSpec("knn", {"k": int(rng.integers(1, 4)), "sampling": sampling})
    return ClassifierSpec("svm", {"sampling": sampling})


def random_library(
    vocabulary: Vocabulary,
    seed: int,
    *,
    depth: int = 3,
    per_level: int = 2,
    allow_svm: bool = False,
    prefix: str = "a",
) -> RandomCase:
    """Build a random library whose root automaton nests ``depth`` levels deep.

    Args:
        vocabulary: the world's vocabulary.
        seed: everything is drawn from ``numpy.random.default_rng(seed)``.
        depth: levels of automata (1 = only basic behaviors).
        per_level: automata generated per level below the root.
        allow_svm: also draw SVM classifiers (slower to fit).
        prefix: automaton names are ``{prefix}{level}-{k}``.
    """
    rng = np.random.default_rng(seed)
    catalog = Catalog(vocabulary)
    targets = sorted(vocabulary.targets)
    behaviors = sorted(vocabulary.behaviors)
    world_features = sorted(vocabulary.features)
    below: list[Automaton] = []
    root: Automaton | None = None
    for level in range(depth):
        count = 1 if level == depth - 1 else per_level
        made: list[Automaton] = []
        for k in range(count):
            name = f"{prefix}{level}-{k}"
            params: tuple[str, ...] = ("P",) if rng.random() < 0.4 and level < depth - 1 else ()

            def bind(n: int, params: tuple[str, ...] = params) -> tuple[str, ...]:
                return tuple(
                    params[0]
                    if params and rng.random() < 0.5
                    else targets[rng.integers(len(targets))]
                    for _ in range(n)
                )

            states = [State("start", StateKind.START)]
            for i in range(int(rng.integers(1, 4))):
                b = vocabulary.behaviors[behaviors[rng.integers(len(behaviors))]]
                states.append(State(f"b{i}", StateKind.BEHAVIOR, Ref(b.name, bind(len(b.params)))))
            children: list[Automaton] = []
            if below:
                for i in range(int(rng.integers(1, 3))):
                    c = below[rng.integers(len(below))]
                    children.append(c)
                    states.append(
                        State(f"c{i}", StateKind.AUTOMATON, Ref(c.name, bind(len(c.params))))
                    )
            flag_names = ["done", "failed", "custom"]
            for f in rng.permutation(flag_names)[: int(rng.integers(0, 3))]:
                states.append(State(str(f), StateKind.FLAG))
            has_counter = rng.random() < 0.5
            if has_counter:
                states.append(State("inc", StateKind.INCREMENT_COUNTER))
                if rng.random() < 0.5:
                    states.append(State("reset", StateKind.RESET_COUNTER))
            feats: list[Ref] = []
            for fname in rng.permutation(world_features)[: int(rng.integers(1, 4))]:
                spec = vocabulary.features[str(fname)]
                feats.append(Ref(spec.name, bind(len(spec.params))))
            if has_counter:
                feats.append(Ref("counter"))
            if children:
                child_flags = sorted({f for c in children for f in c.flags})
                if child_flags and rng.random() < 0.8:
                    feats.append(
                        Ref("done")
                        if "done" in child_flags and rng.random() < 0.5
                        else Ref("flag", (child_flags[rng.integers(len(child_flags))],))
                    )
                if rng.random() < 0.3:
                    feats.append(Ref("child-counter"))
            if (
                params
                and not any(params[0] in s.run.args for s in states if s.run)
                and not any(params[0] in f.args for f in feats)
            ):
                params = ()
                states = [
                    s
                    if s.run is None or "P" not in s.run.args
                    else State(
                        s.name, s.kind, Ref(s.run.name, tuple(targets[0] for _ in s.run.args))
                    )
                    for s in states
                ]
            draft = Automaton(name, tuple(states), tuple(feats), params)
            domains = {str(f): catalog.feature_domain(f, draft) for f in feats}
            examples: list[Example] = []
            names = [s.name for s in states]
            for s in states:
                if s.kind is StateKind.FLAG:
                    continue
                # The start state always has examples, so every automaton gets going.
                n_ex = int(rng.integers(1 if s.kind is StateKind.START else 0, 6))
                vectors = [{k: _value(d, rng) for k, d in domains.items()} for _ in range(n_ex)]
                for v in vectors:
                    examples.append(Example(s.name, names[rng.integers(len(names))], v))
                    if rng.random() < 0.4:  # same vector, another next state: a mixed leaf
                        examples.append(Example(s.name, names[rng.integers(len(names))], v))
            a = draft.replace(examples=tuple(examples), classifier=_classifier(rng, allow_svm))
            catalog.add(a)
            made.append(a)
            root = a
        below = made
    if root is None:
        raise ValueError(f"depth must be at least 1, got {depth}")
    return RandomCase(catalog, root)


def _labelled(
    a: Automaton,
    catalog: Catalog,
    rule: dict[str, Callable[[dict[str, float]], str]],
    per_state: int,
    rng: np.random.Generator,
) -> Automaton:
    """``a`` with ``per_state`` examples per state in ``rule``, labelled by that rule."""
    domains = {str(f): catalog.feature_domain(f, a) for f in a.features}
    examples = []
    for state, teacher in rule.items():
        for _ in range(per_state):
            v = {k: _value(d, rng) for k, d in domains.items()}
            examples.append(Example(state, teacher(v), v))
    return a.replace(examples=tuple(examples))


def three_level_library(vocabulary: Vocabulary, seed: int = 0, per_state: int = 10) -> RandomCase:
    """A meaningful three-level testbed library: ``main`` runs ``patrol`` runs ``seek(X)``.

    Each automaton's examples are random feature vectors labelled by a fixed rule, so its
    classifiers are real decision trees (the benchmark's workload), not single leaves.
    """
    rng = np.random.default_rng(seed)
    catalog = Catalog(vocabulary)
    S, B, A = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON
    seek = Automaton(
        "seek",
        (
            State("start", S),
            State("go", B, Ref("goto", ("X",))),
            State("left", B, Ref("turn-left")),
            State("ahead", B, Ref("forward")),
            State("done", StateKind.FLAG),
        ),
        (Ref("distance-to", ("X",)), Ref("direction-to", ("X",)), Ref("near", ("X",))),
        ("X",),
    )

    def steer(v: dict[str, float]) -> str:
        if v["near(X)"] or v["distance-to(X)"] < 1.5:
            return "done"
        angle = v["direction-to(X)"]
        return (
            "ahead"
            if angle < 0.4 or angle > 2 * np.pi - 0.4
            else ("left" if angle < np.pi else "go")
        )

    seek = catalog.add(
        _labelled(
            seek, catalog, dict.fromkeys(("start", "go", "left", "ahead"), steer), per_state, rng
        )
    )
    patrol = Automaton(
        "patrol",
        (
            State("start", S),
            State("to-beacon", A, Ref("seek", ("beacon",))),
            State("to-home", A, Ref("seek", ("home",))),
            State("wander", B, Ref("wander")),
            State("done", StateKind.FLAG),
        ),
        (Ref("done"), Ref("energy"), Ref("zone")),
    )

    def legs(v: dict[str, float]) -> str:
        if v["energy"] < 0.2:
            return "done"
        if v["done"]:
            return "wander" if v["zone"] in (0.0, 2.0) else "to-home"
        return "to-beacon" if v["energy"] > 0.6 else "to-home"

    patrol = catalog.add(
        _labelled(
            patrol,
            catalog,
            dict.fromkeys(("start", "to-beacon", "to-home", "wander"), legs),
            per_state,
            rng,
        )
    )
    main = Automaton(
        "main",
        (
            State("start", S),
            State("patrol", A, Ref("patrol")),
            State("rest", B, Ref("rest")),
            State("jump", B, Ref("jump")),
            State("count", StateKind.INCREMENT_COUNTER),
        ),
        (Ref("done"), Ref("energy"), Ref("counter"), Ref("near", ("beacon",))),
    )

    def top(v: dict[str, float]) -> str:
        if v["near(beacon)"] and v["counter"] < 3:
            return "jump"
        if v["done"] or v["energy"] < 0.25:
            return "rest"
        return "patrol" if v["energy"] > 0.7 else "count"

    main = catalog.add(
        _labelled(
            main,
            catalog,
            dict.fromkeys(("start", "patrol", "rest", "jump", "count"), top),
            per_state,
            rng,
        )
    )
    return RandomCase(catalog, main)


def controllers_for_testbed(level: int = 1) -> ControllerSpec:
    """Controller features and targets for testbed hierarchies (tests and benchmarks).

    Features: ``someone-done``, ``everyone-done`` and ``how-many-done`` (flags of the
    subordinates' commanded behaviors), ``agents-done`` (how many agents under the controller
    raised ``done``), ``someone-near-home`` and ``how-many-near-home`` (level
    1: a subordinate's ``near(home)``; above: a subordinate controller's ``someone-near-home``),
    ``mean-energy`` (the mean of the agents' ``energy``, or of the subordinate controllers'
    ``mean-energy``). Target: ``group-centre``, the mean position of the agents under the
    controller.
    """
    near = "near(home)" if level == 1 else "someone-near-home"
    from hitab.domains.testbed.world import Testbed

    def centre(layer: ControllerLayer, idx: IntArray) -> FloatArray:
        base = layer.base
        if not isinstance(base, Testbed):
            raise ValueError(f"testbed controllers over world {base.name!r}")
        pos: FloatArray = base.pos[layer.leaves[idx]].mean(axis=1)
        return pos

    return ControllerSpec(
        features=(
            any_flag("someone-done", "done"),
            all_flag("everyone-done", "done"),
            count_flag("how-many-done", "done", 3.0),
            count_leaf_flag("agents-done", "done", 9.0),
            any_feature("someone-near-home", near),
            count_feature("how-many-near-home", near, 3.0),
            mean_feature(
                "mean-energy", "energy" if level == 1 else "mean-energy", Domain.continuous(0, 1)
            ),
        ),
        targets=((TargetSpec("group-centre", "mean position of my agents"), centre),),
    )


__all__ = ["RandomCase", "controllers_for_testbed", "random_library", "three_level_library"]


def chain_document(n: int, world: str = "testbed", behavior: str = "rest") -> dict[str, Any]:
    """A hostile ``hitab.automaton/1`` document: ``c0`` runs ``behavior``, each ``c{i}`` runs
    ``c{i-1}``, so the main automaton ``c{n-1}`` nests ``n`` deep."""
    automata = [
        {
            "name": f"c{i}",
            "states": [
                {"name": "start", "kind": "start"},
                {"name": "s", "run": f"c{i - 1}" if i else behavior},
            ],
        }
        for i in range(n)
    ]
    return {
        "format": "hitab.automaton/1",
        "world": world,
        "main": f"c{n - 1}",
        "automata": automata,
    }
