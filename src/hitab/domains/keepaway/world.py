"""Keepaway 3 v 2 (dissertation chapter 6): the RoboCup soccer server's keepaway mode, in 2-D,
vectorised over many independent fields.

Each field is a 20 x 20 m region (centred on the origin) with three keepers, two takers and a
ball. The keepers are the world's agents: agent ``i`` is keeper ``i % 3`` of field ``i // 3``;
``ceil(n_agents / 3)`` fields are simulated, and keepers past ``n_agents`` in the last field
stand still (the "do-nothing teammates" of the first round of behavior bootstrapping, and what
lets any number of agents be asked for). The takers are the world's own, hand-coded
(:mod:`hitab.domains.keepaway.takers`).

One cycle (:meth:`Keepaway.advance`) is one step of the soccer server (100 ms): the takers
decide, every player's body command (dash, turn or kick: one per cycle, as the server allows)
takes effect, the ball and players move with the server's noise, overlapping players (and, as
an option, the ball and a player) are pushed apart (:mod:`hitab.domains.keepaway.physics`),
and each field's keepaway referee (``KeepawayRef::analyse`` in rcssserver ``src/referee.cpp``)
ends the episode when the ball leaves the region or the takers have had it for 4 cycles, and
resets the field.

Every player acts on what he sees (:meth:`Keepaway.derived`, :mod:`hitab.domains.keepaway.
senses`): the server's quantised view of the ball and the other players, read by the keepaway
framework's world model; his own state exactly. Behaviors only write commands (and yells) into
their own agents' rows; the physics happens in :meth:`advance`, so every feature of a step
reads the world as it stood when the step began.

Episodes: every ended episode is recorded (:meth:`Keepaway.episodes`: its field, length in
seconds, completed passes, how it ended). :attr:`Keepaway.restarted` marks the agents whose
field was reset in the last step, and :meth:`Keepaway.episode_restarts` hands them to the
runtime, which restarts their automata after every step, so that each episode starts from
``start``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from hitab.domains.keepaway import physics
from hitab.domains.keepaway.episodes import Episodes
from hitab.domains.keepaway.physics import DASH, KICK, TURN, ServerParams, norm
from hitab.domains.keepaway.senses import Derived, View, derive, view
from hitab.domains.keepaway.skills import PASS_END_SPEED, Body
from hitab.domains.keepaway.takers import taker_commands
from hitab.errors import HitabError
from hitab.model.features import FloatArray, IntArray
from hitab.model.world import Drawing, World

KEEPERS, TAKERS, PLAYERS = 3, 2, 5
"""Players per field: slots 0-2 are the keepers, 3-4 the takers."""
BALL_START = (-6.0, -6.0)
"""``KeepawayRef::resetField``: the ball starts 4 m in from the corner (-10, -10)."""
START_OFFSET = 3.0
"""``resetField``: each player's coordinates are moved inward from its corner by U(0, 3)."""
FIELD_GAP = 25.0
"""How far apart :meth:`Keepaway.scene` draws the fields."""
BALL, CENTRE = "ball", "centre"
CLOSEST_KEEPER, SECOND_KEEPER = "closest-keeper", "second-keeper"
CLOSEST_TAKER, SECOND_TAKER = "closest-taker", "second-taker"
TARGETS = (BALL, CLOSEST_KEEPER, SECOND_KEEPER, CLOSEST_TAKER, SECOND_TAKER, CENTRE)
"""The targets behaviors and features can be bound to (see :meth:`Keepaway.resolve`)."""
_NOISE_COLUMNS = 5 + 10 + 2 + 10 + 15  # turns, kicks, ball, players, collision pairs
ZERO_END_SPEED = 0.0
"""Decomposition A's pass: ``getKickSpeedToTravel``'s branch for an end speed of zero, a kick
speed proportional to the distance (dissertation lines 1396 and 1407)."""
BoolArray = NDArray[np.bool_]


