"""Worlds: vectorised simulations, each with its vocabulary, teachers and baselines.

``WORLDS`` maps registry names to world classes; ``get_world("testbed")`` looks one up with a clear
error for unknown names.
"""

from __future__ import annotations

from hitab.domains.checks import check_world
from hitab.domains.foraging import Foraging
from hitab.domains.keepaway import Keepaway
from hitab.domains.servo import Servo
from hitab.domains.testbed import Testbed
from hitab.errors import HitabError
from hitab.model.world import World

WORLDS: dict[str, type[World]] = {
    "foraging": Foraging,
    "keepaway": Keepaway,
    "servo": Servo,
    "testbed": Testbed,
}
"""Registry of worlds by name."""


def get_world(name: str) -> type[World]:
    """The world class registered as ``name``."""
    try:
        return WORLDS[name]
    except KeyError:
        raise HitabError(
            f"unknown world {name!r}, expected one of: {', '.join(sorted(WORLDS))}"
        ) from None


__all__ = ["WORLDS", "World", "check_world", "get_world"]
