"""Hostile and mistaken traffic: forgeries, malformed messages and who else is talking.

Forgeries leave the hunt going, malformed messages change nothing, and every other
publisher is named (issue 29).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable

import yaml
from geometry_msgs.msg import Pose, Twist
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, RoleAssignment, Step
from wolfhunt_ros.core.config import default_scenario_path, load_scenario, scenario_to_dict
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.graph.convert import point_to_msg, step_to_msg
from wolfhunt_ros.graph.support import COMMAND_QOS, DECISION_QOS, LATCHED_QOS, STREAM_QOS
from wolfhunt_ros.graph.topics import (
    PREY_ODOM,
    PREY_POSE,
    REJECTIONS,
    ROBOT_CMD_VEL,
    ROBOT_DECISION,
    ROBOT_ODOM,
    ROBOT_POSE,
    ROLES,
    STATUS,
    STEP,
    brain_params,
    hunter_remap_args,
)
from wolfhunt_ros.graph.validate import step_problem
from wolfhunt_ros.graph.watch import FOREIGN_ABORT
from wolfhunt_ros.nodes.coordinator import CoordinatorNode
from wolfhunt_ros.nodes.hunter import HunterNode
from wolfhunt_ros.nodes.inprocess import build_graph

WAIT_SEC = 300.0
SEED = 1
PAPER = load_scenario(default_scenario_path())
NAMES = PAPER.robot_names


def hunt_with(context, tmp_path, forger: Callable[[Node, Step], None], config=None,
              **world_params):
    """A lockstep hunt; ``forger(node, step)`` runs on each of the world's steps."""
    trace, summary = tmp_path / "trace.jsonl", tmp_path / "summary.json"
    graph = build_graph(context, str(config or default_scenario_path()), SEED,
                        {"trace_path": str(trace), "summary_path": str(summary),
                         **world_params})
    executor = SingleThreadedExecutor(context=context)
    node = Node("forger", context=context)
    heard: set[int] = set()

    def on_step(msg: Step) -> None:
        # Each of the world's steps once: not the forger's own, which it hears too.
        if msg.step not in heard and msg.active and step_problem(msg, PAPER) is None:
            heard.add(msg.step)
            forger(node, msg)
    node.create_subscription(Step, STEP.name, on_step, STREAM_QOS)
    try:
        graph.add_to(executor)
        executor.add_node(node)
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC), "the hunt stalled"
        coordinator, hunters = graph.coordinator, graph.hunters
        # Every node ends its run (on the status it confirms, or on the world's silence).
        assert spin_until(executor, lambda: coordinator.finished
                          and all(h.finished for h in hunters), WAIT_SEC)
        code = graph.world.exit_code
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
        node.destroy_node()
    return read_jsonl(trace), yaml.safe_load(summary.read_text()), code


def publisher(node: Node, msg_type, topic: str, qos):
    """The forger's publisher on ``topic`` (made once)."""
    key = f"_pub_{topic}"
    if not hasattr(node, key):
        setattr(node, key, node.create_publisher(msg_type, topic, qos))
    return getattr(node, key)


def forged(step: Step) -> tuple[HuntStatus, RoleArray, Step]:
    """Well-formed forgeries: a capture, robot_4 leading, and the next step naming nobody."""
    status = HuntStatus(state=HuntStatus.CAPTURED, iteration=step.iteration, captured=True,
                        capture_iteration=step.iteration,
                        prey_capture_iteration=[step.iteration],
                        prey_positions=[point_to_msg((10.0, 10.0))])
    roles = RoleArray(iteration=step.iteration, leader="robot_4", packs=1, assignments=[
        RoleAssignment(robot=name, role=0 if name == "robot_4" else 1) for name in NAMES])
    per_iteration = PAPER.steps_per_iteration
    nobody = step_to_msg(step.step + 1, (step.step + 1) // per_iteration,
                         (step.step + 1) % per_iteration == 0, [], [True], 0.1)
    return status, roles, nobody


