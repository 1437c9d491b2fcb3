"""Every registered world passes the conformance check; the registry is complete."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import numpy as np
import pytest

import hitab.domains
from hitab.domains import WORLDS, World, check_world, get_world
from hitab.domains.checks import WorldCheckError
from hitab.domains.testbed.world import Testbed


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_world_conforms(name: str) -> None:
    cls = WORLDS[name]
    check_world(lambda n, seed: cls(n, seed))


def test_registry_is_complete() -> None:
    """Every World subclass defined under hitab.domains is registered under its name."""
    found = {}
    for mod in pkgutil.walk_packages(hitab.domains.__path__, "hitab.domains."):
        module = importlib.import_module(mod.name)
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if issubclass(obj, World) and obj is not World and not inspect.isabstract(obj):
                found[obj.name] = obj
    assert found == WORLDS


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


def test_testbed_features_kinds() -> None:
    w = Testbed(4, 0)
    assert w.feature("zone").tolist() == [float(v) for v in w.feature("zone").astype(int)]
    d = w.feature("direction-to(beacon)")
    assert ((d >= 0) & (d < 2 * np.pi)).all()
    with pytest.raises(ValueError, match="no target 'moon'"):
        w.feature("near(moon)")
