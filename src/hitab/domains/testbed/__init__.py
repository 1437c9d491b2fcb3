"""The testbed domain: a small torus world that exercises every part of the model."""

from hitab.domains.spec import DomainSpec
from hitab.domains.testbed.world import Testbed

DOMAIN = DomainSpec(
    Testbed,
    "a 20 x 20 torus with a home and a circling beacon: every kind of feature and behavior",
)

__all__ = ["DOMAIN", "Testbed"]
