"""Controller statistics over the *agents* under a controller, at any level of a hierarchy.

:mod:`hitab.teams.hierarchy` aggregates over a controller's immediate subordinates. The
dissertation (section 7.1) allows a controller to gather information from deeper down, and the
box-foraging controllers of levels 2 and up need it: "is everyone under me done?" must look at
the agents, whose commanded behaviors raise the flags, not at the level-1 controllers. These
helpers aggregate over :attr:`~hitab.teams.hierarchy.ControllerLayer.leaves`, the world agents
under each controller, so one definition serves every level.

Flags are read from the agents' runtime (the bottom of the hierarchy): an agent's flag is raised
when its current commanded behavior is an automaton that has raised it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.model.compiled import CompiledFeature
from hitab.model.features import BOOLEAN, FeatureSpec, FloatArray, IntArray
from hitab.model.world import World
from hitab.runtime.base import Runtime
from hitab.teams import kernels
from hitab.teams.hierarchy import ControllerLayer, controller_layer

AgentMask = Callable[[World], NDArray[np.bool_]]
"""``fn(world) -> array of shape (n_agents,)``: a boolean property of every agent of the world."""


def agent_runtime(layer: ControllerLayer) -> Runtime:
    """The runtime of the world agents at the bottom of ``layer``'s hierarchy."""
    if layer.agents_runtime is None:  # set by Hierarchy.start with the other attachments
        raise HitabError(f"controller level {layer.level} is not attached to a hierarchy")
    return layer.agents_runtime


def _leaf_flag(name: str, flag: str, every: bool, doc: str) -> FeatureSpec:
    """Controller feature: some (``every``: every) agent under me raised ``flag``."""

    def fn(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        layer = controller_layer(world)
        rows = layer.leaf_values(agent_runtime(layer).child_flag(flag), idx)
        return np.asarray(rows.all(axis=1) if every else rows.any(axis=1), dtype=np.float64)

    def row(world: World, args: tuple[str, ...]) -> list[int]:
        return [controller_layer(world).flag_row(flag)]

    compiled = CompiledFeature(kernels.all_leaf_flag if every else kernels.any_leaf_flag, row)
    return FeatureSpec(name, BOOLEAN, fn, (), doc, compiled)


def any_leaf_flag(name: str, flag: str, doc: str = "") -> FeatureSpec:
    """Controller feature: some agent under me runs a behavior that has raised ``flag``."""
    return _leaf_flag(name, flag, False, doc or f"an agent under me raised {flag}")


def all_leaf_flag(name: str, flag: str, doc: str = "") -> FeatureSpec:
    """Controller feature: every agent under me runs a behavior that has raised ``flag``."""
    return _leaf_flag(name, flag, True, doc or f"every agent under me raised {flag}")


def any_leaf(
    name: str, mask: AgentMask, doc: str, compiled: CompiledFeature | None = None
) -> FeatureSpec:
    """Controller feature: ``mask`` holds for some agent under me.

    ``compiled`` is the whole statistic's compiled form, if the domain writes one (the mask is
    the domain's own, so only the domain can).
    """

    def fn(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        layer = controller_layer(world)
        values = layer.per_pass(("mask", mask), lambda: mask(layer.base))
        return np.asarray(layer.leaf_values(values, idx).any(axis=1), dtype=np.float64)

    return FeatureSpec(name, BOOLEAN, fn, (), doc, compiled)


def agents_per_subordinate(layer: ControllerLayer) -> int:
    """How many world agents each immediate subordinate of ``layer``'s controllers commands."""
    return int(layer.leaves.shape[1] // layer.subordinates.shape[1])


__all__ = [
    "agent_runtime",
    "agents_per_subordinate",
    "all_leaf_flag",
    "any_leaf",
    "any_leaf_flag",
    "controller_layer",
]