def test_forged_status_roles_and_steps_leave_the_hunt_going_and_are_named(ros_context,
                                                                         tmp_path):
    def forge(node: Node, step: Step) -> None:
        if step.decision and 1 <= step.iteration <= 6:
            status, roles, nobody = forged(step)
            publisher(node, HuntStatus, STATUS.name, LATCHED_QOS).publish(status)
            publisher(node, RoleArray, ROLES.name, LATCHED_QOS).publish(roles)
            publisher(node, Step, STEP.name, STREAM_QOS).publish(nobody)

    trace, summary, code = hunt_with(ros_context, tmp_path, forge)
    clean = run(PAPER, SEED)
    assert clean.summary["captured"]
    # The forged capture stopped no one: the hunt went on to a capture of its own.
    assert summary["captured"] and summary["complete"] and code == 0
    assert summary["iterations"] <= PAPER.max_iterations
    assert len(trace) == summary["iterations"] + 1
    assert summary["collisions"] == 0
    forgers = {(f["topic"], f["node"], f["namespace"]) for f in summary["foreign_publishers"]}
    assert forgers == {(topic, "forger", "/") for topic in (STATUS.name, ROLES.name, STEP.name)}


def test_a_foreign_publisher_under_abort_ends_the_run_with_exit_code_1(ros_context,
                                                                       tmp_path):
    data = scenario_to_dict(PAPER)
    data["graph"] = {"foreign_publishers": "abort"}
    config = tmp_path / "abort.yaml"
    config.write_text(yaml.safe_dump(data))

    def intrude(node: Node, step: Step) -> None:
        if step.iteration == 2:
            stop = Twist()
            publisher(node, Twist, ROBOT_CMD_VEL.of("robot_1"), COMMAND_QOS).publish(stop)

    trace, summary, code = hunt_with(ros_context, tmp_path, intrude, config)
    assert code == 1
    assert not summary["complete"] and not summary["captured"]
    assert {"topic": "/robot_1/cmd_vel", "node": "forger", "namespace": "/"} \
        in summary["foreign_publishers"]


