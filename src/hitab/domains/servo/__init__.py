"""The ball-servoing domain (dissertation section 4.2.1): a humanoid robot walks to a ball."""

from hitab.domains.servo.world import Servo

__all__ = ["Servo"]
