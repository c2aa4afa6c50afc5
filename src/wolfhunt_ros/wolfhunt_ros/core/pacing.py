"""Who waits for whom, and for how long: the pacing of a hunt, without ROS.

The nodes talk over standard topics: every robot's and every prey's pose (in lockstep
stamped with the sim time of its step), each hunter's ``cmd_vel``, the hunters' decisions,
the coordinator's roles and, in lockstep, the world's step barrier (the step, whether it
is a decision, the robots that must answer it). The logic of who answers what lives here,
with an injected clock (any ``() -> seconds``, e.g. ``time.monotonic``), so that it is
tested in milliseconds; the nodes only wire it to their topics.

* :class:`StepInbox`, a hunter's or the coordinator's side of lockstep: the stamped poses
  and step barriers gathered per step, and the newest step that is complete.
* :class:`OwnRoles`, a hunter's roles of each iteration, from the packs' assignments (one
  per pack with several prey).
* :class:`LockstepRoles`, a hunter's side of a decision step: it waits for the
  coordinator's roles of the iteration, at most ``roles_timeout``.
* :class:`DecisionClock`, a hunter's decisions in real time: one on each new iteration of
  roles, and on its own clock when no roles come.

The world's side, its pacers, is :mod:`~wolfhunt_ros.core.pacers`'.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .packs import PackRoles
from .types import Array, Point
from .wsa import RoleState

Clock = Callable[[], float]
"""Seconds on a monotonic clock."""


@dataclass(frozen=True)
class StepInput:
    """Everything a step's decision needs: the barrier and every stamped pose of the step."""

    step: int
    iteration: int
    decision: bool
    active: tuple[str, ...]
    positions: Array
    """Every robot's position, rows in robot order."""
    targets: tuple[Point, ...]
    """Every prey's position, in prey order."""
    hunted: tuple[bool, ...]
    """Per prey, whether the world still hunts it (the barrier's)."""
    orientations: Array
    """Every robot's yaw quaternion ``(z, w)``, rows in robot order."""


@dataclass
class _Gathered:
    # iteration, decision, active, hunted
    barrier: tuple[int, bool, tuple[str, ...], tuple[bool, ...]] | None = None
    poses: dict[str, tuple[Point, Point]] = field(default_factory=dict)  # point, (z, w)


class StepInbox:
    """A lockstep participant's inbox: the poses and step barriers of each step.

    Poses and barriers arrive on different topics in any order; a step is complete once
    its barrier and a pose of every robot (``robots``) and every prey (``prey``) stamped
    with it are in. :meth:`take` returns the newest complete step not taken before and
    forgets the older ones, so a re-sent step is never taken twice. With
    ``decisions_only`` (the coordinator), only decision steps are gathered.
    """

    #: Steps gathered at most at once; the oldest are dropped beyond (a world re-sending,
    #: a participant that fell behind).
    MAX_PENDING = 64

    def __init__(self, robots: Sequence[str], prey: Sequence[str],
                 steps_per_iteration: int, decisions_only: bool = False) -> None:
        self.robots = tuple(robots)
        self.prey = tuple(prey)
        self._needed = len(self.robots) + len(self.prey)
        self._per_iteration = steps_per_iteration
        self._decisions_only = decisions_only
        self._pending: dict[int, _Gathered] = {}
        self.taken = -1
        """The last step taken (``-1``: none yet)."""

    def _slot(self, step: int) -> _Gathered | None:
        if step <= self.taken or (self._decisions_only and step % self._per_iteration):
            return None
        if step not in self._pending and len(self._pending) >= self.MAX_PENDING:
            del self._pending[min(self._pending)]
        return self._pending.setdefault(step, _Gathered())

    def on_pose(self, who: str, step: int, point: Point,
                orientation: Point = (0.0, 1.0)) -> None:
        """A pose of robot or prey ``who`` stamped with ``step``, and its yaw ``(z, w)``."""
        slot = self._slot(step)
        if slot is not None:
            slot.poses[who] = (point, orientation)

    def on_step(self, step: int, iteration: int, decision: bool, active: Iterable[str],
                hunted: Iterable[bool]) -> None:
        """The world's barrier of ``step``."""
        slot = self._slot(step)
        if slot is not None:
            slot.barrier = (iteration, decision, tuple(active), tuple(hunted))

    def take(self) -> StepInput | None:
        """The newest complete step not taken yet (``None`` if there is none)."""
        complete = [s for s, g in self._pending.items()
                    if g.barrier is not None and len(g.poses) == self._needed]
        if not complete:
            return None
        step = max(complete)
        gathered = self._pending[step]
        self._pending = {s: g for s, g in self._pending.items() if s > step}
        self.taken = step
        assert gathered.barrier is not None
        iteration, decision, active, hunted = gathered.barrier
        robots = [gathered.poses[r] for r in self.robots]
        positions = np.array([point for point, _ in robots],
                             dtype=np.float64).reshape(len(robots), 2)
        orientations = np.array([orientation for _, orientation in robots],
                                dtype=np.float64).reshape(len(robots), 2)
        return StepInput(step, iteration, decision, active, positions,
                         tuple(gathered.poses[p][0] for p in self.prey), hunted, orientations)


