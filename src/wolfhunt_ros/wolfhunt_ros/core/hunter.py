"""One hunter robot's decision-making: its role's virtual target and its APF command.

This is what a hunter process runs; the headless simulator runs the same code for every
robot, so both produce identical numbers.
"""

from __future__ import annotations

import numpy as np

from .apf import Array, apf_velocity
from .config import Scenario
from .rng import DecisionStream
from .world import obstacle_array
from .wsa import Decision, Point, RoleState, decide


class HunterBrain:
    """The decision state of robot ``name``: its random stream and current decision."""

    def __init__(self, scenario: Scenario, name: str, seed: int) -> None:
        self.scenario = scenario
        self.name = name
        self.index = scenario.robot_names.index(name)
        self._stream = DecisionStream(seed, name)
        self._obstacles = obstacle_array(scenario.obstacles)
        self._self_index = np.array([self.index], dtype=np.int64)
        self.decision: Decision | None = None

    def decide(self, iteration: int, positions: Array, target: Point,
               roles: RoleState) -> Decision:
        """Compute and keep this iteration's virtual target under the given roles.

        A robot the roles do not mention (it joined after they were computed) holds its
        position: its virtual target is where it stands.
        """
        draws = self._stream.draws(iteration)
        position = (float(positions[self.index, 0]), float(positions[self.index, 1]))
        role = roles.roles.get(self.name)
        if role is None:
            self.decision = Decision.hold(None, position)
            return self.decision
        leader_index = self.scenario.robot_names.index(roles.leader)
        leader = (float(positions[leader_index, 0]), float(positions[leader_index, 1]))
        self.decision = decide(role, position, leader, target, iteration, draws,
                               self.scenario.wsa, self.scenario.workspace,
                               self.scenario.max_iterations)
        return self.decision

    def velocity(self, positions: Array) -> tuple[float, float]:
        """The APF command for the current decision, given every robot's position.

        Without a decision yet, the robot holds where it stands (repulsion still acts).
        """
        own = positions[self.index:self.index + 1]
        if self.decision is None:
            vt = own.copy()
        else:
            vt = np.array([self.decision.virtual_target], dtype=np.float64)
        scenario = self.scenario
        v = apf_velocity(own, vt, self._self_index, positions, self._obstacles, scenario.apf,
                         scenario.robot.radius, scenario.robot.max_speed,
                         scenario.control_period)
        return (float(v[0, 0]), float(v[0, 1]))
