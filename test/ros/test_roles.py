"""Roles in the graph: every hunter acts on the current assignment, or safely on none."""

from __future__ import annotations

import math

import numpy as np
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterCommand, RoleArray, RoleAssignment, WorldState
from wolfhunt_ros.convert import StateSnapshot, world_state_msg
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.graph import build_graph
from wolfhunt_ros.nodes.hunter import HunterNode
from wolfhunt_ros.ros_common import LATCHED_QOS, STREAM_QOS
from wolfhunt_ros.topics import ROLES_TOPIC, STATE_TOPIC

WAIT_SEC = 120.0


def test_every_hunter_acts_on_the_roles_of_the_same_iteration(ros_context, ros_node):
    config = str(default_scenario_path())
    scenario = load_scenario(config)
    graph = build_graph(ros_context, config, seed=2)
    probe = ros_node("probe")
    roles: dict[int, RoleArray] = {}
    commands: list[HunterCommand] = []
    probe.create_subscription(RoleArray, ROLES_TOPIC, lambda m: roles.__setitem__(
        m.iteration, m), LATCHED_QOS)
    for name in scenario.robot_names:
        probe.create_subscription(HunterCommand, f"/{name}/command", commands.append,
                                  STREAM_QOS)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        graph.add_to(executor)
        executor.add_node(probe)
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC)
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    k = scenario.steps_per_iteration
    decisions = [c for c in commands if c.step % k == 0]
    leaders = [roles[i].leader for i in sorted(roles)]
    assert len(set(leaders)) > 1, "seed 2 was chosen for a run with a change of leader"
    assert decisions
    for command in decisions:
        assignment = {a.robot: a.role for a in roles[command.step // k].assignments}
        assert command.role == assignment[command.robot], (
            f"{command.robot} acted as {command.role} at step {command.step}, "
            f"assigned {assignment[command.robot]}")


def test_a_hunter_without_roles_holds_its_position(ros_context, ros_node):
    scenario = load_scenario(default_scenario_path())
    hunter = HunterNode(context=ros_context, namespace="robot_1", parameter_overrides=[
        Parameter("roles_timeout", value=0.2)])
    probe = ros_node("probe")
    answers: list[HunterCommand] = []
    probe.create_subscription(HunterCommand, "/robot_1/command", answers.append, STREAM_QOS)
    state_pub = probe.create_publisher(WorldState, STATE_TOPIC, STREAM_QOS)
    positions = np.array([r.start for r in scenario.robots])
    state = world_state_msg(StateSnapshot(0, 0, True, scenario.robot_names, positions,
                                          (True,) * 4, scenario.target.start, False),
                            scenario.control_period)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        executor.add_node(hunter)
        executor.add_node(probe)
        assert spin_until(executor, lambda: state_pub.get_subscription_count() > 0, WAIT_SEC)
        state_pub.publish(state)
        assert spin_until(executor, lambda: bool(answers), WAIT_SEC), "the hunter never answered"
    finally:
        executor.shutdown(timeout_sec=5.0)
        hunter.destroy_node()
    answer = answers[0]
    assert answer.step == 0
    assert answer.role == RoleAssignment.FOLLOWER
    start = scenario.robots[0].start
    assert (answer.virtual_target.x, answer.virtual_target.y) == start
    # robot_1 starts far from every obstacle and robot: holding means standing still.
    assert math.hypot(answer.cmd_vel.linear.x, answer.cmd_vel.linear.y) == 0.0
