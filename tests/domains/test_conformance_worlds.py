"""Every registered world passes the conformance check; the registry is complete."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
from typing import ClassVar

import numpy as np
import pytest

import hitab.domains
from hitab.domains import WorldCheckError, all_domains, check_world, get_world
from hitab.domains.checks import check_scripts
from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    controller_scripts,
    controller_spec,
    forage_compiled,
)
from hitab.domains.foraging.world import DELIVERY_RANGE, Foraging
from hitab.domains.testbed import kernels as testbed_kernels
from hitab.domains.testbed.world import Testbed
from hitab.model.automaton import Vocabulary
from hitab.model.compiled import CompiledFeature
from hitab.model.world import World
from hitab.runtime.backend import available_backends


@pytest.mark.parametrize("name", sorted(all_domains()))
def test_world_conforms(name: str) -> None:
    spec = all_domains()[name]
    check_world(lambda n, seed: spec.world(n, seed))
    # The world the trainer builds for a team (e.g. another field for large teams) too. It may
    # round the team up (keepaway: whole fields of three keepers), never down, and keeps a
    # rounded size as it is, so it is checked at the size it builds for 7.
    n = spec.new_world(7, 0).n_agents
    assert n >= 7
    check_world(lambda k, seed: spec.new_world(k, seed), n_agents=n)


def test_registry_is_complete() -> None:
    """Every World subclass defined under hitab.domains is registered under its name."""
    found = {}
    for mod in pkgutil.walk_packages(hitab.domains.__path__, "hitab.domains."):
        module = importlib.import_module(mod.name)
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if issubclass(obj, World) and obj is not World and not inspect.isabstract(obj):
                found[obj.name] = obj
    assert found == {name: spec.world for name, spec in all_domains().items()}


def test_unknown_world_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="unknown world 'mars'"):
        get_world("mars")


class _Nondeterministic(Testbed):
    """Breaks determinism: its noise does not come from the seeded generator."""

    def advance(self) -> None:
        super().advance()
        self.pos = (self.pos + np.random.default_rng().normal(0, 0.1, self.pos.shape)) % 20


def test_check_world_catches_nondeterminism() -> None:
    with pytest.raises(WorldCheckError, match="same seed"):
        check_world(lambda n, s: _Nondeterministic(n, s))


class _BadScene(Testbed):
    """Draws one agent too few."""

    def scene(self) -> dict[str, object]:
        out = super().scene()
        out["agents"] = {k: v[1:] for k, v in out["agents"].items()}  # type: ignore[attr-defined]
        return out


def test_check_world_catches_a_scene_the_page_cannot_draw() -> None:
    with pytest.raises(WorldCheckError, match="one value per agent"):
        check_world(lambda n, s: _BadScene(n, s))


def test_testbed_features_kinds() -> None:
    w = Testbed(4, 0)
    assert w.feature("zone").tolist() == [float(v) for v in w.feature("zone").astype(int)]
    d = w.feature("direction-to(beacon)")
    assert ((d >= 0) & (d < 2 * np.pi)).all()
    with pytest.raises(ValueError, match="no target 'moon'"):
        w.feature("near(moon)")


needs_numba = pytest.mark.skipif(
    "numba" not in available_backends(), reason="compiled forms cannot run here"
)


@needs_numba
def test_foraging_compiled_rules_follow_their_rules() -> None:
    features = [*Foraging.VOCABULARY.features.values(), *controller_spec().features]
    check_scripts([*AGENT_SCRIPTS, *controller_scripts(3)], features)


@needs_numba
def test_check_scripts_catches_a_compiled_rule_that_differs() -> None:
    goto = AGENT_SCRIPTS[1]
    wrong = dataclasses.replace(goto, compiled=forage_compiled)  # reads the wrong columns
    with pytest.raises(WorldCheckError, match="the compiled rule differs from the rule"):
        check_scripts([wrong], Foraging.VOCABULARY.features.values())


class _BadKernel(Testbed):
    """The testbed whose compiled ``energy`` reads the heading instead."""

    VOCABULARY: ClassVar[Vocabulary]


_BadKernel.VOCABULARY = Vocabulary.build(
    [
        dataclasses.replace(f, compiled=CompiledFeature(testbed_kernels.heading))
        if f.name == "energy"
        else f
        for f in Testbed.VOCABULARY.features.values()
    ],
    Testbed.VOCABULARY.behaviors.values(),
    Testbed.VOCABULARY.targets.values(),
)


@needs_numba
def test_check_world_catches_a_compiled_form_that_differs() -> None:
    with pytest.raises(WorldCheckError, match="compiled feature energy differs"):
        check_world(lambda n, s: _BadKernel(n, s))


@needs_numba
def test_foraging_compiled_physics_is_numpys() -> None:
    """Foraging steps its physics compiled where Numba runs: the same arrays as numpy's."""
    from hitab.domains.foraging import kernels

    a, b = Foraging(40, 5, size=(70.0, 70.0)), Foraging(40, 5, size=(70.0, 70.0))
    for w in (a, b):  # crowd the boxes so that pulling and edges happen
        w.pos[:] = w.box_pos[np.arange(40) % len(w.box_need)] + 1.0
    behaviors = Foraging.VOCABULARY.behaviors
    rng = np.random.default_rng(3)
    for t in range(400):
        pick = rng.integers(0, 5, size=40)
        for w in (a, b):
            for k, name in enumerate(["forward", "rotate-left", "grab-box", "release-box"]):
                idx = np.flatnonzero(pick == k) if k != 0 else np.flatnonzero(pick >= 3)
                if idx.size:
                    behaviors[name].step(w, idx, ())
        a._move()
        near = kernels.advance(b.compiled_state(), *b._scratch)
        gap = np.hypot(*(b.box_pos - b.deposit).T) - b.box_r
        # The kernel's "a box may be delivered" never misses one the exact test delivers.
        assert near or not (gap <= DELIVERY_RANGE).any(), t
        for w in (a, b):
            w._deliver()
            w.t += 1
        for attr in ("pos", "heading", "attached", "box_pos", "moving"):
            np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr), err_msg=f"{t}")
    assert a.collected or (a.attached >= 0).any()


@needs_numba
def test_foraging_compiled_delivery_test_brackets_the_exact_one() -> None:
    """Boxes placed at, just inside and just outside the delivery range: the kernel's margin
    test is True whenever the exact test delivers, and False far from the deposit."""
    from hitab.domains.foraging import kernels

    w = Foraging(4, 0, size=(200.0, 200.0))
    for offset, expected in ((-0.5, True), (0.0, True), (1e-9, True), (5.0, False)):
        w.box_pos[:] = w.deposit + np.array([60.0, 60.0])  # all far away
        w.box_pos[0] = w.deposit + np.array([w.box_r[0] + DELIVERY_RANGE + offset, 0.0])
        w.moving[:] = False
        w.attached[:] = -1
        assert kernels.advance(w.compiled_state(), *w._scratch) is expected, offset
