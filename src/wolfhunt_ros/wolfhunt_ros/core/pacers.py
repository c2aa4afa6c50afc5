"""The world's pacers: when a step of the hunt is closed, and with which commands.

The world node holds one pacer and asks it the same questions in either mode:

* :class:`LockstepPacer`: the robots that must answer each step (the active ones), their
  answers (a velocity each step; also a decision on a decision step), when to re-send a
  step, the silence timeout, and the rejoin of a hunter that was marked inactive. A step
  closes once every active robot answered.
* :class:`RealtimePacer`: each robot's newest command, fresh or stale, and the late ones;
  a tick of its :class:`TickSchedule` closes each step.

Beside them, :class:`Outages`, the world's record of the nodes missing from the hunt, by
iteration. The clock is injected, as in :mod:`~wolfhunt_ros.core.pacing`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .pacing import Clock
from .packs import Reported
from .types import Array


@dataclass(frozen=True)
class PacerPoll:
    """What the world must do now: who was just marked inactive, whether to re-send."""

    silenced: tuple[str, ...] = ()
    resend: bool = False


class TickSchedule:
    """Real-time ticks every ``period`` seconds, on absolute deadlines.

    Tick ``k`` is due at ``start + k x period`` whatever the ticks before it took, so the
    rate does not drift; a tick later than a whole period starts the schedule again from
    it (counted in :attr:`slips`) instead of rushing through the ticks it missed. The
    intervals between ticks are kept, for :meth:`intervals`.
    """

    def __init__(self, period: float, clock: Clock) -> None:
        self.period = period
        self.slips = 0
        self._clock = clock
        self._due: float | None = None
        self._last: float | None = None
        self._intervals: list[float] = []

    def start(self) -> None:
        """Start the schedule: the first tick is due a period from now."""
        self._due = self._clock() + self.period

    def wait(self) -> float | None:
        """Seconds until the next tick is due (0 if it is), ``None`` before :meth:`start`."""
        return None if self._due is None else max(self._due - self._clock(), 0.0)

    def ticked(self) -> None:
        """Record that the due tick was taken now; schedule the next."""
        assert self._due is not None, "the schedule was not started"
        now = self._clock()
        if self._last is not None:
            self._intervals.append(now - self._last)
        self._last = now
        self._due += self.period
        if now > self._due:  # later than a whole period: start again from here
            self.slips += 1
            self._due = now + self.period

    def intervals(self) -> tuple[float, float, float] | None:
        """Median, 99th percentile and largest interval between ticks (``None``: none)."""
        if not self._intervals:
            return None
        ordered = sorted(self._intervals)
        return (ordered[len(ordered) // 2], ordered[int(0.99 * (len(ordered) - 1))],
                ordered[-1])


class LockstepPacer:
    """The world's side of lockstep: who answers each step, and the answers.

    :meth:`begin` opens a step and names the robots that must answer it (the active ones).
    An expected robot answers with one velocity (its ``cmd_vel``) and, on a decision step,
    its decision for the step's iteration; the step is :meth:`complete` once every
    expected robot still active has answered. :meth:`poll`, called often, marks a robot
    inactive when it has not answered within ``hunter_timeout`` seconds of the step's
    opening (its robot then stops), and says when the step should be re-sent
    (``resend_period`` seconds without completion). An inactive robot's velocities are
    ignored; its hunter rejoins with a decision for a decision step's iteration, and is
    expected again from the next step on.
    """

    #: A real-time pacer's tick schedule; lockstep has none: the answers pace it.
    ticks: TickSchedule | None = None
    #: Whether every robot must answer every step (and so hear its messages from the first).
    answers_every_step = True

    def __init__(self, names: Sequence[str], hunter_timeout: float, resend_period: float,
                 clock: Clock) -> None:
        self.names = tuple(names)
        self.hunter_timeout = hunter_timeout
        self.resend_period = resend_period
        self.active = dict.fromkeys(self.names, True)
        self.step = -1
        self.iteration = -1
        self.decision = False
        self.expected: tuple[str, ...] = ()
        self.velocities: dict[str, tuple[float, float]] = {}
        self.decisions: dict[str, Reported] = {}
        self.rejoined: list[str] = []  # robots active again from the step just opened
        self._clock = clock
        self._rejoining: list[str] = []
        self._silenced_in = dict.fromkeys(self.names, -1)  # the iteration it fell silent in
        self._opened_at = self._sent_at = clock()

    def begin(self, step: int, iteration: int, decision: bool) -> tuple[str, ...]:
        """Open ``step`` (of ``iteration``); return the robots that must answer it."""
        self.rejoined, self._rejoining = self._rejoining, []
        for name in self.rejoined:
            self.active[name] = True
        self.step, self.iteration, self.decision = step, iteration, decision
        self.expected = tuple(n for n in self.names if self.active[n])
        self.velocities, self.decisions = {}, {}
        self._opened_at = self._sent_at = self._clock()
        return self.expected

    def on_velocity(self, name: str, velocity: tuple[float, float]) -> bool:
        """Take ``name``'s velocity as its answer to the open step; tell whether it counts.

        Only the first velocity of an expected, active robot counts: a hunter answers a
        step once, and an inactive robot's commands are ignored until it rejoins.
        """
        if name not in self.expected or not self.active[name] or name in self.velocities:
            return False
        self.velocities[name] = velocity
        return True

    def on_decision(self, name: str, iteration: int, decision: Reported) -> bool:
        """Take ``name``'s decision (and its prey) for ``iteration``; tell whether it counts.

        It counts as an expected robot's answer on a decision step of that iteration. From
        an inactive robot, a decision of this iteration or the one before, or of any
        iteration after the one it was marked inactive in (only a hunter alive since can
        have seen it), is its request to rejoin, whenever it comes: a hunter that is not
        waited for may answer after the world has moved on, by more than an iteration when
        it works through a backlog of steps. It is expected from the next step on.
        """
        if name not in self.active:
            return False
        if not self.active[name]:
            if iteration < self.iteration - 1 and iteration <= self._silenced_in[name]:
                return False  # stale: no sign of life
            if name not in self._rejoining:
                self._rejoining.append(name)
            return True
        if not self.decision or iteration != self.iteration or name not in self.expected \
                or name in self.decisions:
            return False
        self.decisions[name] = decision
        return True

    def answered(self, name: str) -> bool:
        """Whether ``name`` has given every answer the open step needs from it."""
        return name in self.velocities and (not self.decision or name in self.decisions)

    def complete(self) -> bool:
        """Whether every expected robot still active has answered the open step."""
        return all(self.answered(n) for n in self.expected if self.active[n])

    def poll(self) -> PacerPoll:
        """Mark the robots silent for ``hunter_timeout`` inactive; say whether to re-send."""
        now = self._clock()
        silenced = tuple(n for n in self.expected if self.active[n] and not self.answered(n)
                         and now - self._opened_at > self.hunter_timeout)
        for name in silenced:
            self.active[name] = False
            self._silenced_in[name] = self.iteration
        resend = not self.complete() and now - self._sent_at > self.resend_period
        if resend:
            self._sent_at = now
        return PacerPoll(silenced, resend)

    def answered_decisions(self) -> dict[str, Reported]:
        """The decisions of the open step's robots that are still active."""
        return {n: d for n, d in self.decisions.items() if self.active[n]}

    def velocity_rows(self) -> Array:
        """The open step's velocities in robot order; zero for a robot that did not answer."""
        rows = np.zeros((len(self.names), 2))
        for i, name in enumerate(self.names):
            if self.active[name] and name in self.velocities:
                rows[i] = self.velocities[name]
        return rows

    @property
    def barrier(self) -> tuple[str, ...]:
        """The robots the open step's barrier names: those that must answer it."""
        return self.expected

    def start(self) -> None:
        """The hunt starts: nothing to schedule (the answers pace lockstep)."""

    def retime(self, hunter_timeout: float, resend_period: float,
               command_timeout: float) -> None:
        """Take new timeouts (``command_timeout`` is real time's, not used here)."""
        self.hunter_timeout, self.resend_period = hunter_timeout, resend_period

    def present(self, name: str) -> bool:
        """Whether ``name`` takes part in the hunt now: it is active."""
        return self.active[name]

    def robots_presence(self, iteration: int) -> tuple[dict[str, bool], int] | None:
        """At the decision of ``iteration``: which robots take part in it (the active)."""
        return dict(self.active), iteration

    def coordinator_presence(self, roles_heard: Iterable[tuple[int, float]],
                             iteration: int) -> tuple[bool, int] | None:
        """Whether the coordinator took part, and in which iteration (``None``: none yet).

        At a decision of ``iteration`` the coordinator took part in the previous iteration
        if its roles of that iteration came (``roles_heard``: iteration, when): by now they
        have, if they came at all, since the hunters answer on them.
        """
        if iteration == 0:
            return None
        return any(i == iteration - 1 for i, _ in roles_heard), iteration - 1

    def report(self, steps: int) -> str | None:
        """A line on how the run was paced, for the log (lockstep: none)."""
        return None