class OwnRoles:
    """A hunter's roles of each iteration, gathered from the packs' assignments.

    The coordinator sends one assignment per pack and iteration, each saying how many
    packs the iteration has. A robot's roles of an iteration are its pack's (the
    assignment that names it); a robot in no pack (left out, e.g. marked inactive) has its
    roles once all the iteration's assignments are in: no role, with the prey of its last
    pack (it holds its position). An assignment of another iteration than the one being
    gathered starts that iteration (they arrive in order; a restarted real-time
    coordinator counts its iterations from 0 again).
    """

    def __init__(self, robot: str) -> None:
        self.robot = robot
        self.current: PackRoles | None = None
        """The robot's roles of the last iteration gathered completely."""
        self._iteration: int | None = None
        self._packs: set[int] = set()  # the prey of the iteration's assignments heard
        self._done = False

    def on_pack(self, pack: PackRoles) -> PackRoles | None:
        """Take one pack's assignment; return the robot's roles if they are complete now."""
        if pack.iteration != self._iteration:
            self._iteration, self._packs, self._done = pack.iteration, set(), False
        if self._done:
            return None
        self._packs.add(pack.prey)
        if self.robot in pack.roles.roles:
            self.current = pack
        elif len(self._packs) >= pack.packs:
            prey = self.current.prey if self.current is not None else 0
            self.current = PackRoles(pack.iteration, prey, pack.packs, RoleState("", {}))
        else:
            return None
        self._done = True
        return self.current


class LockstepRoles:
    """A hunter's wait for the coordinator's roles at a decision step.

    A decision step is decided under the roles of its iteration (the hunter's own, from
    :class:`OwnRoles`); if they have not come within ``roles_timeout`` seconds of the step
    being complete, under the last roles the hunter has (or none: it holds its position).
    Every assignment of the newest iteration is kept, up to :data:`MAX_CANDIDATES`, so
    that :meth:`choose` can take the first that the hunter's own view confirms (another
    node's forgery does not replace the coordinator's).
    """

    MAX_CANDIDATES = 8

    def __init__(self, roles_timeout: float, clock: Clock) -> None:
        self.roles_timeout = roles_timeout
        self.roles: PackRoles | None = None
        """The roles last chosen."""
        self.iteration = -1
        """The newest iteration of which an assignment came."""
        self.candidates: list[PackRoles] = []
        self._clock = clock
        self._waiting: tuple[StepInput, float] | None = None

    def on_roles(self, roles: PackRoles) -> None:
        """The hunter's roles of an iteration (those of an older one are ignored)."""
        if roles.iteration > self.iteration:
            self.candidates, self.iteration = [roles], roles.iteration
        elif roles.iteration == self.iteration \
                and len(self.candidates) < self.MAX_CANDIDATES:
            self.candidates.append(roles)

    def choose(self, refuse: Callable[[PackRoles], str | None]) -> list[str]:
        """Make :attr:`roles` the first candidate that ``refuse`` has no problem with.

        The candidates are used up; without one, :attr:`roles` stays the last chosen.
        Return the problems of those refused.
        """
        problems = []
        for candidate in self.candidates:
            problem = refuse(candidate)
            if problem is None:
                self.roles = candidate
                break
            problems.append(problem)
        self.candidates = []
        return problems

    def ready(self, step: StepInput | None) -> tuple[StepInput, bool] | None:
        """The step to decide now, if any, and whether its roles came too late.

        ``step`` is a newly complete step (or ``None``); a step still waiting for its
        roles is kept until they come or the timeout passes. Steps that are not decisions
        never wait.
        """
        now = self._clock()
        if step is not None:
            if not step.decision:
                return (step, False)
            self._waiting = (step, now)
        if self._waiting is None:
            return None
        waiting, since = self._waiting
        if self.iteration >= waiting.iteration:
            self._waiting = None
            return (waiting, False)
        if now - since > self.roles_timeout:
            self._waiting = None
            return (waiting, True)
        return None


class DecisionClock:
    """When a hunter decides in real time: on new roles, or on its own clock.

    A decision is due as soon as a roles message newer than those of the last decision
    arrives (``roles_seen`` counts the roles messages received); without one,
    ``1.5 x decision_period`` after a decision on new roles (the next ones are late) and
    ``decision_period`` after a decision on its own clock, so that a hunter without a
    coordinator still decides once per period. The decisions are numbered 0, 1, ...: the
    hunter's own iterations (a restarted coordinator counts its own from 0 again).
    """

    LATE_FACTOR = 1.5

    def __init__(self, decision_period: float, clock: Clock) -> None:
        self.decision_period = decision_period
        self.iteration = -1
        self._clock = clock
        self._roles_seen = 0
        self._due_at: float | None = None  # None: decide as soon as possible

    def due(self, roles_seen: int) -> bool:
        """Whether a decision is due now."""
        return roles_seen > self._roles_seen or self._due_at is None \
            or self._clock() >= self._due_at

    def decide(self, roles_seen: int) -> int:
        """Record a decision made now, ``roles_seen`` roles messages in; return its iteration."""
        on_roles = roles_seen > self._roles_seen
        self._roles_seen = roles_seen
        self.iteration += 1
        wait = self.decision_period * (self.LATE_FACTOR if on_roles else 1.0)
        self._due_at = self._clock() + wait
        return self.iteration


def fresh(heard_at: Mapping[str, float], now: float, max_age: float) -> list[str]:
    """The names heard of within ``max_age`` seconds of ``now``, in the mapping's order."""
    return [name for name, at in heard_at.items() if now - at <= max_age]
