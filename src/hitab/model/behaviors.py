"""Basic behaviors and targets: the hand-coded vocabulary a world offers to automata.

A basic behavior acts on a set of agents at once. Subclasses implement :meth:`BasicBehavior.step`;
:meth:`~BasicBehavior.start` and :meth:`~BasicBehavior.stop` are optional hooks. The runtime calls,
within one timestep and after every agent has decided its next state:

1. ``stop`` for the agents that left this behavior,
2. ``start`` for the agents that entered it,
3. ``step`` for the agents performing it (for a one-shot behavior: only on the step of entry).

Contract: a behavior only writes the rows of the agents in ``idx`` (its effect on agent ``i``
depends on agent ``i``'s data and on world state that no behavior writes this step). That is what
lets the runtime apply it to groups in any order and still match the per-agent reference
interpreter exactly. Randomness comes from :attr:`World.step_uniforms`, drawn once per step for all
agents, never from ``world.rng`` directly.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from hitab.model.features import IntArray
from hitab.model.refs import check_name

if TYPE_CHECKING:
    from hitab.model.compiled import CompiledBehavior
    from hitab.model.world import World


class BasicBehavior(ABC):
    """A hand-coded, vectorised action.

    Class attributes (or constructor arguments of :class:`FunctionBehavior`):
        name: the behavior's name, e.g. ``"goto"``.
        params: parameter names; each is bound to a target when the behavior is used.
        one_shot: True if the behavior is meant to run exactly once per entry (kick, jump).
        doc: one line for humans.
        compiled: the same behavior compiled (:mod:`hitab.model.compiled`), if the world has
            it; the compiled backend then performs it inside its step.
    """

    name: str = ""
    params: tuple[str, ...] = ()
    one_shot: bool = False
    doc: str = ""
    compiled: CompiledBehavior | None = None

    def start(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:  # noqa: B027
        """Called for the agents in ``idx`` that enter this behavior, before ``step``.

        Optional hook: the default does nothing.
        """

    @abstractmethod
    def step(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        """Perform one timestep of the behavior for the agents in ``idx``.

        Args:
            world: the world to act on.
            idx: array of shape (n,), the agents performing the behavior.
            args: the target names the parameters are bound to, in parameter order.
        """

    def stop(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:  # noqa: B027
        """Called for the agents in ``idx`` that leave this behavior. Optional hook."""

    @property
    def has_hooks(self) -> bool:
        """Whether :meth:`start` or :meth:`stop` may do anything (runtimes skip them if not)."""
        cls = type(self)
        return cls.start is not BasicBehavior.start or cls.stop is not BasicBehavior.stop


StepFn = Callable[["World", IntArray, tuple[str, ...]], None]


class FunctionBehavior(BasicBehavior):
    """A basic behavior made from plain functions (the usual way a world declares one)."""

    def __init__(
        self,
        name: str,
        step: StepFn,
        *,
        params: tuple[str, ...] = (),
        one_shot: bool = False,
        start: StepFn | None = None,
        stop: StepFn | None = None,
        doc: str = "",
        compiled: CompiledBehavior | None = None,
    ) -> None:
        self.name = check_name(name, "behavior name")
        self.params = tuple(check_name(p, f"parameter of {name}") for p in params)
        self.one_shot = one_shot
        self.doc = doc
        self.compiled = compiled
        self._step, self._start, self._stop = step, start, stop

    def start(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        if self._start is not None:
            self._start(world, idx, args)

    def step(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        self._step(world, idx, args)

    def stop(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        if self._stop is not None:
            self._stop(world, idx, args)

    @property
    def has_hooks(self) -> bool:
        return self._start is not None or self._stop is not None

    def __repr__(self) -> str:
        return f"FunctionBehavior({self.name!r}, params={self.params}, one_shot={self.one_shot})"


@dataclass(frozen=True)
class TargetSpec:
    """Something in the world a parameter can be bound to ("home", "nearest-box").

    Args:
        name: the target's name.
        doc: one line for humans.
    """

    name: str
    doc: str = ""
