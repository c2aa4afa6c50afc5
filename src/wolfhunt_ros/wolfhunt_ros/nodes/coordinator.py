"""``coordinator``: elects the leader by fitness and keeps the antagonists in bounds.

It reads every robot's and every prey's pose on their topics (parameters
``robot_pose_topic``, ``target_pose_topic``, ``pose_type``) and publishes the roles,
latched, on ``/wolfhunt/roles``. With several prey it first allocates the hunters to the
prey still hunted (the core's packs) and publishes one ``RoleArray`` per pack, each naming
its prey and the number of packs of the iteration. Under the ``encircle`` strategy the same
assignment plans each pack's ring around its prey, and the message carries it: the ring
and each robot's slot (its virtual target).

* **realtime** (default): once per ``decision_period`` on its own clock, it assigns the
  roles of the robots whose pose is fresh (heard within ``pose_timeout``), from the newest
  poses; the prey still hunted are those the world's ``/wolfhunt/status`` says are (every
  prey, without a status: another world need not publish one).
* **lockstep**: on every decision step of the world's barrier ``/wolfhunt/step``, once it
  has every pose stamped with that step, it assigns the roles of the step's active robots
  to the step's hunted prey.

It ends its run when the world's ``/wolfhunt/status`` says the hunt is over.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from rclpy.node import Node

from wolfhunt_msgs.msg import HuntStatus, RoleArray, Step

from ..core.coordinator import Coordinator
from ..core.pacing import StepInbox, fresh
from ..core.prey import prey_name
from ..core.types import Array, Point
from ..core.wsa import convergence_distance
from ..graph.convert import hunted_from_msg, roles_to_msg
from ..graph.params import BrainParams, NodeParameters
from ..graph.support import InputGuard, run_node, subscribe_poses, topic_qos
from ..graph.topics import ROLES, STATUS, STEP
from ..graph.validate import status_problem, step_problem


class CoordinatorNode(Node):
    """A thin adapter around the core's allocation and role assignment."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("coordinator", **kwargs)
        self.finished = False
        self._params = NodeParameters(self, BrainParams)
        self.scenario = self.params.scenario()
        self.lockstep = self.params.lockstep
        self.coordinator = Coordinator(self.scenario)
        self.guard = InputGuard(self)
        self.d_conv = convergence_distance(self.scenario.workspace,
                                           self.scenario.wsa.convergence)
        names = self.scenario.robot_names
        prey_count = len(self.scenario.target.starts)
        self.prey = tuple(prey_name(k) for k in range(prey_count))
        self.inbox = StepInbox(names, self.prey, self.scenario.steps_per_iteration,
                               decisions_only=True)
        self.poses: dict[str, Point] = {}  # real time: the newest of each
        self.heard_at: dict[str, float] = {}
        self.hunted = [True] * prey_count  # real time: as the world's status says
        self.iteration = 0  # real time: its own count
        self.roles_pub = self.create_publisher(RoleArray, ROLES.name, topic_qos(ROLES, prey_count))
        subscribe_poses(self, self.scenario, self.params, self._on_pose, self.guard)
        self.create_subscription(HuntStatus, STATUS.name, self._on_status, topic_qos(STATUS))
        if self.lockstep:
            self.create_subscription(Step, STEP.name, self._on_step, topic_qos(STEP))
        else:
            self.create_timer(self.scenario.timing.decision_period, self._on_decision_tick)
        self.get_logger().info(f"coordinator ready ({self.params.mode}, poses as "
                               f"{self.params.pose_type})")

    @property
    def params(self) -> BrainParams:
        """The node's parameters as they are now."""
        return self._params.value

    def _on_pose(self, who: str, point: Point, orientation: Point, step: int | None) -> None:
        if self.lockstep:
            if step is not None:
                self.inbox.on_pose(who, step, point)
                self._assign_ready()
            return
        self.poses[who] = point
        self.heard_at[who] = time.monotonic()
        if self.iteration == 0 and len(self.poses) == len(self.scenario.robot_names) \
                + len(self.prey):
            self._on_decision_tick()  # the first roles as soon as every pose is known

    def _on_step(self, msg: Step) -> None:
        if self.guard.accepts(STEP.name, step_problem(msg, self.scenario)):
            self.inbox.on_step(msg.step, msg.iteration, msg.decision, msg.active, msg.hunted)
            self._assign_ready()

    def _on_status(self, msg: HuntStatus) -> None:
        if not self.guard.accepts(STATUS.name, status_problem(msg, self.scenario)):
            return
        self.hunted = hunted_from_msg(msg)
        if msg.state != HuntStatus.RUNNING:
            self.finished = True

    def _assign_ready(self) -> None:
        state = self.inbox.take()
        if state is None or not state.active:
            return
        rows = [self.scenario.robot_names.index(name) for name in state.active]
        self._assign(list(state.active), state.positions[rows], state.targets, state.hunted,
                     state.iteration, state.step)

    def _on_decision_tick(self) -> None:
        if self.finished or any(p not in self.poses for p in self.prey):
            return
        max_age = self.params.pose_timeout
        names = [n for n in fresh(self.heard_at, time.monotonic(), max_age)
                 if n not in self.prey]
        if not names:
            return
        names.sort(key=self.scenario.robot_names.index)
        positions = np.array([self.poses[n] for n in names], dtype=np.float64)
        self._assign(names, positions, [self.poses[p] for p in self.prey], self.hunted,
                     self.iteration, 0)
        self.iteration += 1

    def _assign(self, names: list[str], positions: Array, targets: Sequence[Point],
                hunted: Sequence[bool], iteration: int, step: int) -> None:
        """Allocate ``names`` to the ``hunted`` prey, elect each pack's roles, publish them."""
        if not any(hunted):
            return
        previous = self.coordinator.packs
        packs = self.coordinator.assign_packs(names, positions, targets, hunted)
        assigned = [(k, roles) for k, roles in enumerate(packs.roles) if roles is not None]
        for k, roles in assigned:
            before = previous.roles[k] if previous is not None else None
            if before is not None and before.leader != roles.leader:
                self.get_logger().info(f"iteration {iteration}: {roles.leader} leads "
                                       f"({before.leader} was leader)"
                                       + (f", prey {k}" if len(targets) > 1 else ""))
            members = packs.members(k)
            rows = [names.index(n) for n in members]
            self.roles_pub.publish(roles_to_msg(
                roles, iteration, step, members, positions[rows], targets[k], self.d_conv,
                self.scenario.control_period, prey=k, packs=len(assigned)))


def main(args: list[str] | None = None) -> int:
    """Console entry point ``coordinator``."""
    return run_node(CoordinatorNode, args)


if __name__ == "__main__":
    sys.exit(main())
