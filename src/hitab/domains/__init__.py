"""Domains: one package per world, each with its vocabulary, teachers, baselines and teams.

:func:`all_domains` lists every registered domain (the built-in testbed, servo and foraging, and
those other packages register through the ``hitab.domains`` entry-point group);
:func:`get_domain` and :func:`get_world` look one up with a clear error for unknown names;
:func:`check_world` is the conformance check every world passes.
"""

from __future__ import annotations

from hitab.domains.checks import WorldCheckError, check_world
from hitab.domains.registry import (
    ENTRY_POINT_GROUP,
    all_domains,
    get_domain,
    get_world,
    register,
    unregister,
)
from hitab.domains.spec import DomainSpec

__all__ = [
    "ENTRY_POINT_GROUP",
    "DomainSpec",
    "WorldCheckError",
    "all_domains",
    "check_world",
    "get_domain",
    "get_world",
    "register",
    "unregister",
]