class RealtimePacer:
    """The world's side of real time: each robot's newest command, taken at each tick.

    Its interface is :class:`LockstepPacer`'s, so that the world node holds one pacer and
    no mode branches. A tick of :attr:`ticks` (the control period, on absolute deadlines)
    closes each step: :meth:`velocity_rows` is every robot's newest ``cmd_vel``, zero once
    older than ``command_timeout`` seconds, and counts the robots from which no command
    came since the step opened (late or missing). A robot took part in an iteration if a
    command of it came during the iteration (:meth:`robots_presence`); a decision is the
    robot's newest, whenever it came. Nothing is answered or re-sent: :meth:`complete` is
    never true and :meth:`poll` asks for nothing.
    """

    answers_every_step = False

    def __init__(self, names: Sequence[str], control_period: float, decision_period: float,
                 command_timeout: float, clock: Clock) -> None:
        self.names = tuple(names)
        self.decision_period = decision_period
        self.command_timeout = command_timeout
        self.ticks: TickSchedule | None = TickSchedule(control_period, clock)
        self.commands: dict[str, tuple[float, float, float]] = {}  # velocity, received at
        self.decisions: dict[str, Reported] = {}
        self.rejoined: list[str] = []
        self.late = 0  # commands missing at a tick
        self.expected_commands = 0  # robots x ticks
        self._clock = clock
        self._opened_at = clock()
        self._commanded: set[str] = set()  # robots that sent a command this iteration

    @property
    def barrier(self) -> None:
        """Real time has no barrier: the step message names no robot."""
        return None

    def start(self) -> None:
        """The hunt starts: the first tick is due a control period from now."""
        assert self.ticks is not None
        self.ticks.start()

    def retime(self, hunter_timeout: float, resend_period: float,
               command_timeout: float) -> None:
        """Take new timeouts (only ``command_timeout`` is real time's)."""
        self.command_timeout = command_timeout

    def begin(self, step: int, iteration: int, decision: bool) -> tuple[str, ...]:
        """Open a step: commands count as in time from now until the next tick."""
        self._opened_at = self._clock()
        return self.names

    def on_velocity(self, name: str, velocity: tuple[float, float]) -> bool:
        """Keep ``name``'s newest command; never completes a step (a tick does)."""
        if name in self.names:
            self.commands[name] = (*velocity, self._clock())
            self._commanded.add(name)
        return False

    def on_decision(self, name: str, iteration: int, decision: Reported) -> bool:
        """Keep ``name``'s newest decision (and its prey); never completes a step."""
        if name in self.names:
            self.decisions[name] = decision
        return False

    def complete(self) -> bool:
        """Never: the tick closes a real-time step."""
        return False

    def poll(self) -> PacerPoll:
        """Nothing to do between ticks."""
        return PacerPoll()

    def answered_decisions(self) -> dict[str, Reported]:
        """Every robot's newest decision."""
        return self.decisions

    def _fresh(self, name: str, now: float) -> bool:
        return name in self.commands and now - self.commands[name][2] <= self.command_timeout

    def present(self, name: str) -> bool:
        """Whether ``name`` takes part in the hunt now: its command is fresh."""
        return self._fresh(name, self._clock())

    def robots_presence(self, iteration: int) -> tuple[dict[str, bool], int] | None:
        """At the decision of ``iteration``: which robots took part in the one before it.

        A robot took part in an iteration if any command of it came during it: a hunter's
        first command comes once it has its first roles, after the first decision, so the
        robots are judged on the iteration that just ended, not at its start (``None`` at
        the first decision: no iteration has ended).
        """
        if iteration == 0:
            self._commanded = set()
            return None
        took_part = {name: name in self._commanded for name in self.names}
        self._commanded = set()
        return took_part, iteration - 1

    def coordinator_presence(self, roles_heard: Iterable[tuple[int, float]],
                             iteration: int) -> tuple[bool, int] | None:
        """Whether the coordinator takes part in ``iteration``: roles within two periods."""
        now = self._clock()
        return any(now - at <= 2.0 * self.decision_period for _, at in roles_heard), iteration

    def velocity_rows(self) -> Array:
        """Every robot's fresh command in robot order (zero when stale); count the late."""
        now = self._clock()
        self.expected_commands += len(self.names)
        self.late += sum(name not in self.commands or self.commands[name][2] < self._opened_at
                         for name in self.names)
        rows = np.zeros((len(self.names), 2))
        for i, name in enumerate(self.names):
            if self._fresh(name, now):
                rows[i] = self.commands[name][:2]
        return rows

    def report(self, steps: int) -> str | None:
        """How many commands were late or missing, and how even the ticks were."""
        late, expected = self.late, self.expected_commands
        assert self.ticks is not None
        intervals = self.ticks.intervals()
        spread = "" if intervals is None else (
            f"; tick intervals median {1e3 * intervals[0]:.1f} ms, p99 "
            f"{1e3 * intervals[1]:.1f} ms, max {1e3 * intervals[2]:.1f} ms, "
            f"{self.ticks.slips} late by a period")
        return (f"realtime: {late} of {expected} commands late or missing "
                f"({100 * late / max(expected, 1):.2f}%), {steps} control steps{spread}")


