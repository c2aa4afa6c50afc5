"""Failing nodes: each node of a hunt killed (SIGKILL) mid-hunt as a separate process.

The graph runs as ``run_demo.sh`` runs it (one process a node, lockstep) on the test's own
ROS domain; the test watches it from a node of its own. Every wait is bounded.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
from pathlib import Path

import pytest
from geometry_msgs.msg import Pose, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, Step
from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.graph.support import CLOCK_QOS, COMMAND_QOS, LATCHED_QOS, STREAM_QOS
from wolfhunt_ros.graph.topics import (
    CLOCK,
    MARKERS,
    PREY_ODOM,
    PREY_POSE,
    RECORDER_READY,
    ROBOT_CMD_VEL,
    ROBOT_DECISION,
    ROBOT_ODOM,
    ROBOT_POSE,
    ROLES,
    SCENARIO,
    STATUS,
    STEP,
    brain_args,
    hunter_remap_args,
)
from wolfhunt_ros.launch.demo import DEFAULT_ENV
from wolfhunt_ros.launch.supervisor import Supervisor

WAIT_SEC = 120.0
ROBOTS = ("robot_1", "robot_2", "robot_3", "robot_4")
#: A hunt that cannot end by itself (nobody gets within a capture radius of 1 cm).
ENDLESS = "capture: {radius: 0.01}\nmax_iterations: 100000\n"
WATCHER = "watcher"


class Watcher:
    """The test's view of a running graph: steps, role assignments, decisions, commands."""

    def __init__(self, node) -> None:
        self.steps: list[Step] = []
        self.roles: list[RoleArray] = []
        self.answers: dict[int, dict[str, int]] = {}  # iteration -> robot -> its role
        self.cmd_vel: dict[str, list[Twist]] = {r: [] for r in ROBOTS}
        subs = [node.create_subscription(Step, STEP.name, self.steps.append, STREAM_QOS),
                node.create_subscription(RoleArray, ROLES.name, self.roles.append,
                                         LATCHED_QOS)]
        for r in ROBOTS:
            subs.append(node.create_subscription(HunterDecision, ROBOT_DECISION.of(r),
                                                 self._decision, STREAM_QOS))
            subs.append(node.create_subscription(Twist, ROBOT_CMD_VEL.of(r),
                                                 self.cmd_vel[r].append, COMMAND_QOS))
        # Like a recorder, it hears every topic of the world, and tells the world
        # (wait_for_recorder:=watcher) when it does.
        for topic, msg_type, qos in [
                *((topic.of(r), t, STREAM_QOS) for r in ROBOTS
                  for topic, t in ((ROBOT_POSE, Pose), (ROBOT_ODOM, Odometry))),
                (PREY_POSE.of_prey(0), Pose, STREAM_QOS), (PREY_ODOM.of_prey(0), Odometry,
                                                           STREAM_QOS),
                (CLOCK.name, Clock, CLOCK_QOS), (STATUS.name, HuntStatus, LATCHED_QOS),
                (MARKERS.name, MarkerArray, STREAM_QOS), (SCENARIO.name, String, LATCHED_QOS)]:
            subs.append(node.create_subscription(msg_type, topic, lambda msg: None, qos))
        ready = node.create_publisher(String, RECORDER_READY.name, LATCHED_QOS)

        def announce() -> None:
            if all(sub.get_publisher_count() > 0 for sub in subs):
                ready.publish(String(data=WATCHER))
                timer.cancel()

        timer = node.create_timer(0.05, announce)

    def _decision(self, msg: HunterDecision) -> None:
        self.answers.setdefault(msg.iteration, {})[msg.robot] = msg.role

    @property
    def iteration(self) -> int:
        return self.steps[-1].iteration if self.steps else -1

    def active(self, robot: str) -> bool | None:
        if not self.steps:
            return None
        return robot in self.steps[-1].active


