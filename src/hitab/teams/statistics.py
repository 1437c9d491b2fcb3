"""Controller statistics: features of a controller that aggregate over the members under it.

Over the controller's immediate subordinates (design section 6: any, all, count and mean of a
subordinate's flag or feature): :func:`any_flag`, :func:`all_flag` and :func:`count_flag` read
the flags the subordinates' commanded behaviors raised (the level below's runtime);
:func:`any_feature`, :func:`count_feature` and :func:`mean_feature` a feature of the level
below. The counts have compiled forms (:mod:`hitab.teams.kernels`).

Over the *agents* under a controller, at any level of a hierarchy: the dissertation (section
7.1) allows a controller to gather information from deeper down, and the box-foraging
controllers of levels 2 and up need it: "is everyone under me done?" must look at the agents,
whose commanded behaviors raise the flags, not at the level-1 controllers. :func:`any_leaf_flag`,
:func:`all_leaf_flag`, :func:`count_leaf_flag` and :func:`any_leaf` aggregate over
:attr:`~hitab.teams.hierarchy.ControllerLayer.leaves`, the world agents under each controller,
so one definition serves every level. Their flags are read from the agents' runtime (the bottom
of the hierarchy): an agent's flag is raised when its current commanded behavior is an
automaton that has raised it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.model.compiled import CompiledFeature
from hitab.model.features import BOOLEAN, Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime.base import Runtime
from hitab.teams import kernels
from hitab.teams.hierarchy import ControllerLayer, controller_layer

AgentMask = Callable[[World], NDArray[np.bool_]]
"""``fn(world) -> array of shape (n_agents,)``: a boolean property of every agent of the world."""


def any_flag(name: str, flag: str, doc: str = "") -> FeatureSpec:
    """Controller feature: some subordinate's commanded behavior has raised ``flag``."""

    def fn(layer: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        ly = controller_layer(layer)
        raised = ly.below_runtime.child_flag(flag) if ly.below_runtime is not None else None
        if raised is None:
            return np.zeros(len(idx))
        return np.asarray(ly.subordinate_values(raised, idx).any(axis=1), dtype=np.float64)

    return FeatureSpec(name, BOOLEAN, fn, (), doc or f"a subordinate raised {flag}")


def all_flag(name: str, flag: str, doc: str = "") -> FeatureSpec:
    """Controller feature: every subordinate's commanded behavior has raised ``flag``."""

    def fn(layer: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        ly = controller_layer(layer)
        if ly.below_runtime is None:
            return np.zeros(len(idx))
        raised = ly.below_runtime.child_flag(flag)
        return np.asarray(ly.subordinate_values(raised, idx).all(axis=1), dtype=np.float64)

    return FeatureSpec(name, BOOLEAN, fn, (), doc or f"every subordinate raised {flag}")


def any_feature(name: str, feature: str, doc: str = "") -> FeatureSpec:
    """Controller feature: a boolean feature of the level below is true for some subordinate."""
    ref = Ref.parse(feature)

    def fn(layer: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        ly = controller_layer(layer)
        values = ly.below_feature(ref)
        return np.asarray((ly.subordinate_values(values, idx) > 0.5).any(axis=1), dtype=np.float64)

    return FeatureSpec(name, BOOLEAN, fn, (), doc or f"some subordinate has {feature}")


def mean_feature(name: str, feature: str, domain: Domain, doc: str = "") -> FeatureSpec:
    """Controller feature: the mean over subordinates of a feature of the level below."""
    ref = Ref.parse(feature)

    def fn(layer: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        ly = controller_layer(layer)
        return np.asarray(ly.subordinate_values(ly.below_feature(ref), idx).mean(axis=1))

    return FeatureSpec(name, domain, fn, (), doc or f"mean of {feature} over subordinates")


def _count_domain(high: float) -> Domain:
    """A count's domain: ``[0, high]``, ``high`` the most subordinates a controller has (only
    K-NN and the SVM read the bound, to scale; a larger count is no error)."""
    return Domain.continuous(0.0, float(high))


def count_flag(name: str, flag: str, high: float, doc: str = "") -> FeatureSpec:
    """Controller feature: how many subordinates' commanded behaviors have raised ``flag``.

    Args:
        name: the feature's name.
        flag: the flag (``done``, ``failed`` or a custom one).
        high: the upper bound of its domain, for scaling (see :func:`_count_domain`).
        doc: one line for humans.
    """

    def fn(layer: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        ly = controller_layer(layer)
        if ly.below_runtime is None:
            return np.zeros(len(idx))
        raised = ly.subordinate_values(ly.below_runtime.child_flag(flag), idx)
        return np.asarray(np.count_nonzero(raised, axis=1), dtype=np.float64)

    def row(layer: World, args: tuple[str, ...]) -> list[int]:
        return [controller_layer(layer).sub_flag_row(flag)]

    compiled = CompiledFeature(kernels.count_flag, row)
    doc = doc or f"how many subordinates raised {flag}"
    return FeatureSpec(name, _count_domain(high), fn, (), doc, compiled)


def count_feature(name: str, feature: str, high: float, doc: str = "") -> FeatureSpec:
    """Controller feature: how many subordinates have a boolean feature of the level below
    true (above one half, as :func:`any_feature` reads it).

    Args:
        name: the feature's name.
        feature: the feature of the level below, e.g. ``near(home)``.
        high: the upper bound of its domain, for scaling (see :func:`_count_domain`).
        doc: one line for humans.
    """
    ref = Ref.parse(feature)

    def fn(layer: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        ly = controller_layer(layer)
        values = ly.subordinate_values(ly.below_feature(ref), idx)
        return np.asarray(np.count_nonzero(values > 0.5, axis=1), dtype=np.float64)

    def row(layer: World, args: tuple[str, ...]) -> list[int]:
        return [controller_layer(layer).value_row(ref)]

    compiled = CompiledFeature(kernels.count_feature, row)
    doc = doc or f"how many subordinates have {feature}"
    return FeatureSpec(name, _count_domain(high), fn, (), doc, compiled)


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


def count_leaf_flag(name: str, flag: str, high: float, doc: str = "") -> FeatureSpec:
    """Controller feature: how many agents under me run a behavior that has raised ``flag``.

    ``high``: the upper bound of its domain, for scaling (see :func:`_count_domain`).
    """

    def fn(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
        layer = controller_layer(world)
        rows = layer.leaf_values(agent_runtime(layer).child_flag(flag), idx)
        return np.asarray(np.count_nonzero(rows, axis=1), dtype=np.float64)

    def row(world: World, args: tuple[str, ...]) -> list[int]:
        return [controller_layer(world).flag_row(flag)]

    compiled = CompiledFeature(kernels.count_leaf_flag, row)
    doc = doc or f"how many agents under me raised {flag}"
    return FeatureSpec(name, _count_domain(high), fn, (), doc, compiled)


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
    "all_flag",
    "all_leaf_flag",
    "any_feature",
    "any_flag",
    "any_leaf",
    "any_leaf_flag",
    "controller_layer",
    "count_feature",
    "count_flag",
    "count_leaf_flag",
    "mean_feature",
]