Pacer = LockstepPacer | RealtimePacer
"""The world's pacer of either mode."""


def make_pacer(lockstep: bool, names: Sequence[str], control_period: float,
               decision_period: float, hunter_timeout: float, resend_period: float,
               command_timeout: float, clock: Clock) -> Pacer:
    """The world's pacer of its mode, with its timeouts."""
    if lockstep:
        return LockstepPacer(names, hunter_timeout, resend_period, clock)
    return RealtimePacer(names, control_period, decision_period, command_timeout, clock)


class Outages:
    """The world's record of when each node (a hunter, the coordinator) was missing.

    :meth:`observe` is called at every decision iteration with whether the node takes
    part (a hunter answers, the coordinator's roles of the iteration came); each outage
    runs from the first iteration it did not to the first it did again.
    """

    def __init__(self) -> None:
        self._records: list[dict[str, Any]] = []
        self._open: dict[str, dict[str, Any]] = {}

    def observe(self, node: str, present: bool, iteration: int) -> None:
        """Whether ``node`` takes part in ``iteration``."""
        if not present and node not in self._open:
            record = {"node": node, "from_iteration": iteration, "to_iteration": None}
            self._records.append(record)
            self._open[node] = record
        elif present and node in self._open:
            self._open.pop(node)["to_iteration"] = iteration

    def summary(self, last_iteration: int) -> list[dict[str, Any]]:
        """Every outage so far, up to ``last_iteration``.

        Each has ``node``, ``from_iteration``, ``to_iteration`` (``None``: not back by
        ``last_iteration``) and ``iterations``, the number it missed.
        """
        return [{**r, "iterations": (r["to_iteration"] if r["to_iteration"] is not None
                                     else last_iteration + 1) - r["from_iteration"]}
                for r in self._records]
