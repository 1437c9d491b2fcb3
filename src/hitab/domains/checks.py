"""The conformance check every world must pass (in the spirit of Gymnasium's ``check_env``).

:func:`check_world` builds worlds from a factory and checks the world contract of
:mod:`hitab.model.world`: a well-formed vocabulary, determinism under a seed, features that are
finite, of the right shape and domain and elementwise (a row alone equals the row in a batch),
behaviors whose hooks run on any subset, JSON-able snapshots.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import numpy as np

from hitab.model.features import FeatureKind
from hitab.model.refs import Ref
from hitab.model.world import Drawing, World

WorldFactory = Callable[[int, int], World]
"""``factory(n_agents, seed) -> World``."""


class WorldCheckError(Exception):
    """A world failed its conformance check."""


def _fail(world: str, msg: str) -> WorldCheckError:
    return WorldCheckError(f"world {world!r}: {msg}")


def _drive(world: World, steps: int, seed: int) -> list[dict[str, Any]]:
    """Run every behavior on random agent subsets for some steps, collecting snapshots."""
    vocab = world.vocabulary()
    targets = sorted(vocab.targets)
    choice = np.random.default_rng(seed)
    shots = []
    behaviors = sorted(vocab.behaviors.values(), key=lambda b: b.name)
    for _ in range(steps):
        world.begin_step()
        assign = choice.integers(0, len(behaviors), size=world.n_agents)
        for k, b in enumerate(behaviors):
            idx = np.flatnonzero(assign == k)
            if idx.size == 0:
                continue
            args = tuple(targets[int(choice.integers(len(targets)))] for _ in b.params)
            b.start(world, idx, args)
            b.step(world, idx, args)
            b.stop(world, idx, args)
        world.advance()
        shots.append(world.snapshot())
    return shots


def _check_scene(name: str, world: World) -> None:
    """The scene follows the page's drawing vocabulary (see :meth:`World.scene`)."""
    scene = world.scene()
    try:
        json.dumps(scene, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise _fail(name, f"scene is not JSON-able: {e}") from None
    missing = {"t", "bounds", "agents", "objects", "targets"} - set(scene)
    if missing:
        raise _fail(name, f"scene lacks {sorted(missing)}")
    bounds = scene["bounds"]
    if not (isinstance(bounds, list) and len(bounds) == 4 and bounds[0] < bounds[2]):
        raise _fail(name, f"scene bounds must be [x0, y0, x1, y1] with x0 < x1, got {bounds!r}")
    if not bounds[1] < bounds[3]:
        raise _fail(name, f"scene bounds must have y0 < y1, got {bounds!r}")
    agents = scene["agents"]
    for key in ("x", "y", "heading", *(("success",) if "success" in agents else ())):
        column = agents.get(key)
        if not isinstance(column, list) or len(column) != world.n_agents:
            raise _fail(name, f"scene agents.{key} must list one value per agent")
    if "success" in agents and world.drawing.success is None:
        raise _fail(name, "the scene marks success but the drawing does not say what it means")
    for obj in scene["objects"]:
        if not isinstance(obj, dict) or not {"x", "y", "r", "label"} <= set(obj):
            raise _fail(name, f"scene objects need x, y, r and label, got {obj!r}")
    for target, point in scene["targets"].items():
        if not (isinstance(point, list) and len(point) == 2):
            raise _fail(name, f"scene target {target!r} must be [x, y], got {point!r}")


def check_world(factory: WorldFactory, *, n_agents: int = 7, steps: int = 25) -> None:
    """Conformance check of a world (in the spirit of Gymnasium's ``check_env``).

    Checks: the vocabulary is well formed and not empty; a world is deterministic under its seed
    (two worlds with the same seed, driven the same way, give equal snapshots; another seed
    differs); every feature returns a finite array of shape (len(idx),) within its domain, for
    every binding of its parameters to targets, and equals the same rows evaluated alone;
    every behavior's hooks run on subsets without error; snapshots are JSON-able; ``t`` advances;
    the drawing is a :class:`~hitab.model.world.Drawing` and every scene follows the page's
    drawing vocabulary (:meth:`~hitab.model.world.World.scene`).

    Raises:
        WorldCheckError: the first failing check.
    """
    w1 = factory(n_agents, 11)
    name = w1.name or type(w1).__name__
    vocab = w1.vocabulary()
    if not vocab.features or not vocab.behaviors:
        raise _fail(name, "declares no features or no behaviors")
    if w1.n_agents != n_agents:
        raise _fail(name, f"n_agents is {w1.n_agents}, expected {n_agents}")
    try:
        json.dumps(w1.snapshot())
    except TypeError as e:
        raise _fail(name, f"snapshot is not JSON-able: {e}") from None
    if not isinstance(w1.drawing, Drawing):
        raise _fail(name, f"drawing must be a Drawing, got {type(w1.drawing).__name__}")
    _check_scene(name, w1)
    targets = sorted(vocab.targets)
    for t in targets:
        pos = w1.resolve(t, np.arange(n_agents))
        if pos.shape != (n_agents, 2):
            raise _fail(
                name, f"target {t!r} resolves to shape {pos.shape}, expected ({n_agents}, 2)"
            )
    s1 = _drive(w1, steps, 5)
    _check_scene(name, w1)
    s2 = _drive(factory(n_agents, 11), steps, 5)
    if json.dumps(s1) != json.dumps(s2):
        raise _fail(name, "two worlds with the same seed, driven the same way, differ")
    if w1.t != steps:
        raise _fail(name, f"t is {w1.t} after {steps} steps")
    s3 = _drive(factory(n_agents, 12), steps, 5)
    if json.dumps(s1) == json.dumps(s3):
        raise _fail(name, "worlds with different seeds give identical runs")
    idx = np.arange(n_agents)
    for spec in vocab.features.values():
        bindings = [()] if not spec.params else [(t,) * len(spec.params) for t in targets]
        for args in bindings:
            ref = Ref(spec.name, args)
            v = w1.feature(ref, idx)
            if v.shape != (n_agents,):
                raise _fail(name, f"feature {ref} has shape {v.shape}, expected ({n_agents},)")
            if not np.all(np.isfinite(v)):
                raise _fail(name, f"feature {ref} returned non-finite values")
            d = spec.domain
            if d.kind is FeatureKind.BOOLEAN and not np.all(np.isin(v, (0.0, 1.0))):
                raise _fail(name, f"boolean feature {ref} returned values other than 0 and 1")
            if d.kind is FeatureKind.CATEGORICAL and not np.all(
                np.isin(v, np.arange(len(d.values)))
            ):
                raise _fail(name, f"categorical feature {ref} returned a value out of range")
            if d.kind is FeatureKind.TOROIDAL and not np.all((v >= 0) & (v < (d.period or 0))):
                raise _fail(name, f"toroidal feature {ref} returned values outside [0, period)")
            single = np.array([w1.feature(ref, np.array([i]))[0] for i in idx])
            if not np.array_equal(single, v):
                raise _fail(name, f"feature {ref} differs when evaluated one agent at a time")
