"""``world``: the physics and the prey; it paces the hunt and writes its results.

Each control step it publishes every robot's and every prey's pose on their standard
topics (``/<robot>/pose``, ``geometry_msgs/Pose``; ``/<robot>/odom``, ``nav_msgs/Odometry``
stamped with the step's sim time; the same for each prey, ``/target``, ``/target_2``, ...)
and ``/clock``; it integrates the ``geometry_msgs/Twist`` each robot's hunter sends on
``/<robot>/cmd_vel``. The order of a step is the core's
(:class:`~wolfhunt_ros.core.engine.Hunt`); the decisions it records, and each robot's
prey, come from the hunters' ``/<robot>/decision``.

* **lockstep**: after a step's poses it publishes the step barrier
  ``/wolfhunt/step`` naming the robots that must answer it, and takes the next step only
  once each has (a ``cmd_vel``; on a decision step also its decision), so a run never
  depends on CPU load and reproduces ``wolfhunt-sim`` exactly. Who is waited for, the
  silence timeout, the re-send and the rejoin are the core's
  :class:`~wolfhunt_ros.core.pacers.LockstepPacer`.
* **realtime** (the default of every node): a tick at the control rate integrates the
  newest ``cmd_vel`` of each robot; a command older than ``command_timeout`` seconds counts
  as zero (the robot stops). A thread of its own says when a tick is due, on absolute
  deadlines (:class:`~wolfhunt_ros.core.pacers.TickSchedule`), so the rate does not drift;
  the node's executor takes the tick, a task the thread gives it. The ``EventsExecutor`` a
  node process spins (``graph.support.NodeExecutor``) takes its events in the order they
  came, so the tick comes after every message that reached the world before it: a command
  that came in time is applied even when the executor had not yet taken it. (rclpy's Python
  executors take tasks first; the world must be spun by one thread, as the callbacks and
  the ticks share its state without a lock.) At each tick a robot from which no ``cmd_vel``
  came since the previous tick's poses counts as late; the count and the tick intervals
  (the time between ticks taken) are logged when the hunt is over. Which commands a tick
  takes is the core's :class:`~wolfhunt_ros.core.pacers.RealtimePacer`.

The node holds the pacer of its mode and asks it the same questions in both, so that it
has no mode branches of its own.

On each decision step it publishes the hunt status and the scene markers (under the
``encircle`` strategy with each pack's newest ring the coordinator published on
``/wolfhunt/roles``, which it reads for the markers only); when the hunt is over (every
prey caught, or the iteration limit) it writes the summary and closes the trace (streamed
a line per iteration), publishes the final status (which ends the other nodes' runs) and
ends its run.

With ``wait_for_recorder`` it takes its first step only once that recorder announces it
hears every topic and each of the world's publishers has matched its reader. Every command
and decision it receives is checked first; a bad one is dropped with a throttled warning
(a hunter whose commands are dropped counts as silent). It watches who publishes on the
graph's topics (:mod:`~wolfhunt_ros.graph.watch`): each publisher the design does not have
there is logged and named in the summary's ``foreign_publishers``, and under
``graph.foreign_publishers: abort`` it ends the run (status aborted, exit code 1); the
summary's ``rejected`` has what every node rejected.
"""

from __future__ import annotations

import functools
import sys
import threading
import time
from collections import deque
from typing import Any

import yaml
from geometry_msgs.msg import Twist
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, Step

from ..core.config import scenario_to_dict
from ..core.coordinator import reported_packs
from ..core.drive import drive_of
from ..core.engine import Hunt
from ..core.io import JsonlStream, write_json
from ..core.pacers import Outages, make_pacer
from ..core.packs import Reported
from ..core.prey import prey_name
from ..core.trace import TraceLine
from ..core.types import Point, Ring
from ..core.wsa import Role
from ..graph.convert import (
    decision_from_msg,
    pack_roles_from_msg,
    sim_time_to_msg,
    status_to_msg,
    step_to_msg,
    twist_from_msg,
)
from ..graph.markers import scene_markers
from ..graph.params import NodeParameters, ParameterError, WorldParams
from ..graph.poses import PosePublishers
from ..graph.support import InputGuard, reader_qos, run_node, topic_qos, unmatched_by_recorder
from ..graph.topics import (
    CLOCK,
    MARKERS,
    RECORDER_READY,
    ROBOT_CMD_VEL,
    ROBOT_DECISION,
    ROLES,
    SCENARIO,
    STATUS,
    STEP,
    TARGET_CMD_VEL,
)
from ..graph.validate import decision_problem, roles_problem, twist_problem
from ..graph.watch import FOREIGN_ABORT, Foreign, Traffic, expected_publishers


