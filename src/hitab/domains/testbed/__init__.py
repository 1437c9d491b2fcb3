"""The testbed domain: a small torus world that exercises every part of the model."""

from hitab.domains.testbed.world import Testbed

__all__ = ["Testbed"]