class Graph:
    """A hunt's nodes as processes, and the test's watcher of it."""

    def __init__(self, tmp_path: Path, ros_context, ros_node, executor,
                 endless: bool = True, mode: str = "lockstep") -> None:
        config = tmp_path / "scenario.yaml"
        shutil.copy(default_scenario_path(), config)
        if endless:
            config.write_text(config.read_text().replace("max_iterations: 200\n", "") + ENDLESS)
        self.summary = tmp_path / "summary.json"
        env = {**DEFAULT_ENV, **os.environ, "ROS_DOMAIN_ID": str(ros_context.get_domain_id()),
               "ROS_LOG_DIR": str(tmp_path / "ros")}
        self.logs = tmp_path / "logs"
        self.logs.mkdir()
        self.supervisor = Supervisor(self.logs, env)
        self.common = ["--ros-args", "-p", f"config:={config}"]
        lockstep = mode == "lockstep"
        self.mode = ["-p", f"mode:={mode}"]
        self.brains = [*self.common, *brain_args(lockstep)]
        self.remaps = hunter_remap_args(lockstep)
        self.executor = executor
        node = ros_node("watcher")
        self.watcher = Watcher(node)
        executor.add_node(node)

    def start(self, label: str) -> None:
        """Start ``world``, ``coordinator`` or a robot's hunter (``robot_1``, ``robot_1:2``)."""
        node = label.split(":")[0]
        if node in ROBOTS:
            self.supervisor.start(label, "wolfhunt_ros.nodes.hunter",
                                  [*self.brains, "-r", f"__ns:=/{node}", *self.remaps])
        elif node == "world":
            self.supervisor.start(label, "wolfhunt_ros.nodes.world", [
                *self.common, *self.mode, "-p", f"summary_path:={self.summary}",
                "-p", f"wait_for_recorder:={WATCHER}"])
        else:
            self.supervisor.start(label, f"wolfhunt_ros.nodes.{node}", self.brains)

    def kill(self, label: str) -> None:
        """SIGKILL a node's process."""
        os.killpg(self.supervisor.procs[label].pid, signal.SIGKILL)
        self.supervisor.procs[label].wait(timeout=WAIT_SEC)

    def spin(self, predicate, what: str) -> None:
        """Spin the watcher until ``predicate()`` holds; fail after WAIT_SEC, with the logs."""
        if not spin_until(self.executor, predicate, WAIT_SEC):
            tails = "\n".join(f"--- {log.name} ---\n{log.read_text(errors='replace')[-3000:]}"
                              for log in sorted(self.logs.glob("*.log")))
            pytest.fail(f"timed out waiting for {what}; the nodes' logs end:\n{tails}")
        failed = [label for label in self.supervisor.ended()
                  if self.supervisor.procs[label].returncode not in (0, -signal.SIGKILL)]
        assert not failed, f"{failed} failed; logs in {self.logs}"

    def watch(self, seconds: float) -> None:
        """Spin the watcher for ``seconds``, to see what else comes."""
        spin_until(self.executor, lambda: False, seconds)


@pytest.fixture
def graph(tmp_path, ros_context, ros_node, ros_executor):
    """A running, endless hunt (past its second iteration) of processes, stopped after."""
    g = Graph(tmp_path, ros_context, ros_node, ros_executor)
    try:
        for label in ("world", "coordinator", *ROBOTS):
            g.start(label)
        g.spin(lambda: g.watcher.iteration >= 2, "the hunt to start")
        yield g
    finally:
        killed = g.supervisor.stop_all()
        assert killed == [], f"{killed} did not stop on SIGINT/SIGTERM"


def test_a_killed_hunter_is_left_behind_and_rejoins_when_restarted(graph):
    w = graph.watcher
    graph.kill("robot_1")
    graph.spin(lambda: w.active("robot_1") is False, "robot_1 to be marked inactive")
    inactive_at = w.iteration
    graph.spin(lambda: w.roles[-1].iteration > inactive_at, "roles without robot_1")
    assert "robot_1" not in {a.robot for a in w.roles[-1].assignments}
    assert w.roles[-1].leader != "robot_1"
    graph.spin(lambda: w.iteration >= inactive_at + 3, "the hunt to go on with three robots")

    graph.start("robot_1:restarted")
    graph.spin(lambda: w.active("robot_1") is True, "robot_1 to answer again")
    rejoined_at = w.iteration
    graph.spin(lambda: w.roles[-1].iteration > rejoined_at, "roles with robot_1 again")
    assert "robot_1" in {a.robot for a in w.roles[-1].assignments}


def test_three_hunters_left_still_capture(tmp_path, ros_context, ros_node, ros_executor):
    graph = Graph(tmp_path, ros_context, ros_node, ros_executor, endless=False)
    try:
        for label in ("world", "coordinator", *ROBOTS):
            graph.start(label)
        graph.spin(lambda: graph.watcher.iteration >= 1, "the hunt to start")
        graph.kill("robot_1")
        graph.spin(lambda: graph.supervisor.procs["world"].poll() is not None,
                   "the hunt to end")
    finally:
        graph.supervisor.stop_all()
    summary = json.loads(graph.summary.read_text())
    assert summary["complete"] and summary["captured"], summary
    # robot_1 was out from some iteration to the end; the others caught the prey without
    # it (its body, standing where it stopped, may still be one of those around the prey)
    outage = next(o for o in summary["outages"] if o["node"] == "robot_1")
    assert outage["to_iteration"] is None
    assert outage["from_iteration"] <= summary["capture_iteration"]


def test_hunters_keep_their_roles_without_the_coordinator_then_follow_new_ones(graph):
    w = graph.watcher
    graph.kill("coordinator")

    def kept(at_least: int) -> list[dict[str, int]]:
        """The complete decisions after the newest roles heard and the iteration after.

        None until there are ``at_least`` of them.
        """
        newest = max((roles.iteration for roles in w.roles), default=-1)
        after = [answers for iteration, answers in sorted(w.answers.items())
                 if iteration > newest + 1 and len(answers) == len(ROBOTS)]
        return after if len(after) >= at_least else []

    # The watcher may lag behind the graph (by many iterations on a busy machine), so the
    # waits count the hunters' decisions past the newest roles it has heard, not steps:
    # without a coordinator, each of those is a hunter's roles_timeout after the last.
    graph.spin(lambda: kept(3), "decisions of the hunt going on without roles")
    heard = max(roles.iteration for roles in w.roles)
    graph.spin(lambda: kept(6), "more decisions without roles")
    last = max(w.roles, key=lambda roles: roles.iteration)
    assert last.iteration == heard  # nobody assigned roles meanwhile
    # Each hunter keeps the last roles it had, iteration after iteration.
    after = kept(6)
    assert all(answers == after[0] for answers in after), after

    graph.start("coordinator:restarted")

    def followed() -> bool:
        """Some new assignment that every hunter's decision of its iteration carries."""
        return any(w.answers.get(roles.iteration) == {a.robot: a.role
                                                      for a in roles.assignments}
                   for roles in w.roles if roles.iteration > last.iteration)

    graph.spin(followed, "the hunters to follow the restarted coordinator's roles")


def test_hunters_command_a_stop_when_the_world_is_gone(tmp_path, ros_context, ros_node,
                                                       ros_executor):
    # In real time: in lockstep a hunter only ever answers the world's steps.
    graph = Graph(tmp_path, ros_context, ros_node, ros_executor, mode="realtime")
    w = graph.watcher
    try:
        for label in ("world", "coordinator", *ROBOTS):
            graph.start(label)
        graph.spin(lambda: all(w.cmd_vel[r] and w.cmd_vel[r][-1] != Twist() for r in ROBOTS),
                   "every robot to move")
        graph.kill("world")
        graph.spin(lambda: all(w.cmd_vel[r][-1] == Twist() for r in ROBOTS),
                   "every hunter to command a stop")
        counts = {r: len(w.cmd_vel[r]) for r in ROBOTS}
        graph.watch(2.0)  # twice the pose timeout: the stop stays their last command
        assert {r: len(w.cmd_vel[r]) for r in ROBOTS} == counts
    finally:
        killed = graph.supervisor.stop_all()
        assert killed == [], f"{killed} did not stop on SIGINT/SIGTERM"
