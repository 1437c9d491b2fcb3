"""Keepaway as a PettingZoo ``ParallelEnv``: the benchmark the reinforcement-learning community
knows, over the same world HiTAB's keepers play in.

Agents are the three keepers of one field (``keeper_0`` to ``keeper_2``); an episode is the
referee's (it ends when the takers take the ball or it leaves the region). Every step is one
server cycle. Observations are the framework's 13 state variables from each keeper's viewpoint
(:func:`hitab.domains.keepaway.support.state_variables`); actions are the framework's
macro-actions, ``0`` hold the ball, ``k`` pass to the k-th nearest teammate. As in the
framework, an action counts only for a keeper with the ball within kickable distance (and not
while he follows a pass through); the others follow the framework's fixed rule: the keeper
fastest to the ball intercepts it, the rest get open (``info["decides"]`` says whose action
counts). The reward is the cycle's 0.1 s of possession, so an episode's return is its length.

Requires the ``gym`` extra (``pip install hitab[gym]``).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv  # type: ignore[import-untyped]  # ships no type hints

from hitab.domains.keepaway.physics import ServerParams
from hitab.domains.keepaway.support import state_variables
from hitab.domains.keepaway.world import CLOSEST_KEEPER, KEEPERS, SECOND_KEEPER, Keepaway

HOLD, PASS_NEAR, PASS_FAR = 0, 1, 2
"""The macro-actions."""
MAX_DISTANCE = 100.0
"""Observations' distance bound (players rarely leave the 20 x 20 m region by much)."""
_HIGH = np.array([MAX_DISTANCE] * 11 + [180.0] * 2, dtype=np.float32)


class KeepawayParallelEnv(ParallelEnv):  # type: ignore[misc]  # ParallelEnv is untyped here
    """3 v 2 keepaway, one field (see the module docstring).

    Args:
        taker_speed: the takers' speed factor.
        max_cycles: an episode is truncated after this many cycles.
        params: the soccer server's parameters.
    """

    metadata: ClassVar[dict[str, Any]] = {"name": "hitab_keepaway_v0", "render_modes": []}

    def __init__(
        self,
        *,
        taker_speed: float = 1.0,
        max_cycles: int = 6000,
        params: ServerParams | None = None,
    ) -> None:
        self.possible_agents = [f"keeper_{i}" for i in range(KEEPERS)]
        self.agents: list[str] = []
        self.taker_speed = taker_speed
        self.max_cycles = max_cycles
        self.params = params
        self._observation = spaces.Box(0.0, _HIGH, dtype=np.float32)
        self._action = spaces.Discrete(KEEPERS)
        self._seeds = np.random.SeedSequence()
        self.world = self._new_world(None)
        self._passing = np.zeros(KEEPERS, dtype=np.intp)

    def observation_space(self, agent: str) -> spaces.Box:
        """Every keeper's observation space (the same object each call, as PettingZoo asks)."""
        return self._observation

    def action_space(self, agent: str) -> spaces.Discrete:
        """Every keeper's action space: hold, pass to the nearer or the farther teammate."""
        return self._action

    def _new_world(self, seed: int | None) -> Keepaway:
        if seed is not None:
            self._seeds = np.random.SeedSequence(seed)
        (child,) = self._seeds.spawn(1)
        return Keepaway(
            KEEPERS,
            int(child.generate_state(1)[0]),
            taker_speed=self.taker_speed,
            params=self.params,
        )

    def _observe(self) -> dict[str, np.ndarray]:
        obs = state_variables(self.world, np.arange(KEEPERS)).astype(np.float32)
        obs = np.clip(obs, 0.0, _HIGH)
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def _infos(self) -> dict[str, dict[str, Any]]:
        decides = self._deciders()
        return {a: {"decides": bool(decides[i])} for i, a in enumerate(self.possible_agents)}

    def _deciders(self) -> np.ndarray:
        kickable = self.world.derived().kickable[0, :KEEPERS]
        return np.asarray(kickable & (self._passing == 0))

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        self.world = self._new_world(seed)
        self.agents = list(self.possible_agents)
        self._passing[:] = 0
        return self._observe(), self._infos()

    def step(
        self, actions: dict[str, int]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        w = self.world
        w.begin_step()
        d = w.derived()
        kickable = d.kickable[0, :KEEPERS]
        chosen = np.array([int(actions.get(a, HOLD)) for a in self.possible_agents])
        macro = np.where(self._passing > 0, self._passing, chosen)  # passes follow through
        behaviors = w.vocabulary().behaviors
        for code, name, args in (
            (HOLD, "hold-ball", ()),
            (PASS_NEAR, "pass-ball", (CLOSEST_KEEPER,)),
            (PASS_FAR, "pass-ball", (SECOND_KEEPER,)),
        ):
            who = np.flatnonzero(kickable & (macro == code))
            if who.size:
                behaviors[name].step(w, who, args)
        fastest = np.arange(KEEPERS) == d.fastest[0, :KEEPERS]  # each keeper's own belief
        for name, mask in (("intercept", fastest), ("get-open", ~fastest)):
            who = np.flatnonzero(~kickable & mask)
            if who.size:
                behaviors[name].step(w, who, ())
        self._passing = np.where(kickable & (macro != HOLD), macro, 0)
        w.advance()
        ended = bool(w.restarted.any())
        if ended:
            self._passing[:] = 0
        truncated = not ended and int(w.cycles[0]) >= self.max_cycles
        names = self.possible_agents
        obs, infos = self._observe(), self._infos()
        rewards = {a: w.params.cycle_seconds for a in names}
        terminations = {a: ended for a in names}
        truncations = {a: truncated for a in names}
        if ended or truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos
