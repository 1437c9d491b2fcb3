"""The ball-servoing domain (dissertation section 4.2.1): a humanoid robot walks to a ball."""

from hitab.domains.servo.training import CURRICULUM
from hitab.domains.servo.world import Servo
from hitab.domains.spec import DomainSpec

DOMAIN = DomainSpec(
    Servo,
    "a humanoid robot's camera sees a ball on a pillar; walk to it (section 4.2.1)",
    curriculum=CURRICULUM,
)

__all__ = ["DOMAIN", "Servo"]
