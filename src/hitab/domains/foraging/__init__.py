"""The box-foraging domain (dissertation chapter 7): agents, controllers and their behaviors."""

from hitab.domains.foraging.world import Foraging

__all__ = ["Foraging"]
