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

It ends its run when the world's ``/wolfhunt/status`` says the hunt is over and its own
poses confirm it (lockstep), or when the world falls silent after saying so, as a hunter
does (:class:`~wolfhunt_ros.core.trust.EndClaims`); in real time it takes a prey for caught
only when its poses show the capture with half the fitness tolerance to spare
(:func:`~wolfhunt_ros.core.trust.capture_seen`).

Against another world (``end_path`` set, ``run_demo.sh --no-world``), which need not
publish a status, it judges the end itself in real time: once its own poses show every prey
caught (the paper's rule, with half the fitness tolerance to spare) or its own count of
iterations reaches ``max_iterations``, it writes the end to ``end_path`` and ends its run.
A real-time coordinator that has heard no pose on some of its topics
:data:`NO_POSE_SEC` after its start says which, once.

It watches who publishes on the graph's topics as the world does
(:mod:`~wolfhunt_ros.graph.watch`; the poses' topics only where they are the graph's own):
each publisher the design does not have there is logged, and under
``graph.foreign_publishers: abort`` it ends its run with exit code 1.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from rclpy.node import Node

from wolfhunt_msgs.msg import HuntStatus, RoleArray, Step

from ..core.coordinator import Coordinator
from ..core.io import unwritable_reason
from ..core.pacing import StepInbox, fresh
from ..core.prey import prey_name
from ..core.trust import EndClaims, capture_seen, fitness_tolerance
from ..core.types import Array, Point
from ..core.wsa import convergence_distance
from ..graph.convert import end_claim_from_msg, hunted_from_msg, roles_to_msg
from ..graph.params import CoordinatorParams, NodeParameters
from ..graph.support import InputGuard, reader_qos, run_node, subscribe_poses, topic_qos
from ..graph.topics import PREY_ODOM, PREY_POSE, ROBOT_ODOM, ROBOT_POSE, ROLES, STATUS, STEP
from ..graph.validate import status_problem, step_problem
from ..graph.watch import FOREIGN_ABORT, Foreign, Traffic, expected_publishers

NO_POSE_SEC = 5.0
"""Seconds after its start at which a coordinator names the pose topics it has not heard."""


class CoordinatorNode(Node):
    """A thin adapter around the core's allocation and role assignment."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("coordinator", **kwargs)
        self.finished = False
        self.exit_code = 0
        self._params = NodeParameters(self, CoordinatorParams)
        self.scenario = self.params.scenario()
        self.lockstep = self.params.lockstep
        self.coordinator = Coordinator(self.scenario)
        self.guard = InputGuard(self)
        # Against another world (end_path) its topics are its own, under any node's name.
        ours = (self.params.robot_pose_topic in (ROBOT_POSE.name, ROBOT_ODOM.name)
                and self.params.target_pose_topic in (PREY_POSE.name, PREY_ODOM.name))
        self.traffic = Traffic(self, self.guard, expected_publishers(
            self.scenario, world=not self.params.end_path, poses=ours), self._on_foreign)
        # Real time: a prey is caught when the capture holds with this much to spare.
        self.margin = 0.5 * fitness_tolerance(self.scenario, self.lockstep)
        self.claims = EndClaims(self.scenario, self.params.pose_timeout, self.lockstep)
        self.pose_at: float | None = None  # when the last pose came (of anyone)
        self.view: tuple[int, Array, Sequence[Point]] | None = None  # lockstep: the last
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
        self.topics = subscribe_poses(self, self.scenario, self.params, self._on_pose,
                                      self.guard)
        self.started = time.monotonic()
        self.silence_told = False
        self.create_subscription(HuntStatus, STATUS.name, self._on_status, reader_qos(STATUS))
        if self.lockstep:
            self.create_subscription(Step, STEP.name, self._on_step, topic_qos(STEP))
        else:
            self.create_timer(self.scenario.timing.decision_period, self._on_decision_tick)
        self.create_timer(0.1, self._on_watchdog)
        self.get_logger().info(f"coordinator ready ({self.params.mode}, poses as "
                               f"{self.params.pose_type})")

    @property
    def params(self) -> CoordinatorParams:
        """The node's parameters as they are now."""
        return self._params.value

    def _on_pose(self, who: str, point: Point, orientation: Point, step: int | None) -> None:
        self.pose_at = now = time.monotonic()
        self.guard.accepts(STATUS.name, self.claims.refuted(now))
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

    def _seen(self) -> tuple[int, Array | None, Sequence[Point]]:
        """The coordinator's own view: its iteration, the robots' and the prey's positions."""
        if self.lockstep:
            return self.view if self.view is not None else (-1, None, ())
        names = self.scenario.robot_names
        if any(n not in self.poses for n in (*names, *self.prey)):
            return self.iteration, None, ()
        return (self.iteration, np.array([self.poses[n] for n in names], dtype=np.float64),
                [self.poses[p] for p in self.prey])

    def _on_status(self, msg: HuntStatus) -> None:
        if self.finished or not self.guard.accepts(STATUS.name,
                                                   status_problem(msg, self.scenario)):
            return
        iteration, positions, prey = self._seen()
        claim = end_claim_from_msg(msg)
        if claim is not None:
            confirmed = self.claims.confirms(claim, iteration, self.scenario.robot_names,
                                             positions, prey)
            if self.claims.claim(claim, time.monotonic(), confirmed):
                self._end(claim.state, "as the world says")
            return
        if self.lockstep:  # each step says which prey are hunted
            return
        for k, hunted in enumerate(hunted_from_msg(msg)):
            if hunted or not self.hunted[k]:
                continue
            if positions is not None and capture_seen(self.scenario, self.scenario.robot_names,
                                                      positions, prey[k], -self.margin):
                self.hunted[k] = False
            else:
                self.guard.accepts(STATUS.name, f"it says prey {k} is caught, which the "
                                   "coordinator's poses do not show")

    def _on_foreign(self, found: Foreign) -> None:
        if self.scenario.graph.foreign_publishers == "abort" and not self.finished:
            why = f"{FOREIGN_ABORT}: {found.full_name} publishes on {found.topic}"
            self.get_logger().error(f"stopping ({why})")
            self.exit_code = 1
            self._end("aborted", why)

    def _on_watchdog(self) -> None:
        now = time.monotonic()
        if not (self.silence_told or self.lockstep) and now - self.started > NO_POSE_SEC:
            self.silence_told = True
            missing = [topic for who, topic in self.topics.items() if who not in self.heard_at]
            if missing:
                self.get_logger().warn(
                    f"no pose in {NO_POSE_SEC:g} s on {', '.join(missing)}: is the world "
                    f"running, on ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID', '0')}?")
        if self.finished:
            return
        if self.claims.silent(now, self.pose_at):
            assert self.claims.pending is not None
            self._end(self.claims.pending.state, f"the world fell silent "
                      f"{self.claims.silence:g} s after saying so")
        elif self.params.end_path and self.claims.pending is None \
                and self._silent_on_a_capture(now):
            self._end("captured", "in its last poses: the world fell silent on them")

    def _silent_on_a_capture(self, now: float) -> bool:
        """Another world that stopped on its capture: silent, its last poses show the rule.

        Once no pose has come for twice ``pose_timeout``, the last ones are a still picture:
        the paper's rule is judged on them with its own radius, nothing to spare.
        """
        if self.pose_at is None or now - self.pose_at <= 2.0 * self.params.pose_timeout:
            return False
        _, positions, prey = self._seen()
        if positions is None:
            return False
        names = self.scenario.robot_names
        return all(not hunted or capture_seen(self.scenario, names, positions, point, 0.0)
                   for hunted, point in zip(self.hunted, prey, strict=True))

    def _assign_ready(self) -> None:
        state = self.inbox.take()
        if state is not None:
            self.view = (state.iteration, state.positions, state.targets)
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
        prey = [self.poses[p] for p in self.prey]
        self._assign(names, positions, prey, self.hunted, self.iteration, 0)
        self.iteration += 1
        if self.params.end_path:
            self._judge_end(names, positions, prey)

    def _judge_end(self, names: list[str], positions: Array, prey: Sequence[Point]) -> None:
        """Against another world: end on the capture or the limit the node's view shows."""
        for k, point in enumerate(prey):
            if self.hunted[k] and capture_seen(self.scenario, names, positions, point,
                                               -self.margin):
                self.hunted[k] = False
                self.get_logger().info(f"iteration {self.iteration}: prey {k} caught, "
                                       "as its poses show")
        if not any(self.hunted):
            self._end("captured", "in its own poses")
        elif self.iteration >= self.scenario.max_iterations:
            self._end("iteration_limit", "by its own count")

    def _end(self, state: str, how: str) -> None:
        """End the run; against another world, write the end to ``end_path`` first."""
        self.get_logger().info(f"the hunt is over ({state.replace('_', ' ')}, {how}, "
                               f"iteration {self._seen()[0]})")
        self.finished = True
        if not self.params.end_path:
            return
        if state == "captured":
            self.hunted = [False] * len(self.hunted)
        end = {"state": state, "iteration": self._seen()[0],
               "seconds": round(time.monotonic() - self.started, 3),
               "caught": [not hunted for hunted in self.hunted], "how": how}
        partial = f"{self.params.end_path}.partial"
        try:
            with open(partial, "w", encoding="utf-8") as file:
                file.write(json.dumps(end) + "\n")
            os.replace(partial, self.params.end_path)
        except OSError as exc:
            self.get_logger().error(f"end_path: {self.params.end_path} cannot be written "
                                    f"({unwritable_reason(self.params.end_path, exc)})")
            self.exit_code = 1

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
    return run_node(CoordinatorNode, args, "coordinator")


if __name__ == "__main__":
    sys.exit(main())
