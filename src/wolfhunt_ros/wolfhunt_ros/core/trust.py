"""What a node can confirm from its own view: an end of the hunt, and the leader's fitness.

Any node on a DDS domain can publish on any topic, and nothing authenticates a message
(``docs/security.md``). So a node acts on a control message only when it agrees with what
the node sees for itself:

* **an end of the hunt** (:class:`EndClaims`): a status that says the hunt is over ends a
  hunter's or the coordinator's run once the node can confirm it. In lockstep, where the
  node computes from the very poses the world judged, when the capture it claims holds in
  them (the paper's rule, :func:`capture_seen`) or the iteration limit it claims is
  reached by the node's own count; else (and always in real time, where the node's poses
  are not the world's and a capture they nearly show is no capture) once the world falls
  silent after the claim (no pose for the node's ``pose_timeout``), as a world that has
  ended does. A forged status while the world runs confirms nothing.
* **roles** (:func:`leader_problem`): the leader a role assignment names is the pack's
  robot of highest fitness (section 3.1.1: nearest its prey) in the node's own poses,
  within :func:`fitness_tolerance`.

Nothing here changes a clean run: the genuine messages pass every check, so a lockstep
trace is the same with the checks as without.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from .packs import PackRoles
from .scenario import Scenario
from .types import Array, Point
from .world import check_capture

#: How many times the noise's σ a distance may differ by between two views of the poses.
NOISE_SIGMAS = 4.0


def prey_speed_bound(scenario: Scenario) -> float:
    """The fastest a prey moves: its random step per period, or its flight's speed."""
    random = scenario.target.max_step / scenario.timing.decision_period
    return max(random, scenario.prey.speed_ratio * scenario.robot.max_speed)


def lost_in_a_row(drop: float, chance: float = 1e-3) -> int:
    """The most poses lost in a row that a run of them reaches with at least ``chance``.

    Each pose is lost with probability ``drop``, so ``k`` in a row with ``drop^k``: the
    least ``k`` with ``drop^k <= chance`` (0 when nothing is lost).
    """
    if drop <= 0.0:
        return 0
    return math.ceil(math.log(chance) / math.log(drop))


def fitness_tolerance(scenario: Scenario, lockstep: bool) -> float:
    """How far a leader may be from the prey beyond the nearest robot, in another view.

    Lockstep: every node computes from the same poses of the same step, so a rounding
    error (``1e-9`` of the workspace). Real time: the coordinator's poses and the node's
    are up to ``Δt = (2 + k) T_c + d`` apart: two control periods, the poses' delay ``d``,
    and ``k`` lost poses in a row (:func:`lost_in_a_row`); in that time each of two
    distances to the prey changes by at most ``(v_max + v_prey) Δt``, and noise of σ per
    coordinate moves each by about ``√2 σ`` per view, taken at :data:`NOISE_SIGMAS` σ for
    the two views of two distances: ``2 (v_max + v_prey) Δt + 2 · NOISE_SIGMAS · √2 · √2 σ``.
    """
    ws = scenario.workspace
    scale = max(ws.x_max - ws.x_min, ws.y_max - ws.y_min)
    if lockstep:
        return 1e-9 * scale
    steps = 2 + lost_in_a_row(scenario.sensing.pose_drop)
    dt = steps * scenario.control_period + scenario.sensing.pose_delay
    speed = scenario.robot.max_speed + prey_speed_bound(scenario)
    return 2.0 * speed * dt + 4.0 * NOISE_SIGMAS * scenario.sensing.pose_noise + 1e-9 * scale


def leader_problem(pack: PackRoles, positions: Mapping[str, Point], targets: Sequence[Point],
                   tolerance: float) -> str | None:
    """Why ``pack``'s leader contradicts the fitness of the poses seen, or ``None``.

    Fitness is nearness to the pack's prey (section 3.1: ``Φ = -‖R - T‖``): the leader's
    distance must be at most the nearest member's plus ``tolerance``. A member without a
    pose in ``positions`` (not heard yet) leaves nothing to check.
    """
    members = list(pack.roles.roles)
    if not pack.roles.leader or pack.prey >= len(targets) \
            or any(m not in positions for m in members):
        return None
    tx, ty = targets[pack.prey]
    distance = {m: math.hypot(positions[m][0] - tx, positions[m][1] - ty) for m in members}
    nearest = min(members, key=lambda m: distance[m])
    excess = distance[pack.roles.leader] - distance[nearest]
    if excess <= tolerance:
        return None
    return (f"leader {pack.roles.leader} is {excess:.3g} farther from prey {pack.prey} than "
            f"{nearest} (tolerance {tolerance:.3g}): the fitness of the poses seen elects "
            f"{nearest}")