def test_against_another_world_its_node_is_its_own_and_abort_writes_the_end(ros_context,
                                                                            tmp_path):
    """``run_demo.sh --no-world``: the other world may have any name; a forger may not."""
    data = scenario_to_dict(PAPER)
    data["graph"] = {"foreign_publishers": "abort"}
    config, end = tmp_path / "abort.yaml", tmp_path / "end.json"
    config.write_text(yaml.safe_dump(data))
    coordinator = CoordinatorNode(context=ros_context, parameter_overrides=[
        Parameter("config", value=str(config)), Parameter("mode", value="realtime"),
        Parameter("end_path", value=str(end))])
    other_world = Node("other_world", context=ros_context)
    forger = Node("forger", context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        for topic in (*(ROBOT_POSE.of(n) for n in NAMES), PREY_POSE.of_prey(0)):
            other_world.create_publisher(Pose, topic, STREAM_QOS)
        forger.create_publisher(Twist, ROBOT_CMD_VEL.of("robot_1"), COMMAND_QOS)
        for node in (coordinator, other_world, forger):
            executor.add_node(node)
        assert spin_until(executor, end.is_file, WAIT_SEC), "no end.json"
    finally:
        executor.shutdown()
        for node in (coordinator, other_world, forger):
            node.destroy_node()
    written = json.loads(end.read_text())
    assert written["state"] == "aborted" and written["caught"] == [False]
    assert written["how"] == f"{FOREIGN_ABORT}: /forger publishes on /robot_1/cmd_vel"
    assert coordinator.exit_code == 1
    assert [f.node for f in coordinator.traffic.watch.foreign] == ["forger"]
    assert ROBOT_POSE.of("robot_1") not in coordinator.traffic.watch.expected


NAN = math.nan
BURST = 100


def malformed(step: Step) -> list[tuple[type, str, object, object]]:
    """Malformed messages of every type on every topic the nodes subscribe to."""
    k = step.step
    bad_pose = (NAN, 1.0) if k % 3 == 0 else ((1e300, 5.0) if k % 3 == 1 else (-5.0, 3.0))
    odometry = Odometry()
    odometry.header.stamp.sec, odometry.header.stamp.nanosec = divmod(k * 100_000_000,
                                                                      1_000_000_000)
    odometry.pose.pose.position.x, odometry.pose.pose.position.y = bad_pose
    odometry.pose.pose.orientation.w = 1.0
    twist = Twist()
    twist.linear.x = math.inf if k % 2 else NAN
    decision = HunterDecision(robot="robot_9" if k % 2 else "robot_1", role=9)
    decision.virtual_target.x = NAN
    per_iteration = PAPER.steps_per_iteration
    steps = [
        step_to_msg(k + 1, (k + 1) // per_iteration + 1, False, list(NAMES), [True], 0.1),
        step_to_msg(k + 1, (k + 1) // per_iteration, True, list(NAMES), [True], 0.1)
        if (k + 1) % per_iteration else step_to_msg(k + 1, (k + 1) // per_iteration, False,
                                                     list(NAMES), [True], 0.1),
        step_to_msg(k, step.iteration, step.decision, ["robot_1", "robot_9"], [True], 0.1),
        step_to_msg(k, step.iteration, step.decision, list(NAMES), [True, True], 0.1),
        step_to_msg(k, step.iteration, step.decision, None, [True], 0.1),
        step,  # a duplicate of the world's own
    ]
    roles = [
        RoleArray(iteration=step.iteration, leader="robot_9", packs=1,
                  assignments=[RoleAssignment(robot="robot_9", role=0)]),
        RoleArray(iteration=step.iteration, leader="robot_1", packs=1, assignments=[]),
        RoleArray(iteration=step.iteration, leader="robot_1", packs=0, prey=3,
                  assignments=[RoleAssignment(robot="robot_1", role=0)]),
        RoleArray(iteration=step.iteration + 50, leader="robot_1", packs=1,
                  assignments=[RoleAssignment(robot="robot_1", role=0)]),
    ]
    status = [HuntStatus(state=9, prey_capture_iteration=[-1],
                         prey_positions=[point_to_msg((1.0, 1.0))]),
              HuntStatus(state=HuntStatus.CAPTURED, prey_capture_iteration=[],
                         prey_positions=[]),
              HuntStatus(state=HuntStatus.CAPTURED, prey_capture_iteration=[3],
                         prey_positions=[point_to_msg((NAN, 1.0))])]
    out = [(Odometry, ROBOT_ODOM.of(name), odometry, STREAM_QOS) for name in NAMES]
    out += [(Odometry, PREY_ODOM.of_prey(0), odometry, STREAM_QOS)]
    out += [(Twist, ROBOT_CMD_VEL.of(name), twist, COMMAND_QOS) for name in NAMES]
    out += [(HunterDecision, ROBOT_DECISION.of("robot_1"), decision, DECISION_QOS)]
    out += [(Step, STEP.name, s, STREAM_QOS) for s in steps]
    out += [(RoleArray, ROLES.name, r, LATCHED_QOS) for r in roles]
    out += [(HuntStatus, STATUS.name, s, LATCHED_QOS) for s in status]
    out += [(String, REJECTIONS.name, String(data=data), LATCHED_QOS)
            for data in ("not json", '{"node": 3}')]
    return out


def test_malformed_messages_change_nothing_of_the_lockstep_hunt(ros_context, tmp_path):
    # Every malformed message at every fourth step; and at iteration 2 a burst at 1 kHz:
    # a timer of 1 ms that sends one message on each topic at each of its BURST ticks.
    sent = []
    burst: dict[str, object] = {"ticks": 0}

    def send(node: Node, messages: list[tuple[type, str, object, object]]) -> None:
        for msg_type, topic, msg, qos in messages:
            publisher(node, msg_type, topic, qos).publish(msg)
            sent.append(topic)

    def tick(node: Node) -> None:
        messages = malformed(burst["step"])
        count = burst["ticks"] = burst["ticks"] + 1
        for topic in sorted({topic for _, topic, _, _ in messages}):
            mine = [m for m in messages if m[1] == topic]
            send(node, [mine[count % len(mine)]])
        if count == BURST:
            burst["timer"].cancel()

    def fuzz(node: Node, step: Step) -> None:
        burst["step"] = step
        if step.iteration == 2 and "timer" not in burst:
            burst["timer"] = node.create_timer(0.001, lambda: tick(node))
        if step.step % 4 == 0:
            send(node, malformed(step))

    trace, summary, code = hunt_with(ros_context, tmp_path, fuzz)
    clean = run(PAPER, SEED)
    assert burst["ticks"] == BURST
    assert trace == clean.trace  # bit for bit
    graph_only = ("foreign_publishers", "rejected")
    assert {k: v for k, v in summary.items() if k not in graph_only} == \
        {k: v for k, v in clean.summary.items() if k not in graph_only}
    assert code == 0
    rejected = {(r["node"], r["topic"]) for r in summary["rejected"]}
    for node in ("/world", "/coordinator", "/robot_1/hunter"):
        assert any(who == node for who, _ in rejected), f"{node} reported no rejection"
    assert ("/world", "/robot_1/cmd_vel") in rejected
    assert ("/robot_2/hunter", STATUS.name) in rejected
    # Everyone may report rejections: that topic is not watched.
    assert {f["topic"] for f in summary["foreign_publishers"]} == set(sent) - {REJECTIONS.name}


def test_a_second_hunter_for_one_robot_is_named(ros_context, tmp_path):
    graph = build_graph(ros_context, str(default_scenario_path()), SEED,
                        {"summary_path": str(tmp_path / "summary.json")})
    twin = HunterNode(context=ros_context, namespace="robot_1", parameter_overrides=[
        Parameter(name, value=value) for name, value in
        {"config": str(default_scenario_path()), "seed": SEED, **brain_params(True)}.items()],
        cli_args=["--ros-args", *hunter_remap_args(True)])
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        graph.add_to(executor)
        executor.add_node(twin)
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC), "the hunt stalled"
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
        twin.destroy_node()
    summary = yaml.safe_load((tmp_path / "summary.json").read_text())
    named = {(f["topic"], f["node"], f["namespace"]) for f in summary["foreign_publishers"]}
    assert named == {(topic, "hunter", "/robot_1")
                     for topic in (ROBOT_CMD_VEL.of("robot_1"), ROBOT_DECISION.of("robot_1"))}


def test_a_forged_capture_in_real_time_stops_no_one(ros_context, tmp_path):
    # As in the trial of issue 29: another node claims a capture during a real-time hunt.
    graph = build_graph(ros_context, str(default_scenario_path()), SEED,
                        {"mode": "realtime", "summary_path": str(tmp_path / "summary.json")})
    node = Node("forger", context=ros_context)
    pub = node.create_publisher(HuntStatus, STATUS.name, LATCHED_QOS)
    claims = []

    def forge() -> None:
        if graph.world.started and not graph.world.finished:
            claims.append(graph.world.hunt.world.iteration)
            pub.publish(forged(Step(iteration=graph.world.hunt.world.iteration))[0])
    node.create_timer(1.0, forge)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        graph.add_to(executor)
        executor.add_node(node)
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC), "the hunt stalled"
        assert spin_until(executor, lambda: all(h.finished for h in graph.hunters), WAIT_SEC)
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
        node.destroy_node()
    summary = yaml.safe_load((tmp_path / "summary.json").read_text())
    assert claims, "no forged status was sent"
    # The hunters went on after the first forged capture, to a capture of their own.
    assert summary["captured"] and summary["capture_iteration"] > claims[0]
    assert summary["collisions"] == 0
    assert {"topic": STATUS.name, "node": "forger", "namespace": "/"} \
        in summary["foreign_publishers"]
    rejected = {r["node"] for r in summary["rejected"] if r["topic"] == STATUS.name}
    assert rejected == {f"/{name}/hunter" for name in NAMES} | {"/coordinator"}