class WorldNode(Node):
    """A thin adapter around the core's :class:`~wolfhunt_ros.core.engine.Hunt`."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("world", **kwargs)
        self.finished = False
        self.exit_code = 0
        self._params = NodeParameters(self, WorldParams, self._on_params)
        params = self.params
        self.scenario = params.scenario()
        self.teleop = params.prey == "teleop"
        self.drive = drive_of(self.scenario)
        prey_count = len(self.scenario.target.starts)
        if self.teleop and prey_count > 1:
            raise ParameterError(f"prey: teleop drives one prey, and the config has "
                                 f"{prey_count}; allowed: scenario")
        self.trace = JsonlStream(params.trace_path) if params.trace_path else None
        self.hunt = Hunt(self.scenario, self.scenario.seed, self._write_trace, self.teleop)
        self.guard = InputGuard(self)
        self.traffic = Traffic(self, self.guard, expected_publishers(self.scenario),
                               self._on_foreign, reports=True)
        names = self.scenario.robot_names
        self.pacer = make_pacer(params.lockstep, names, self.scenario.control_period,
                                self.scenario.timing.decision_period, params.hunter_timeout,
                                params.resend_period, params.command_timeout, time.monotonic)
        self.target_cmd: tuple[float, float, float] | None = None
        # The coordinator's newest rings (per prey) and their iteration, for the markers.
        self.rings: dict[int, Ring] = {}
        self.rings_iteration: int | None = None
        self.roles_heard: deque[tuple[int, float]] = deque(maxlen=8)  # iteration, when
        self.outages = Outages()
        self.prey = tuple(prey_name(k) for k in range(prey_count))
        self.trails: dict[str, deque[Point]] = {
            name: deque(maxlen=params.trail_length) for name in (*names, *self.prey)}
        self.started = False
        self.created = self.started_at = time.monotonic()

        self.pose_pubs = PosePublishers(self, names, prey_count)
        self.clock_pub = self.create_publisher(Clock, CLOCK.name, topic_qos(CLOCK))
        self.step_pub = self.create_publisher(Step, STEP.name, topic_qos(STEP))
        self.status_pub = self.create_publisher(HuntStatus, STATUS.name, topic_qos(STATUS))
        self.marker_pub = self.create_publisher(MarkerArray, MARKERS.name, topic_qos(MARKERS))
        self.scenario_pub = self.create_publisher(String, SCENARIO.name, topic_qos(SCENARIO))
        self.scenario_pub.publish(String(data=yaml.safe_dump(
            scenario_to_dict(self.scenario), sort_keys=False)))
        self.recorder_ready = not params.wait_for_recorder
        if not self.recorder_ready:
            self.create_subscription(String, RECORDER_READY.name, self._on_recorder_ready,
                                     topic_qos(RECORDER_READY))
        for name in names:
            self.create_subscription(Twist, ROBOT_CMD_VEL.of(name),
                                     functools.partial(self._on_cmd_vel, name),
                                     reader_qos(ROBOT_CMD_VEL))
            self.create_subscription(HunterDecision, ROBOT_DECISION.of(name),
                                     self._on_decision, topic_qos(ROBOT_DECISION))
        self.create_subscription(RoleArray, ROLES.name, self._on_roles,
                                 reader_qos(ROLES, prey_count))
        if self.teleop:
            self.create_subscription(Twist, TARGET_CMD_VEL.name, self._on_target_cmd,
                                     topic_qos(TARGET_CMD_VEL))
        self.create_timer(0.02, self._on_watchdog)
        self._stop_ticks = threading.Event()
        self._ticked = threading.Event()
        self._tick_thread = None if self.pacer.ticks is None else threading.Thread(
            target=self._tick_loop, name="world-ticks", daemon=True)
        if self._tick_thread is not None:
            self._tick_thread.start()
        prey = "teleop" if self.teleop else self.scenario.prey.motion
        self.get_logger().info(
            f"world ready: {len(names)} robots, {prey_count} prey, seed {self.scenario.seed}, "
            "strategy "
            f"{self.scenario.strategy}, {params.mode}, prey {prey}")

    @property
    def params(self) -> WorldParams:
        """The node's parameters as they are now."""
        return self._params.value

    def _on_params(self, params: WorldParams) -> None:
        self.pacer.retime(params.hunter_timeout, params.resend_period, params.command_timeout)

    # -- inputs -------------------------------------------------------------------------

    def _on_cmd_vel(self, name: str, msg: Twist) -> None:
        if not self.guard.accepts(ROBOT_CMD_VEL.of(name), twist_problem("cmd_vel", msg)):
            return
        # The command a robot of the scenario's drive takes from the Twist.
        command = self.drive.command_from_twist(*twist_from_msg(msg))
        if self.pacer.on_velocity(name, command) and self.started and not self.finished:
            self._advance_if_complete()

    def _on_decision(self, msg: HunterDecision) -> None:
        if not self.guard.accepts(ROBOT_DECISION.of(msg.robot),
                                  decision_problem(msg, self.scenario)):
            return
        decision = decision_from_msg(msg)  # its prey and decision
        if self.pacer.on_decision(msg.robot, msg.iteration, decision) and self.started \
                and not self.finished:
            if not self.pacer.present(msg.robot):
                self.get_logger().info(f"{msg.robot} answers again: active from the next "
                                       "step")
            self._advance_if_complete()

    def _on_roles(self, msg: RoleArray) -> None:
        problem = roles_problem(msg, self.scenario)
        iteration = self.hunt.world.iteration
        if problem is None and self.params.lockstep and msg.iteration > iteration:
            # Lockstep: the coordinator assigns the iteration the world is in.
            problem = f"iteration {msg.iteration} is ahead of the world's ({iteration})"
        if self.guard.accepts(ROLES.name, problem):
            pack = pack_roles_from_msg(msg)
            if pack.iteration != self.rings_iteration:  # a new assignment: its rings only
                self.rings, self.rings_iteration = {}, pack.iteration
            if pack.roles.ring is not None:
                self.rings[pack.prey] = pack.roles.ring
            self.roles_heard.append((msg.iteration, time.monotonic()))

    def _on_recorder_ready(self, msg: String) -> None:
        if msg.data == self.params.wait_for_recorder and not self.recorder_ready:
            self.get_logger().info(f"the recorder of {msg.data} is ready")
            self.recorder_ready = True

    def _on_target_cmd(self, msg: Twist) -> None:
        if not self.guard.accepts(TARGET_CMD_VEL.name, twist_problem("cmd_vel", msg)):
            return
        vx, vy, _ = twist_from_msg(msg)
        self.target_cmd = (vx, vy, time.monotonic())

    def _on_foreign(self, found: Foreign) -> None:
        if self.scenario.graph.foreign_publishers != "abort" or self.finished:
            return
        self.get_logger().error(f"aborting the hunt ({FOREIGN_ABORT}): "
                                f"{found.full_name} publishes on {found.topic}")
        self.exit_code = 1
        self.finished = True
        self._write_results(complete=False)
        self._publish_status(aborted=True)

    # -- pacing -------------------------------------------------------------------------

    def _hunters_present(self) -> int:
        return sum(self.count_publishers(ROBOT_CMD_VEL.of(n)) > 0
                   for n in self.scenario.robot_names)

    def _peers_present(self) -> bool:
        names = self.scenario.robot_names
        if self._hunters_present() < len(names) or self.count_publishers(ROLES.name) == 0:
            return False
        # The recorder says it hears every topic; the world's side of each match must be
        # there too (a match is made on each side apart), or the bag loses a message.
        if not self.recorder_ready or self._unmatched():
            return False
        # Where every robot answers every step, each hunter and the coordinator match the
        # stamped poses and the step, so that none of the first step's messages can be lost.
        return not self.pacer.answers_every_step or all(
            pub.get_subscription_count() > len(names)
            for pub in (*self.pose_pubs.odoms, self.step_pub))

    def _unmatched(self) -> list[str]:
        """The topics whose publisher has not matched the awaited recorder's reader yet."""
        return unmatched_by_recorder(self, self._topic_publishers()) \
            if self.params.wait_for_recorder else []

    def _topic_publishers(self) -> list[Any]:
        return [*self.pose_pubs.publishers, self.clock_pub, self.step_pub, self.status_pub,
                self.marker_pub, self.scenario_pub]

    def _on_watchdog(self) -> None:
        if self.finished:
            return
        now = time.monotonic()
        if not self.started:
            waited = now - self.created
            if self._peers_present() or waited > self.params.start_timeout:
                if waited > self.params.start_timeout:
                    unmatched = ", ".join(self._unmatched()) if self.recorder_ready else ""
                    self.get_logger().warn("start timeout: starting with the hunters present"
                                           + ("" if self.recorder_ready else
                                              ", without the recorder") + (
                        f", no recorder matched on {unmatched}" if unmatched else ""))
                self.started = True
                self.started_at = now
                self.pacer.start()  # real time: the first tick a period after the poses
                self.get_logger().info(f"hunt started: {self._hunters_present()} of "
                                       f"{len(self.scenario.robot_names)} hunters present")
                self._open_step()
            return
        poll = self.pacer.poll()
        for name in poll.silenced:
            self.get_logger().warn(f"{name} silent for {self.params.hunter_timeout:g} s: "
                                   "marked inactive, its robot stops")
        if self.pacer.complete():
            self._advance()
        elif poll.resend:
            self._publish_step()

    def _advance_if_complete(self) -> None:
        if self.pacer.complete():
            self._advance()

    def _tick_loop(self) -> None:
        """Real time: have the executor take each tick when it is due, until the hunt is over.

        The tick is a task of the node's executor, which takes it after the messages that
        came before it (the events executor takes its events in the order they came).
        """
        ticks = self.pacer.ticks
        assert ticks is not None
        while not self._stop_ticks.is_set() and not self.finished:
            wait, executor = ticks.wait(), self.executor
            if wait is None or executor is None:  # not started, or in no executor yet
                self._stop_ticks.wait(0.01)
                continue
            if wait > 0.0:
                self._stop_ticks.wait(wait)
                continue
            self._ticked.clear()
            try:
                executor.create_task(self._on_tick)
            except (AttributeError, RuntimeError):  # rclpy's Python executor, shut down
                return
            while not self._ticked.wait(0.01):
                if self._stop_ticks.is_set():
                    return
            ticks.ticked()

    def _on_tick(self) -> None:
        if not self.finished and not self._stop_ticks.is_set():  # not once destroyed
            self._advance()
        self._ticked.set()

    # -- the step -----------------------------------------------------------------------

    def _advance(self) -> None:
        """Close the current step: record it if it is a decision, then take the next."""
        hunt = self.hunt
        if hunt.decision_due and self._decide(self.pacer.answered_decisions()):
            self._finish()
            return
        velocities = self.pacer.velocity_rows()
        hunt.control_step(velocities, self._prey_velocity())
        self._warn_saturated()
        self.velocities = velocities
        self._open_step()

    def _decide(self, reported: dict[str, Reported]) -> bool:
        """Record the decision state with the hunters' decisions; tell whether it ends."""
        self._observe_outages()
        decisions, packs = reported_packs(self.scenario.robot_names, self.hunt.world.positions,
                                          reported, self.hunt.decisions, self.hunt.packs,
                                          len(self.prey))
        return self.hunt.decide(decisions, packs)

    def _observe_outages(self) -> None:
        """Who takes part in this decision: each hunter, and the coordinator's roles.

        The pacer says who takes part in which iteration
        (:meth:`LockstepPacer.robots_presence`, :meth:`LockstepPacer.coordinator_presence`
        and their real-time twins).
        """
        iteration = self.hunt.world.iteration
        robots = self.pacer.robots_presence(iteration)
        if robots is not None:
            took_part, judged = robots
            for name in self.scenario.robot_names:
                self.outages.observe(name, took_part[name], judged)
        coordinator = self.pacer.coordinator_presence(self.roles_heard, iteration)
        if coordinator is not None:
            self.outages.observe("coordinator", *coordinator)

    def _warn_saturated(self) -> None:
        """Warn (throttled) of each robot whose command of this step was beyond its limits."""
        world, robot = self.hunt.world, self.scenario.robot
        if world.last_saturated:
            counts = ", ".join(f"{name} {world.saturated[world.names.index(name)]}"
                               for name in world.last_saturated)
            self.get_logger().warn(
                f"commands beyond the robots' limits (v_max {robot.max_speed:g}, ω_max "
                f"{robot.max_angular_speed:g}, a_max {robot.max_accel:g}) were saturated; "
                f"so far: {counts}",
                throttle_duration_sec=5.0)

    def _prey_velocity(self) -> tuple[float, float] | None:
        if self.target_cmd is None or time.monotonic() - self.target_cmd[2] > \
                self.params.command_timeout:
            return None
        return self.target_cmd[:2]

    # -- outputs ------------------------------------------------------------------------

    def _open_step(self) -> None:
        """Open the new step for the hunters' answers, and publish it (what the team sees)."""
        world = self.hunt.world
        self.seen = self.hunt.observe()
        self.pacer.begin(world.step, world.iteration, self.hunt.decision_due)
        for name in self.pacer.rejoined:
            self.get_logger().info(f"{name} is active again")
        self._publish_step()
        if self.hunt.decision_due:
            for name, position in zip(world.names, world.positions, strict=True):
                self.trails[name].append((float(position[0]), float(position[1])))
            for name, target in zip(self.prey, world.targets, strict=True):
                self.trails[name].append(target)
            self._publish_status()
            self._publish_markers()

    def _publish_step(self) -> None:
        """Every pose of the current step, ``/clock`` and the step (in lockstep: the barrier).

        The poses are the step's observation (:mod:`~wolfhunt_ros.core.sensing`); in real
        time a lost one is not sent, in lockstep the one its receivers keep is.
        """
        world, period = self.hunt.world, self.scenario.control_period
        self.pose_pubs.publish(self.seen, [self.drive.twist_fields(c) for c in world.commands],
                               world.step, period, self.pacer.answers_every_step)
        self.clock_pub.publish(Clock(clock=sim_time_to_msg(world.step, period)))
        self.step_pub.publish(step_to_msg(
            world.step, world.iteration, self.hunt.decision_due, self.pacer.barrier,
            [caught is None for caught in world.caught], period))

    def _captured(self) -> bool:
        """Whether every prey is caught."""
        return all(caught is not None for caught in self.hunt.world.caught)

    def _publish_status(self, aborted: bool = False) -> None:
        self.status_pub.publish(status_to_msg(self.hunt.world, self.hunt.capture,
                                              self.hunt.packs, self.finished,
                                              self.scenario.control_period, aborted))

    def _publish_markers(self) -> None:
        """The scene's markers, while anyone subscribes (volatile: no one else could get them)."""
        if not self.marker_pub.get_subscription_count():
            return
        world, packs = self.hunt.world, self.hunt.packs
        positions = [(float(p[0]), float(p[1])) for p in world.positions]
        roles: dict[str, Role] = {}
        for pack in packs.roles if packs else ():
            roles.update(pack.roles if pack else {})
        self.marker_pub.publish(scene_markers(
            self.scenario, sim_time_to_msg(world.step, self.scenario.control_period), positions,
            roles, world.targets,
            {n: d.virtual_target for n, d in self.hunt.decisions.items()},
            {n: list(t) for n, t in self.trails.items()},
            [t if c is not None else None for t, c in zip(world.targets, world.caught,
                                                          strict=True)], self.rings,
            world.pose_headings))

    def _write_trace(self, line: TraceLine) -> None:
        if self.trace is not None:
            self.trace.write(line)

    def _finish(self) -> None:
        self.finished = True
        self._write_results(complete=True)
        self._publish_status()  # the final status: the other nodes end their runs
        self._publish_markers()
        world = self.hunt.world
        outcome = (f"captured at iteration {world.iteration}" if self._captured()
                   else f"not captured after {world.iteration} iterations")
        elapsed = time.monotonic() - self.started_at
        self.get_logger().info(
            f"hunt over: {outcome}; {world.iteration} iterations in {elapsed:.2f} s "
            f"({world.iteration / max(elapsed, 1e-9):.1f} iterations/s)")
        report = self.pacer.report(world.step)
        if report is not None:
            self.get_logger().info(report)

    def _write_results(self, complete: bool) -> None:
        summary = self.hunt.summary(complete, self.outages.summary(self.hunt.world.iteration),
                                    self.traffic.foreign_publishers(), self.traffic.rejected())
        if self.trace is not None:
            self.trace.close()
        if self.params.summary_path:
            write_json(self.params.summary_path, summary)

    def destroy_node(self) -> None:
        """Write the results as incomplete if the hunt is stopped before it ends."""
        self._stop_ticks.set()
        if self._tick_thread is not None:
            self._tick_thread.join(timeout=5.0)
        if not self.finished:
            self.get_logger().warn("stopped before the hunt ended: results marked incomplete")
            self._write_results(complete=False)
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Console entry point ``world``."""
    return run_node(WorldNode, args, "world")


if __name__ == "__main__":
    sys.exit(main())