def capture_seen(scenario: Scenario, names: Sequence[str], positions: Array, prey: Point,
                 slack: float) -> bool:
    """Whether the paper's rule holds for ``prey`` in these poses, the radius ``slack`` wider.

    A negative ``slack`` narrows it: the capture then holds however the poses differ
    from the world's by up to ``-slack``.
    """
    capture = scenario.capture
    return check_capture(prey, names, positions, capture.radius + slack,
                         capture.min_hunters).captured


@dataclass(frozen=True)
class EndClaim:
    """An end of the hunt a status claims: its state and iteration, the prey it says caught."""

    state: str
    """``captured``, ``iteration_limit`` or ``aborted``."""
    iteration: int
    caught: tuple[Point, ...]
    """The positions of the prey the status says are caught."""


class EndClaims:
    """A node's pending claim that the hunt is over, and when it is confirmed or refuted.

    :meth:`claim` takes a status's claim, confirmed or not by the node's view
    (:meth:`confirms`); an unconfirmed claim stays pending. :meth:`silent` confirms it once
    the world has fallen silent since it came (no pose for ``silence`` seconds), as a world
    that has ended does; :meth:`refuted` drops it once poses still come ``silence`` seconds
    after it: the world runs on, and the claim was not its.
    """

    def __init__(self, scenario: Scenario, silence: float, lockstep: bool) -> None:
        self.scenario = scenario
        self.silence = silence
        self.lockstep = lockstep
        self.slack = fitness_tolerance(scenario, lockstep=True)
        self.pending: EndClaim | None = None
        self._since = 0.0

    def confirms(self, claim: EndClaim, iteration: int, names: Sequence[str],
                 positions: Array | None, prey: Sequence[Point]) -> bool:
        """Whether the node's view confirms ``claim``: its own ``iteration`` count, poses.

        Lockstep only (in real time nothing is confirmed but by silence): an iteration
        limit by the node's count of the iterations; a capture by the paper's rule on the
        node's poses (the radius a rounding error, :attr:`slack`, wider) around the prey it
        sees nearest the last one the claim says caught; an abort by nothing.
        """
        if not self.lockstep:
            return False
        if claim.state == "iteration_limit":
            return claim.iteration >= self.scenario.max_iterations \
                and iteration >= self.scenario.max_iterations - 1
        if claim.state != "captured" or positions is None or not claim.caught or not prey:
            return False
        x, y = claim.caught[-1]
        seen = min(prey, key=lambda p: math.hypot(p[0] - x, p[1] - y))
        return capture_seen(self.scenario, names, positions, seen, self.slack)

    def claim(self, claim: EndClaim, now: float, confirmed: bool) -> bool:
        """Take a claim heard at ``now``; tell whether the run ends on it (``confirmed``)."""
        if confirmed:
            self.pending = None
            return True
        if self.pending is None:
            self._since = now
        self.pending = claim
        return False

    def silent(self, now: float, last_pose: float | None) -> bool:
        """Whether the pending claim is confirmed: no pose for :attr:`silence` s since it."""
        if self.pending is None:
            return False
        heard = self._since if last_pose is None else max(last_pose, self._since)
        return now - heard > self.silence

    def refuted(self, now: float) -> str | None:
        """A pose came at ``now``: drop the pending claim if it is older than the silence.

        Return why it was (the status's problem, for the node's guard), or ``None``.
        """
        claim = self.pending
        if claim is None or now - self._since <= self.silence:
            return None
        self.pending = None
        return (f"it said the hunt is over ({claim.state.replace('_', ' ')}, iteration "
                f"{claim.iteration}), which this node's view does not confirm, and poses "
                f"still come {self.silence:g} s later")
