"""Keepaway 3 v 2 (dissertation chapter 6): the world, its takers, the keepers' vocabulary,
the keepaway framework's baselines and their measurement."""

from hitab.domains.keepaway import vocabulary as _vocabulary  # noqa: F401  (sets VOCABULARY)
from hitab.domains.keepaway.physics import ServerParams
from hitab.domains.keepaway.world import Episodes, Keepaway

__all__ = ["Episodes", "Keepaway", "ServerParams"]
