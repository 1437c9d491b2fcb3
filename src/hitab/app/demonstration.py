"""The demonstrator at work: choosing the trainee and its states, correcting it, the examples.

:class:`Demonstration` handles the messages that train or test the session's trainee
(``select_agent``, ``select_state``, ``take_over``, ``keep_doing``, ``undo``,
``delete_example``, ``set_mode``, ``set_features``) and spread what it learned over the team
(``distribute``, ``bootstrap``). Each example goes through the session, which writes it to the
database before the pages are told it exists; what changes is the
:class:`~hitab.app.trainer.Trainer`'s state, and every page is sent the session again.

**Choices** (documented in docs/trainer.md):

- Other agents of the trainee's level are held in ``start`` until *distribute* is pressed; from
  then on they run the session's learned automaton, and every switch to testing updates what
  they run. With *bootstrap* on, the session is bootstrapped (:class:`~hitab.training.Bootstrap`,
  chapter 6): the others idle in ``start`` in round 0, and each *distribute* ends a round (the
  automaton is learned, everyone runs it) and draws the next trainee at random.
- *Take over* (testing mode) is the demonstrator's correction in one key: training mode, the
  state chosen (recorded as any choice is), one step in it, testing mode again (learned anew).
- Paused, a state chosen also steps the world once, so that the choice shows at once.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hitab.app import protocol as p
from hitab.errors import HitabError
from hitab.training.bootstrap import Bootstrap
from hitab.training.session import Mode

if TYPE_CHECKING:  # the trainer holds its parts: they name it only in annotations
    from hitab.app.trainer import Reply, Trainer

__all__ = ["Demonstration"]


class Demonstration:
    """The messages that train, test and correct the trainee, and distribute what it learned.

    Args:
        trainer: the trainer whose session this drives.
    """

    def __init__(self, trainer: Trainer) -> None:
        self.trainer = trainer

    def _on_select_agent(self, msg: p.SelectAgent) -> list[Reply]:
        t = self.trainer
        s = t._require()
        index = msg.index
        if msg.level == 0:
            index = s.member_of(index)  # a click on an agent selects its controller
        elif msg.level != t.level:
            raise HitabError(f"the trainee is at level {t.level}, not {msg.level}")
        if index >= s.world.n_agents:
            raise HitabError(f"index must be below {s.world.n_agents}, got {index}")
        if t.boot is not None:
            t.boot.set_trainee(index)
        else:
            s.set_trainee(index)
        return t.session_reply()

    def _on_select_state(self, msg: p.SelectState) -> list[Reply]:
        t = self.trainer
        s = t._require()
        if s.mode is Mode.TESTING:
            raise HitabError(
                f"testing mode: the learned automaton chooses the state; take over to correct "
                f"it to {msg.state!r}, or switch to training (T)"
            )
        s.select(msg.state)
        if t.paused:
            # Paused, the choice would only show at the next step; take it now so the
            # demonstrator sees the agent act (examples are recorded at the selection).
            t.stream.step()
        return t.session_reply()

    def _on_take_over(self, msg: p.TakeOver) -> list[Reply]:
        t = self.trainer
        s = t._require()
        if s.mode is not Mode.TESTING:
            raise HitabError(
                "take over corrects the learned automaton in testing mode; in training mode "
                "choose the state itself"
            )
        was = s.state
        s.mode = Mode.TRAINING  # the demonstrator takes over from the state the automaton chose
        try:
            ids = s.select(msg.state)
            # One step in the chosen state, so the correction shows whether or not the world
            # runs, and testing goes on from there.
            t.stream.step()
        finally:
            s.mode = Mode.TESTING  # learns again, with the correction
        what = f"{len(ids)} example(s) recorded" if ids else "nothing recorded (same state)"
        info = f"took over: {was} -> {msg.state}, {what}; testing goes on (Ctrl+Z undoes it)"
        return [*t.session_reply(), ("me", {"type": "info", "message": info})]

    def _on_keep_doing(self, msg: p.KeepDoing) -> list[Reply]:
        self.trainer._require().keep_doing()
        return self.trainer.session_reply()

    def _on_undo(self, msg: p.Undo) -> list[Reply]:
        self.trainer._require().undo()
        return self.trainer.session_reply()

    def _on_delete_example(self, msg: p.DeleteExample) -> list[Reply]:
        self.trainer._require().delete(msg.id)
        return self.trainer.session_reply()

    def _on_set_mode(self, msg: p.SetMode) -> list[Reply]:
        self.trainer._require().mode = Mode(msg.mode)
        return self.trainer.session_reply()

    def _on_set_features(self, msg: p.SetFeatures) -> list[Reply]:
        self.trainer._require().set_features(msg.features)
        return self.trainer.session_reply()

    def _on_distribute(self, msg: p.Distribute) -> list[Reply]:
        t = self.trainer
        s = t._require()
        who = "controllers" if t.level else "agents"
        if t.boot is not None:
            trainee = t.boot.distribute()
            info = (
                f"round {t.boot.round}: all {s.world.n_agents} {who} run it; the trainee is "
                f"now {trainee}, drawn at random"
            )
            return [*t.session_reply(), ("me", {"type": "info", "message": info})]
        s.learn()
        t.distributed = True
        return [("me", {"type": "info", "message": f"all {s.world.n_agents} {who} run it"})]

    def start_bootstrap(self) -> None:
        """Bootstrap the current session if the checkbox is on (round 0), else stop."""
        t = self.trainer
        s = t._require()
        t.boot = Bootstrap(s, seed=t.seed) if t.bootstrap else None
        if t.boot is None:
            s.held = None  # the page's own holding (Stream.held) takes over

    def _on_bootstrap(self, msg: p.Bootstrap) -> list[Reply]:
        t = self.trainer
        t.bootstrap = msg.on
        try:
            self.start_bootstrap()
        except HitabError:
            t.bootstrap = False
            raise
        return t.session_reply()
