"""Keepaway 3 v 2 (dissertation chapter 6): the world, its takers, the keepers' vocabulary,
the keepaway framework's baselines and their measurement (``docs/keepaway.md``)."""

from hitab.domains.keepaway import vocabulary as _vocabulary  # noqa: F401  (sets VOCABULARY)
from hitab.domains.keepaway.physics import ServerParams
from hitab.domains.keepaway.world import Episodes, Keepaway
from hitab.domains.spec import DomainSpec

DOMAIN = DomainSpec(
    Keepaway,
    "three keepers keep the ball from two takers in the soccer server's keepaway (chapter 6)",
)

__all__ = ["DOMAIN", "Episodes", "Keepaway", "ServerParams"]
