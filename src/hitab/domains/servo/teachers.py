"""Scripted demonstrators of the ball-servoing world (:mod:`hitab.domains.servo.world`).

Each teacher says what a demonstrator watching the camera features would choose
(:meth:`~hitab.training.teacher.Teacher.choose`) and which decisions of the learned automaton it
lets pass in testing mode (:meth:`ServoTeacher.acceptable`): a human does not correct a robot
that stops turning a few pixels early, so each threshold comes with some slack.

The teachers read only what the trainee reads (the camera features and its state), so that what
they demonstrate can be learned from the features the automaton selects. They are kept apart from
the world module because they build on :mod:`hitab.training`; the curriculum that uses them is
:mod:`hitab.domains.servo.training`.
"""

from __future__ import annotations

from collections.abc import Mapping

from hitab.domains.servo.world import FORWARD_STATES, IMAGE_WIDTH
from hitab.training.teacher import Teacher, View

CENTRE = IMAGE_WIDTH / 2
TURN_UNTIL = 45.0
"""px from the centre: a turning robot stops turning once the ball is this close to the centre."""
SLACK = 25.0
"""px: how far a learned threshold may be from the teacher's own before it corrects."""
STOP_SIZE = 26000.0
"""Ball size (px) at which the demonstrator stops the robot: about 11 cm from the ball."""
STOP_SLACK = 0.15
"""Relative tolerance on :data:`STOP_SIZE` when judging a learned stop (about 10.3 to 12 cm)."""
NOT_YET = (0.6, 0.85)
"""Ball sizes, as fractions of :data:`STOP_SIZE`, at which a demonstrator approaching the ball
says "keep doing this" once (about 12 to 14 cm): without it the only examples of approaching
would be from far away, and the learned stopping size would be far too small."""


def _seen(f: Mapping[str, float]) -> bool:
    return f["ball-visible"] >= 0.5


def _side(x: float) -> str:
    return "forwardL" if x < CENTRE else "forwardR"


class ServoTeacher(Teacher):
    """A teacher that accepts every decision in :meth:`acceptable`."""

    def acceptable(self, view: View) -> set[str]:
        """The states the teacher lets the trainee go to now (always including its choice)."""
        return {self.choose(view)}

    def accepts(self, view: View, state: str) -> bool:
        return state in self.acceptable(view)


class StatefulTeacher(ServoTeacher):
    """Demonstrates the Figure 4.5 automaton the way its text describes.

    Walk forward while the ball is seen, in forwardL or forwardR by the half of the image it is
    in; when it disappears, turn toward the side it left by (left from forwardL, right from
    forwardR); a turning robot keeps turning until the ball is back near the centre. From the
    start: turn toward a ball far off-centre, and left if none is seen.
    """

    def choose(self, view: View) -> str:
        f, s = view.features, view.state
        seen, x = _seen(f), f["ball-x"]
        lo, hi = CENTRE - TURN_UNTIL, CENTRE + TURN_UNTIL
        if s in FORWARD_STATES:
            if not seen:
                return "left" if s == "forwardL" else "right"
            return _side(x)
        if s == "left":
            return _side(x) if seen and x >= lo else "left"
        if s == "right":
            return _side(x) if seen and x <= hi else "right"
        if not seen or x < lo:
            return "left"
        return "right" if x > hi else _side(x)

    def acceptable(self, view: View) -> set[str]:
        want = self.choose(view)
        f, s = view.features, view.state
        if not _seen(f) or s not in ("start", "left", "right", *FORWARD_STATES):
            return {want}
        x = f["ball-x"]
        forward = {_side(x)} if abs(x - CENTRE) > SLACK else set(FORWARD_STATES)
        if s in FORWARD_STATES:
            return forward | {want}
        lo, hi = CENTRE - TURN_UNTIL, CENTRE + TURN_UNTIL
        out = {want}
        if s in ("start", "left") and x < lo + SLACK:
            out.add("left")
        if s in ("start", "right") and x > hi - SLACK:
            out.add("right")
        forward_from = {"left": x >= lo - SLACK, "right": x <= hi + SLACK}
        if forward_from.get(s, lo - SLACK <= x <= hi + SLACK):
            out |= forward
        return out


class StatelessTeacher(ServoTeacher):
    """Demonstrates the stateless servo: walk forward when the ball is seen, else turn left.

    A policy of the features alone cannot know on which side the ball left the image, so the
    demonstrator of the stateless automaton always turns the same way.
    """

    def choose(self, view: View) -> str:
        return "forward" if _seen(view.features) else "left"


def _stop_sets(view: View) -> tuple[bool, bool]:
    """``(near, past)``: the ball is large enough that stopping is acceptable / required."""
    f = view.features
    if not _seen(f):
        return False, False
    size = f["ball-size"]
    return size >= STOP_SIZE * (1 - STOP_SLACK), size >= STOP_SIZE * (1 + STOP_SLACK)


class _NotYet:
    """Says "keep doing this" once per episode while the ball is nearly large enough to stop
    (the teachers that stop hold one; :meth:`reset` starts an episode)."""

    def __init__(self) -> None:
        self.said = False

    def reset(self) -> None:
        self.said = False

    def __call__(self, view: View) -> bool:
        f = view.features
        lo, hi = NOT_YET
        if self.said or view.state == "stop" or not _seen(f):
            return False
        if lo * STOP_SIZE <= f["ball-size"] < hi * STOP_SIZE:
            self.said = True
            return True
        return False


class MonolithicTeacher(StatefulTeacher):
    """Demonstrates approach-then-stop in one automaton: :class:`StatefulTeacher`, and stop (and
    stay stopped) once the ball is large."""

    def __init__(self) -> None:
        self.not_yet = _NotYet()

    def reset(self) -> None:
        self.not_yet.reset()

    def keep_doing(self, view: View) -> bool:
        return view.state in FORWARD_STATES and self.not_yet(view)

    def choose(self, view: View) -> str:
        f = view.features
        if view.state == "stop" or (_seen(f) and f["ball-size"] >= STOP_SIZE):
            return "stop"
        return super().choose(view)

    def acceptable(self, view: View) -> set[str]:
        if view.state == "stop":
            return {"stop"}
        near, past = _stop_sets(view)
        out = {self.choose(view)}
        if near:
            out.add("stop")
        if not past:
            out |= super().acceptable(view)
        return out


class StopTeacher(ServoTeacher):
    """Demonstrates the upper automaton of the hierarchical version: approach, then stop."""

    def __init__(self) -> None:
        self.not_yet = _NotYet()

    def reset(self) -> None:
        self.not_yet.reset()

    def keep_doing(self, view: View) -> bool:
        return view.state == "approach" and self.not_yet(view)

    def choose(self, view: View) -> str:
        f = view.features
        if view.state == "stop" or (_seen(f) and f["ball-size"] >= STOP_SIZE):
            return "stop"
        return "approach"

    def acceptable(self, view: View) -> set[str]:
        if view.state == "stop":
            return {"stop"}
        near, past = _stop_sets(view)
        out = {self.choose(view)}
        if near:
            out.add("stop")
        if not past:
            out.add("approach")
        return out
