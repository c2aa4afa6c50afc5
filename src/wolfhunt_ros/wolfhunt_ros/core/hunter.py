"""One hunter robot's decision-making: its role's virtual target and its APF command.

This is what a hunter process runs; the headless simulator runs the same code for every
robot, so both produce identical numbers. Both follow the scenario's strategy
(:mod:`~wolfhunt_ros.core.strategy`). A strategy that steers at every control step
(``per_step``) computes the virtual target again from each control step's state, with the
roles of the last decision (:meth:`HunterBrain.steer`).

The equations are those of the modules it draws on: the roles' virtual targets of
:mod:`~wolfhunt_ros.core.wsa` (eqs. 1-8, 17.a-c) and the APF of
:mod:`~wolfhunt_ros.core.apf` (eqs. 9-19); ``no-apf`` keeps eq. 11's attraction alone.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .apf import apf_field, apf_velocity, attractive_force
from .assignment import lead_target
from .drive import drive_of
from .geometry import obstacle_array
from .hull import STANDOFF_FRACTION, BearingKeeper, hull_spacing, hull_target
from .physics import response_steps
from .rng import DecisionStream
from .scenario import ApfParams, Scenario
from .sensing import guarded_apf
from .strategy import STRATEGIES
from .types import Array, Point
from .voronoi import squeeze_point
from .wsa import Behaviour, Decision, RoleState, decide


def hunters_apf(scenario: Scenario, lag: int = 0) -> ApfParams:
    """The APF the hunters run: its guard's fraction divided for ``lag`` and the body.

    Eq. S6 of :mod:`~wolfhunt_ros.core.sensing` with the poses' age, ``lag`` steps more
    and the steps a body of mass slides on past its command (eq. E2 of
    :mod:`~wolfhunt_ros.core.physics`).
    """
    return guarded_apf(scenario.apf, scenario.sensing, scenario.control_period,
                       lag + response_steps(scenario))


def command_velocity(scenario: Scenario, positions: Array, virtual_targets: Array,
                     self_indices: NDArray[np.int64], robot_positions: Array,
                     obstacles: Array, orientations: Array | None = None,
                     previous: Array | None = None, lag: int = 0) -> Array:
    """The commands of the rows ``positions`` under the scenario's strategy and drive.

    With repulsion, the APF of :func:`~wolfhunt_ros.core.apf.apf_field` with its clearance
    guard; without (``no-apf``), the attraction of eq. 11 alone saturated at ``v_max``:
    straight at the virtual target, through whatever is in the way. A holonomic robot's
    command is that velocity; a diff_drive robot's is ``(v, ω)`` from it by the look-ahead
    controller (:func:`~wolfhunt_ros.core.drive.unicycle_command`), which needs the rows'
    ``orientations`` (their yaw quaternions' ``(z, w)``). Either is a row of what the
    robot's Twist carries (:meth:`~wolfhunt_ros.core.drive.Drive.twist_fields`); the
    scenario's :class:`~wolfhunt_ros.core.drive.Drive` makes it from the force. Given the
    rows' ``previous`` commands (what each robot was sent last), each command changes by
    at most ``robot.max_accel`` times the control period (eqs. D5-D6 of
    :mod:`~wolfhunt_ros.core.drive`). The clearance guard's fraction is divided by how late
    the poses may be, ``lag`` steps more, and by how late a body answers
    (:func:`hunters_apf`).
    """
    robot = scenario.robot
    apf = hunters_apf(scenario, lag)
    drive = drive_of(scenario)
    repulsion = STRATEGIES[scenario.strategy].repulsion
    max_change = robot.max_accel * scenario.control_period
    if repulsion and not drive.has_heading:  # the holonomic APF velocity, in one call
        return apf_velocity(positions, virtual_targets, self_indices, robot_positions,
                            obstacles, apf, robot.radius, robot.max_speed,
                            scenario.control_period, previous, max_change)
    if repulsion:
        force, limit = apf_field(positions, virtual_targets, self_indices, robot_positions,
                                 obstacles, apf, robot.radius, robot.max_speed,
                                 scenario.control_period)
    else:
        force = attractive_force(positions, virtual_targets, apf.attraction)
        limit = np.full(positions.shape[0], robot.max_speed)
    return drive.command(force, limit, orientations, robot, previous, max_change)


def full_speed_target(position: Point, goal: Point, scenario: Scenario) -> Point:
    """A virtual target toward ``goal`` far enough that eq. 11's attraction saturates.

    On the line from ``position`` through ``goal``, at least ``v_max / ξ`` away: the robot
    heads for ``goal`` at top speed (repulsion aside), as Zhou et al.'s pursuers do.
    """
    dx, dy = goal[0] - position[0], goal[1] - position[1]
    distance = math.hypot(dx, dy)
    ahead = scenario.robot.max_speed / scenario.apf.attraction
    if distance == 0.0 or distance >= ahead:
        return goal
    return (position[0] + dx * ahead / distance, position[1] + dy * ahead / distance)


def follow(virtual_target: Point, then: Point, now: Point, elapsed: float,
           attraction: float) -> Point:
    """A virtual target that goes with the prey: ``q_vt + Δ + (Δ / t) / ξ``.

    ``Δ = now - then`` is how far the prey has moved in the ``elapsed`` seconds since the
    decision that set ``q_vt``. Moving the target by ``Δ`` keeps the robot's goal where it
    was relative to the prey; the lead ``v / ξ``, with ``v = Δ / t`` the prey's mean
    velocity since, makes eq. 11's attraction ``ξ (q_vt - q)`` carry the robot at the
    prey's velocity once it is at its goal, where it would otherwise trail ``v / ξ``
    behind. At the decision (``elapsed`` 0) it is ``q_vt``.
    """
    dx, dy = now[0] - then[0], now[1] - then[1]
    gain = 1.0 + 1.0 / (elapsed * attraction) if elapsed > 0.0 else 1.0
    return (virtual_target[0] + gain * dx, virtual_target[1] + gain * dy)


class HunterBrain:
    """The decision state of robot ``name``: its random stream, roles and decision.

    ``lag``: control steps between the poses a command answers and the step it is applied
    at, beyond the poses' own age (1 for a real-time hunter; eq. S6).
    """

    def __init__(self, scenario: Scenario, name: str, seed: int, lag: int = 0) -> None:
        self.scenario = scenario
        self.name = name
        self.index = scenario.robot_names.index(name)
        self._stream = DecisionStream(seed, name)
        self._obstacles = obstacle_array(scenario.obstacles)
        self._self_index = np.array([self.index], dtype=np.int64)
        self._strategy = STRATEGIES[scenario.strategy]
        self.decision: Decision | None = None
        self._roles: RoleState | None = None
        self._decided_for: Point = (0.0, 0.0)  # the prey's position at the last decision
        self._decided_step = 0
        self.last_command: tuple[float, float] = (0.0, 0.0)  # what it sent last (at rest)
        self._lag = lag
        self._keeper = None if self._strategy.targeting != "hull" else BearingKeeper(
            scenario.robot.max_speed * scenario.control_period,
            STANDOFF_FRACTION * scenario.capture.radius,
            hull_spacing(scenario, hunters_apf(scenario, lag)), scenario.workspace,
            scenario.robot.radius)

    def decide(self, iteration: int, positions: Array, target: Point,
               roles: RoleState) -> Decision:
        """Compute and keep this iteration's virtual target under the given roles.

        A robot the roles do not mention (it joined after they were computed) holds its
        position: its virtual target is where it stands. Under a strategy that targets the
        prey (``pursuit``) the virtual target is the prey itself, whatever the role. With
        several prey, ``target`` and ``roles`` are those of the robot's pack.
        """
        draws = self._stream.draws(iteration)
        position = (float(positions[self.index, 0]), float(positions[self.index, 1]))
        role = roles.roles.get(self.name)
        self._roles, self._decided_for = roles, target
        self._decided_step = iteration * self.scenario.steps_per_iteration
        if role is None:
            self.decision = Decision.hold(None, position)
            return self.decision
        if self._strategy.targeting == "prey":
            self.decision = Decision(role, Behaviour.CHASING, target)
            return self.decision
        if self._strategy.targeting in ("voronoi", "hull"):
            self.decision = Decision(role, Behaviour.CHASING,
                                     self._steered(positions, target, roles,
                                                   self._decided_step))
            return self.decision
        if self._strategy.targeting == "slots" and roles.ring is not None:
            goal = roles.ring.slots[self.name].point
            self.decision = Decision(role, Behaviour.ENCIRCLING,
                                     lead_target(position, goal, self.scenario))
            return self.decision
        leader_index = self.scenario.robot_names.index(roles.leader)
        leader = (float(positions[leader_index, 0]), float(positions[leader_index, 1]))
        self.decision = decide(role, position, leader, target, iteration, draws,
                               self.scenario.wsa, self.scenario.workspace,
                               self.scenario.max_iterations)
        return self.decision

    def _steered(self, positions: Array, target: Point, roles: RoleState, step: int) -> Point:
        """The virtual target of a strategy that steers at every control step.

        ``encircle``: the decision's, moved as the prey has moved since, and ahead by the
        prey's mean velocity since then over ``ξ`` (:func:`follow`); ``voronoi``: toward
        :func:`~wolfhunt_ros.core.voronoi.squeeze_point` at top speed; ``hull``: toward the
        point of its bearing it can reach this step
        (:meth:`~wolfhunt_ros.core.hull.BearingKeeper.goal`, eq. H4).
        """
        if self._strategy.targeting == "slots":
            assert self.decision is not None
            elapsed = (step - self._decided_step) * self.scenario.control_period
            return follow(self.decision.virtual_target, self._decided_for, target, elapsed,
                          self.scenario.apf.attraction)
        position = (float(positions[self.index, 0]), float(positions[self.index, 1]))
        names = self.scenario.robot_names
        pack = sorted(names.index(name) for name in roles.roles)  # robot order, always
        hunters = tuple((float(positions[j, 0]), float(positions[j, 1])) for j in pack)
        if self._keeper is not None:
            goal = self._keeper.goal(tuple(pack), pack.index(self.index), hunters, target, step)
            return hull_target(position, goal, self.scenario.apf.attraction,
                               self.scenario.control_period)
        goal = squeeze_point(target, hunters, pack.index(self.index), self.scenario.workspace,
                             self.scenario.obstacles)
        return full_speed_target(position, goal, self.scenario)

    def steer(self, positions: Array, target: Point, step: int) -> Point:
        """This control step's virtual target, given every robot's and the prey's position.

        The decision's, unless the strategy steers at every control step (``per_step``):
        then it is computed again from this state, with the last decision's roles (at a
        decision state it is the decision's). Without a decision yet, where the robot
        stands. ``target``: the robot's prey.
        """
        own = (float(positions[self.index, 0]), float(positions[self.index, 1]))
        if self.decision is None:
            return own
        roles = self._roles
        if not self._strategy.per_step or roles is None or self.name not in roles.roles:
            return self.decision.virtual_target
        return self._steered(positions, target, roles, step)

    def velocity(self, positions: Array, orientations: Array | None = None,
                 seen: tuple[Point, int] | None = None) -> tuple[float, float]:
        """The command for this control step, given every robot's pose.

        Toward :meth:`steer`'s virtual target, ``seen`` being the robot's prey's position
        and the step of this state; without ``seen``, toward the decision's (the same but
        for a strategy that steers at every control step). Without a decision yet, the
        robot holds where it stands (repulsion still acts). ``orientations`` are every
        robot's yaw quaternions ``(z, w)`` (diff_drive; the pose's orientation). The pair
        is what the robot's Twist carries: holonomic ``(linear.x, linear.y)``, diff_drive
        ``(linear.x, angular.z)`` (:meth:`~wolfhunt_ros.core.drive.Drive.twist_fields`).
        It changes from the last one by at most the robot's acceleration allows (eq. D5),
        and becomes :attr:`last_command`.
        """
        own = positions[self.index:self.index + 1]
        if self.decision is None:
            vt = own.copy()
        elif seen is None:
            vt = np.array([self.decision.virtual_target], dtype=np.float64)
        else:
            vt = np.array([self.steer(positions, *seen)], dtype=np.float64)
        v = command_velocity(self.scenario, own, vt, self._self_index, positions,
                             self._obstacles,
                             None if orientations is None
                             else orientations[self.index:self.index + 1],
                             np.array([self.last_command], dtype=np.float64), self._lag)
        self.last_command = (float(v[0, 0]), float(v[0, 1]))
        return self.last_command
