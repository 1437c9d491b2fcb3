"""The box-foraging domain (dissertation chapter 7): agents, controllers and their behaviors."""

from hitab.domains.foraging.fields import trainer_world
from hitab.domains.foraging.teams import trainer_team
from hitab.domains.foraging.training import CURRICULUM
from hitab.domains.foraging.world import Foraging
from hitab.domains.spec import DomainSpec

DOMAIN = DomainSpec(
    Foraging,
    "agents find boxes and pull them home; big boxes need many agents (chapter 7)",
    make=trainer_world,
    team=trainer_team,
    curriculum=CURRICULUM,
)

__all__ = ["DOMAIN", "Foraging"]