class Keepaway(World):
    """Keepaway fields (see the module docstring).

    Args:
        n_agents: the number of keepers the automata run (3 per field).
        seed: seed of the world's generator (placements and all noise).
        taker_speed: the takers' speed factor (1 for the framework's takers, 0.25 for the
            dissertation's first experiment).
        params: the soccer server's parameters, the noise of actions and of sensors included
            (:meth:`ServerParams.quiet` removes all of it, :meth:`ServerParams.exact_senses`
            the sensors').
        pass_end_speed: the speed decomposition A's ``pass`` leaves the ball with at its
            receiver, m per cycle, in [0, 3]. The default, 0, is the framework's
            ``getKickSpeedToTravel`` for an end speed of zero: the kick speed is the distance x
            (1 - ball_decay), proportional to the distance with friction accounted for, as the
            dissertation describes A's pass (lines 1396 and 1407), and the ball comes to rest at
            the receiver. The framework's own passes end at 1.2 (:data:`PASS_END_SPEED`): an
            ablation of the experiment (:mod:`hitab.experiments.keepaway`).
        pass_and_yell_end_speed: the same for ``pass-and-yell`` (decomposition B's PassAndYell,
            the framework's pass: 1.2 by default; 0, the ball stopping at the receiver as line
            1442 words it, is an ablation).
        ball_collisions: whether the ball collides with players as the server's does
            (:func:`physics.collide`). Off by default: the dissertation's agents "cannot collide
            with the ball" (line 1387).
        held_ball_at_rest: the framework's world model's rule that a ball an opponent has
            within kickable distance is at rest (:func:`senses.view`); False (the ball's true
            path predicted even then) is an ablation of the experiment.

    Attributes:
        pos: array of shape (F, 5, 2), players' positions (keepers 0-2, takers 3-4).
        vel: array of shape (F, 5, 2), their velocities.
        body: array of shape (F, 5), their body angles (radians in [-pi, pi)).
        ball_pos: array of shape (F, 2).
        ball_vel: array of shape (F, 2).
        cmd: array of shape (F, 5): this cycle's command kind per player (physics.NONE, ...).
        cmd_a: array of shape (F, 5): a dash's power, a turn's moment or a kick's power.
        cmd_b: array of shape (F, 5): a kick's direction relative to the body, degrees.
        yell_to: array of shape (F, 3): the keeper slot each keeper yells to this cycle, -1 none.
        yelled_at: array of shape (F, 3): keepers that a passer yelled at (see
            :meth:`advance` for when it clears).
        take_time: array of shape (F,), the referee's counter of cycles with a taker on the ball.
        cycles: array of shape (F,), cycles of the current episode so far.
        passes: array of shape (F,), passes completed in the current episode.
        last_kicker: array of shape (F,), the slot of the player who last kicked the ball (or
            last received a keeper's pass), -1 after a reset.
        restarted: array of shape (n_agents,), agents whose field was reset by the last step.
    """

    name: ClassVar[str] = "keepaway"
    n_uniforms: ClassVar[int] = 1  # the random-draw feature (the Random baseline's die)
    drawing: ClassVar[Drawing] = Drawing(agent_size=0.6, draggable="ball")

    def __init__(
        self,
        n_agents: int,
        seed: int | None = 0,
        *,
        taker_speed: float = 1.0,
        params: ServerParams | None = None,
        pass_end_speed: float = ZERO_END_SPEED,
        pass_and_yell_end_speed: float = PASS_END_SPEED,
        ball_collisions: bool = False,
        held_ball_at_rest: bool = True,
    ) -> None:
        super().__init__(n_agents, seed)
        if not (isinstance(taker_speed, (int, float)) and 0 < taker_speed <= 1):
            raise HitabError(f"taker_speed must be in (0, 1], got {taker_speed!r}")
        for name, value in (
            ("pass_end_speed", pass_end_speed),
            ("pass_and_yell_end_speed", pass_and_yell_end_speed),
        ):
            if not (isinstance(value, (int, float)) and 0 <= value <= 3):
                raise HitabError(f"{name} must be in [0, 3], got {value!r}")
        for name, flag in (
            ("ball_collisions", ball_collisions),
            ("held_ball_at_rest", held_ball_at_rest),
        ):
            if not isinstance(flag, bool):
                raise HitabError(f"{name} must be a bool, got {flag!r}")
        self.held_ball_at_rest = held_ball_at_rest
        self.pass_end_speed = float(pass_end_speed)
        self.pass_and_yell_end_speed = float(pass_and_yell_end_speed)
        self.ball_collisions = ball_collisions
        self.params = params if params is not None else ServerParams()
        self.taker_speed = float(taker_speed)
        f = self.n_fields = math.ceil(self.n_agents / KEEPERS)
        self.pos: FloatArray = np.zeros((f, PLAYERS, 2))
        self.vel: FloatArray = np.zeros((f, PLAYERS, 2))
        self.body: FloatArray = self.rng.uniform(-math.pi, math.pi, (f, PLAYERS))
        self.ball_pos: FloatArray = np.zeros((f, 2))
        self.ball_vel: FloatArray = np.zeros((f, 2))
        self.cmd: IntArray = np.zeros((f, PLAYERS), dtype=np.intp)
        self.cmd_a: FloatArray = np.zeros((f, PLAYERS))
        self.cmd_b: FloatArray = np.zeros((f, PLAYERS))
        self.yell_to: IntArray = np.full((f, KEEPERS), -1, dtype=np.intp)
        self.yelled_at: BoolArray = np.zeros((f, KEEPERS), dtype=bool)
        self.take_time: IntArray = np.zeros(f, dtype=np.intp)
        self.cycles: IntArray = np.zeros(f, dtype=np.intp)
        self.passes: IntArray = np.zeros(f, dtype=np.intp)
        self.last_kicker: IntArray = np.full(f, -1, dtype=np.intp)
        self.restarted: BoolArray = np.zeros(self.n_agents, dtype=bool)
        self._pending: BoolArray = np.zeros(self.n_agents, dtype=bool)  # episode_restarts'
        rate = np.full(PLAYERS, self.params.dash_power_rate)
        rate[KEEPERS:] *= self.taker_speed
        self._rate = np.tile(rate, f)  # per flat player row
        self._mirror = np.tile(np.array([0.0] * KEEPERS + [math.pi] * TAKERS), f)
        self._rate_by_slot = rate
        self._mirror_by_slot = self._mirror[:PLAYERS].copy()
        self._sizes = np.array([self.params.player_size] * PLAYERS + [self.params.ball_size])
        self._log: list[tuple[IntArray, IntArray, IntArray, BoolArray, int, bool]] = []
        self._episodes: Episodes | None = None  # episodes() of the first entries of the log
        self._episodes_logged = 0
        self._derived: tuple[int, Derived] | None = None
        self._version = 0  # bumped whenever the physical state changes
        # Each observer's prediction of the ball's velocity for this cycle (his world model's
        # estimate of the last cycle, decayed), NaN where there is none (senses.view).
        self._prior: FloatArray = np.full((f, PLAYERS, 2), np.nan)
        self._reset(np.ones(f, dtype=bool))

    # -- reading the state ------------------------------------------------------------------

    def field_and_slot(self, idx: IntArray) -> tuple[IntArray, IntArray]:
        """The field and keeper slot of agents ``idx``: two arrays of shape (len(idx),)."""
        idx = np.asarray(idx, dtype=np.intp)
        return idx // KEEPERS, idx % KEEPERS

    def bodies(self, rows: IntArray) -> Body:
        """The skills' view of players by flat row ``5 field + slot``: shape (len(rows),).

        Each player's own state is exact; the ball is where he sees it, with the velocity his
        world model has (:mod:`hitab.domains.keepaway.senses`).
        """
        v = self.derived().view
        return Body(
            pos=self.pos.reshape(-1, 2)[rows],
            vel=self.vel.reshape(-1, 2)[rows],
            body=self.body.reshape(-1)[rows],
            rate=self._rate[rows],
            ball=v.ball.reshape(-1, 2)[rows],
            ball_vel=v.ball_vel.reshape(-1, 2)[rows],
            mirror=self._mirror[rows],
        )

    def seen(self, idx: IntArray) -> FloatArray:
        """Where agents ``idx`` see the five players of their field (themselves exactly):
        array of shape (len(idx), 5, 2)."""
        f, s = self.field_and_slot(idx)
        out: FloatArray = self.derived().view.pos[f, s]
        return out

    def keepers(self, idx: IntArray) -> Body:
        """The skills' view of agents ``idx`` (keepers)."""
        f, s = self.field_and_slot(idx)
        return self.bodies(f * PLAYERS + s)

    def view(self) -> View:
        """What every player sees this cycle (:func:`hitab.domains.keepaway.senses.view`)."""
        return self.derived().view

    def derived(self) -> Derived:
        """This cycle's derived quantities, from what every player sees (computed once per
        state; see :class:`~hitab.domains.keepaway.senses.Derived`)."""
        if self._derived is not None and self._derived[0] == self._version:
            return self._derived[1]
        p = self.params
        v = view(
            self.pos,
            self.vel,
            self.body,
            self.ball_pos,
            self.ball_vel,
            self._prior,
            p,
            self.held_ball_at_rest,
        )
        d = derive(v, self._rate_by_slot, self._mirror_by_slot, p)
        self._derived = (self._version, d)
        return d

    def teammates(self, idx: IntArray) -> IntArray:
        """The agent indices of each agent's two teammates, nearest first: shape (len(idx), 2).

        A teammate past ``n_agents`` (a do-nothing keeper of the last field) shows as -1. Part
        of the world's interface for features over teammates (e.g. what their top-level
        behaviors are, read from a runtime's ``stacks()``).
        """
        f, s = self.field_and_slot(idx)
        out = f[:, None] * KEEPERS + self.derived().mates[f, s]
        return np.where(out < self.n_agents, out, -1)

    def episode_restarts(self) -> IntArray:
        """The agents whose field the last :meth:`advance` reset, once (then forgotten): the
        runtime restarts their automata (:meth:`hitab.model.world.World.episode_restarts`)."""
        out: IntArray = np.flatnonzero(self._pending)
        self._pending[:] = False
        return out

    def episodes(self) -> Episodes:
        """Every episode completed so far, in the order they ended (kept between calls:
        only the episodes ended since the last call are added)."""
        if self._episodes is not None and self._episodes_logged == len(self._log):
            return self._episodes
        done = self._episodes_logged if self._episodes is not None else 0
        new = [
            Episodes(
                e[0],
                np.asarray(e[1] * self.params.cycle_seconds, dtype=np.float64),
                e[2],
                e[3],
                np.full(len(e[0]), e[4], dtype=np.intp),
                np.full(len(e[0]), e[5], dtype=bool),
            )
            for e in self._log[done:]
        ]
        parts = ([self._episodes] if self._episodes is not None else []) + new
        self._episodes = Episodes.concatenate(parts, [0] * len(parts))
        self._episodes_logged = len(self._log)
        return self._episodes

    def cut_episodes(self, fields: IntArray) -> None:
        """End the current episodes of ``fields`` now, logged as cut (a measurement's length
        cap: :func:`hitab.domains.keepaway.evaluation.run_episodes`), and reset those fields
        as the referee would; their keepers are handed to the runtime
        (:meth:`episode_restarts`) and marked in :attr:`restarted`."""
        ended = np.unique(np.asarray(fields, dtype=np.intp))
        if not ended.size:
            return
        self._log.append(
            (
                ended,
                self.cycles[ended].copy(),
                self.passes[ended].copy(),
                np.zeros(ended.size, dtype=bool),
                self.t,
                True,
            )
        )
        mask = np.zeros(self.n_fields, dtype=bool)
        mask[ended] = True
        self._reset(mask)
        agents = (ended[:, None] * KEEPERS + np.arange(KEEPERS)[None, :]).ravel()
        agents = agents[agents < self.n_agents]
        self.restarted[agents] = True
        self._pending[agents] = True

    # -- the cycle ---------------------------------------------------------------------------

    def advance(self) -> None:
        """One server cycle: takers decide; commands act; movement; collisions; referee.

        Yells: a keeper's successful kick with a yell raises ``yelled_at`` for its receiver
        (after lowering every yell of the field); any other successful kick lowers the field's
        yells; a keeper with the ball within kickable distance, and a reset, lower his.
        """
        p = self.params
        takers = taker_commands(self)
        for q, cmd in enumerate((self.cmd, self.cmd_a, self.cmd_b)):
            cmd[:, KEEPERS:] = (takers.kind, takers.a, takers.b)[q].reshape(self.n_fields, 2)
        # Each world model predicts the ball's velocity for the next cycle from this one's.
        prior = self.derived().view.ball_vel * p.ball_decay
        u = self.rng.random((self.n_fields, _NOISE_COLUMNS))
        kicked = self._act(u)
        prior[kicked] = np.nan  # a kick: no prediction to average with
        flat_pos, flat_vel = self.pos.reshape(-1, 2), self.vel.reshape(-1, 2)
        accel = np.zeros_like(flat_pos)
        dash = (self.cmd == DASH).ravel()
        if dash.any():
            rows = np.flatnonzero(dash)
            accel[rows] = physics.dash_accel(
                self.body.ravel()[rows], self.cmd_a.ravel()[rows], self._rate[rows], p
            )
        new_pos, new_vel = physics.move(
            flat_pos,
            flat_vel,
            accel,
            decay=p.player_decay,
            rand=p.player_rand,
            speed_max=p.player_speed_max,
            accel_max=p.player_accel_max,
            u_r=u[:, 17:22].ravel(),
            u_th=u[:, 22:27].ravel(),
        )
        new_pos, new_vel = new_pos.reshape(self.pos.shape), new_vel.reshape(self.vel.shape)
        if self.ball_collisions:
            objects, speeds, _ = physics.collide(
                np.concatenate([new_pos, self.ball_pos[:, None]], axis=1),
                np.concatenate([new_vel, self.ball_vel[:, None]], axis=1),
                self._sizes,
                u[:, 27:42],
            )
            self.pos, self.ball_pos = objects[:, :PLAYERS], objects[:, PLAYERS]
            self.vel, self.ball_vel = speeds[:, :PLAYERS], speeds[:, PLAYERS]
        else:
            self.pos, self.vel, _ = physics.collide(
                new_pos, new_vel, self._sizes[:PLAYERS], u[:, 27:37]
            )
        self._prior = prior
        self._referee()
        self.cmd[:] = physics.NONE
        self.cmd_a[:] = 0.0
        self.cmd_b[:] = 0.0
        self.yell_to[:] = -1
        self.t += 1
        self._version += 1

    def _act(self, u: FloatArray) -> BoolArray:
        """Turns and kicks take effect (turns change bodies, kicks push the ball), then the
        ball moves. Returns which fields had a successful kick (shape (F,))."""
        p = self.params
        kicked = np.zeros(self.n_fields, dtype=bool)
        turning = self.cmd == TURN
        if turning.any():
            fi, si = np.nonzero(turning)
            self.body[fi, si] = physics.turn(
                self.body[fi, si], norm(self.vel[fi, si]), self.cmd_a[fi, si], u[fi, si], p
            )
        accel = np.zeros_like(self.ball_pos)
        kicking = self.cmd == KICK
        if kicking.any():
            fi, si = np.nonzero(kicking)
            push, ok = physics.kick_accel(
                self.pos[fi, si],
                self.body[fi, si],
                self.ball_pos[fi],
                self.ball_vel[fi],
                self.cmd_a[fi, si],
                self.cmd_b[fi, si],
                u[fi, 5 + si],
                u[fi, 10 + si],
                p,
            )
            np.add.at(accel, fi, push)
            fi, si = fi[ok], si[ok]
            kicked[fi] = True
            self.last_kicker[fi] = si
            self.yelled_at[fi] = False
            keeper = si < KEEPERS
            to = self.yell_to[fi[keeper], si[keeper]]
            yells = to >= 0
            self.yelled_at[fi[keeper][yells], to[yells]] = True
        self.ball_pos, self.ball_vel = physics.move(
            self.ball_pos,
            self.ball_vel,
            accel,
            decay=p.ball_decay,
            rand=p.ball_rand,
            speed_max=p.ball_speed_max,
            accel_max=p.ball_accel_max,
            u_r=u[:, 15],
            u_th=u[:, 16],
        )
        return kicked

    def _referee(self) -> None:
        """``KeepawayRef::analyse`` per field, after the cycle's movement, and pass counting."""
        p = self.params
        self.cycles += 1
        near = norm(self.pos - self.ball_pos[:, None, :]) < p.kickable_area
        half = np.array([p.region_length, p.region_width]) / 2.0
        out: BoolArray = np.asarray((np.abs(self.ball_pos) >= half).any(axis=1))
        taken = self.take_time >= p.turnover_time  # the counter of earlier cycles, as the server
        end = out | taken
        taker_near = near[:, KEEPERS:].any(axis=1)
        keeper_near = near[:, :KEEPERS].any(axis=1)
        self.take_time = np.where(
            end, self.take_time, np.where(taker_near, self.take_time + 1, self.take_time)
        )
        self.take_time = np.where(~end & ~taker_near & keeper_near, 0, self.take_time)
        dist = np.where(
            near[:, :KEEPERS], norm(self.pos[:, :KEEPERS] - self.ball_pos[:, None]), np.inf
        )
        receiver = np.argmin(dist, axis=1)
        last = self.last_kicker
        received = keeper_near & ~end & (last >= 0) & (last < KEEPERS) & (receiver != last)
        self.passes += received
        self.last_kicker = np.where(received, receiver, last)
        self.yelled_at &= ~near[:, :KEEPERS]
        self.restarted[:] = False
        if end.any():
            ended = np.flatnonzero(end)
            self._log.append(
                (
                    ended,
                    self.cycles[ended].copy(),
                    self.passes[ended].copy(),
                    ~out[ended],
                    self.t + 1,
                    False,
                )
            )
            self._reset(end)
            agents = (ended[:, None] * KEEPERS + np.arange(KEEPERS)[None, :]).ravel()
            self.restarted[agents[agents < self.n_agents]] = True
            self._pending |= self.restarted

    def _reset(self, fields: BoolArray) -> None:
        """``KeepawayRef::resetField`` for the fields in the mask: keepers in three corners
        (inward by U(0, 3) per coordinate, the corners' assignment rotated at random), both
        takers in the fourth, the ball at (-6, -6), everything at rest (bodies keep their
        directions, as ``Player::place`` leaves them)."""
        idx = np.flatnonzero(fields)
        if idx.size == 0:
            return
        p = self.params
        half = np.array([p.region_length, p.region_width]) / 2.0
        first = self.rng.integers(0, KEEPERS, idx.size)
        offset = self.rng.uniform(0.0, START_OFFSET, (idx.size, PLAYERS, 2))
        corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0]])
        which = (first[:, None] + np.arange(KEEPERS)[None, :]) % KEEPERS
        sign = corners[which]  # (m, 3, 2)
        self.pos[idx, :KEEPERS] = sign * (half - offset[:, :KEEPERS])
        taker_sign = np.array([-1.0, 1.0])
        self.pos[idx, KEEPERS:] = taker_sign * (half - offset[:, KEEPERS:])
        self.vel[idx] = 0.0
        self.ball_pos[idx] = BALL_START
        self.ball_vel[idx] = 0.0
        self.take_time[idx] = 0
        self.cycles[idx] = 0
        self.passes[idx] = 0
        self.last_kicker[idx] = -1
        self.yelled_at[idx] = False
        self._prior[idx] = np.nan
        self._version += 1

    # -- the World interface -----------------------------------------------------------------

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        """Where ``target`` is for agents ``idx``, as each sees it: array of shape (len(idx), 2).

        Targets: ``ball``; ``closest-keeper`` and ``second-keeper`` (the agent's teammates by
        distance, the framework's K2 and K3); ``closest-taker`` and ``second-taker``;
        ``centre`` (the region's centre, the origin).
        """
        idx = np.asarray(idx, dtype=np.intp)
        f, s = self.field_and_slot(idx)
        if target == CENTRE:
            return np.zeros((len(idx), 2))
        d = self.derived()
        if target == BALL:
            ball: FloatArray = d.view.ball[f, s]
            return ball
        for name, table, k in (
            (CLOSEST_KEEPER, d.mates, 0),
            (SECOND_KEEPER, d.mates, 1),
            (CLOSEST_TAKER, d.takers, 0),
            (SECOND_TAKER, d.takers, 1),
        ):
            if target == name:
                out: FloatArray = d.view.pos[f, s, table[f, s, k]]
                return out
        raise HitabError(f"world 'keepaway' has no target {target!r}, expected one of {TARGETS}")

    def _shift(self, field: int) -> FloatArray:
        """Where :meth:`scene` draws a field's origin."""
        cols = min(self.n_fields, 4)
        return np.array([(field % cols) * FIELD_GAP, -(field // cols) * FIELD_GAP])

    def place(self, kind: str, index: int, x: float, y: float) -> None:
        """Move a keeper (``kind="agent"``) or a field's ball (``kind="ball"``) to ``(x, y)`` in
        :meth:`scene` coordinates, at rest."""
        if kind == "agent":
            if not 0 <= index < self.n_agents:
                raise HitabError(f"agent index must be in [0, {self.n_agents}), got {index}")
            f, s = divmod(index, KEEPERS)
            self.pos[f, s] = np.array([x, y]) - self._shift(f)
            self.vel[f, s] = 0.0
        elif kind == "ball":
            if not 0 <= index < self.n_fields:
                raise HitabError(
                    f"ball index must be in [0, {self.n_fields}), got {index} (takers cannot "
                    "be moved)"
                )
            self.ball_pos[index] = np.array([x, y]) - self._shift(index)
            self.ball_vel[index] = 0.0
        else:
            raise HitabError(f"world 'keepaway' can move agents and balls, not {kind}s")
        self._version += 1

    def new_episode(self, fields: IntArray | Sequence[int] | None = None) -> None:
        """Start new episodes in ``fields`` (default: all) as the referee's reset does, without
        logging the interrupted ones: the demonstrator restarting the game. Their keepers are
        handed to the runtime (:meth:`episode_restarts`); :attr:`restarted` is cleared (no
        step has reset a field)."""
        mask = np.zeros(self.n_fields, dtype=bool)
        mask[slice(None) if fields is None else np.asarray(fields, dtype=np.intp)] = True
        self._reset(mask)
        agents = (np.flatnonzero(mask)[:, None] * KEEPERS + np.arange(KEEPERS)[None, :]).ravel()
        self.restarted[:] = False
        self._pending[agents[agents < self.n_agents]] = True

    def set_scene(
        self,
        field: int,
        *,
        players: dict[int, tuple[float, float]] | None = None,
        bodies: dict[int, float] | None = None,
        ball: tuple[float, float] | None = None,
        ball_vel: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """Set up a situation in one field, in field coordinates (a demonstrator's hands).

        Args:
            field: the field.
            players: new positions by player slot (0-2 keepers, 3-4 takers), at rest.
            bodies: new body angles by slot, radians.
            ball: the ball's new position (with velocity ``ball_vel``); None leaves it.
            ball_vel: the ball's velocity when ``ball`` is given, metres per cycle.

        Raises:
            HitabError: no such field or slot.
        """
        if not 0 <= field < self.n_fields:
            raise HitabError(f"field must be in [0, {self.n_fields}), got {field}")
        for slot in [*(players or {}), *(bodies or {})]:
            if not 0 <= slot < PLAYERS:
                raise HitabError(f"player slot must be in [0, {PLAYERS}), got {slot}")
        for slot, xy in (players or {}).items():
            self.pos[field, slot] = xy
            self.vel[field, slot] = 0.0
        for slot, angle in (bodies or {}).items():
            self.body[field, slot] = physics.wrap(np.asarray(angle, dtype=np.float64))
        if ball is not None:
            self.ball_pos[field] = ball
            self.ball_vel[field] = ball_vel
        self._prior[field] = np.nan  # the players' world models start afresh
        self._version += 1

    def snapshot(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "players": {
                "x": self.pos[..., 0].tolist(),
                "y": self.pos[..., 1].tolist(),
                "body": self.body.tolist(),
            },
            "ball": {"x": self.ball_pos[:, 0].tolist(), "y": self.ball_pos[:, 1].tolist()},
            "take_time": self.take_time.tolist(),
            "cycles": self.cycles.tolist(),
            "passes": self.passes.tolist(),
            "yelled_at": self.yelled_at.tolist(),
            "episodes": len(self.episodes()),
        }

    def scene(self) -> dict[str, Any]:
        """Fields side by side (25 m apart, up to four a row): keepers as agents, the takers and
        the balls as objects."""
        cols = min(self.n_fields, 4)
        shift = np.stack([self._shift(f) for f in range(self.n_fields)])  # (F, 2)
        keepers = (self.pos[:, :KEEPERS] + shift[:, None]).reshape(-1, 2)[: self.n_agents]
        rows = math.ceil(self.n_fields / cols)
        objects = [
            {"x": float(x), "y": float(y), "r": self.params.ball_size * 3, "label": "ball"}
            for x, y in (self.ball_pos + shift).tolist()
        ]
        objects += [
            {
                "x": float(x),
                "y": float(y),
                "r": self.params.player_size,
                "label": "T",
                "color": "#c0392b",
            }
            for x, y in (self.pos[:, KEEPERS:] + shift[:, None]).reshape(-1, 2).tolist()
        ]
        held = self.episodes()
        return {
            "t": self.t,
            # The region plus a metre, so that players on its lines are drawn whole.
            "bounds": [
                -11.0,
                -11.0 - FIELD_GAP * (rows - 1),
                11.0 + FIELD_GAP * (cols - 1),
                11.0,
            ],
            "agents": {
                "x": keepers[:, 0].tolist(),
                "y": keepers[:, 1].tolist(),
                "heading": self.body[:, :KEEPERS].reshape(-1)[: self.n_agents].tolist(),
            },
            "objects": objects,
            "targets": {},
            "caption": (
                f"field 0: {self.cycles[0] * self.params.cycle_seconds:.1f} s, "
                f"{int(self.passes[0])} passes; {len(held)} episodes done"
            ),
        }
