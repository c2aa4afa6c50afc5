"""Roles in the graph: every hunter acts on the current assignment, or safely on none."""

from __future__ import annotations

import math

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterDecision, RoleArray, RoleAssignment, Step
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.graph.convert import odometry_to_msg, step_to_msg
from wolfhunt_ros.graph.support import COMMAND_QOS, DECISION_QOS, LATCHED_QOS, STREAM_QOS
from wolfhunt_ros.graph.topics import (
    PREY_ODOM,
    ROBOT_ODOM,
    ROLES,
    STEP,
    brain_params,
    hunter_remaps,
)
from wolfhunt_ros.nodes.hunter import HunterNode
from wolfhunt_ros.nodes.inprocess import build_graph

WAIT_SEC = 120.0


def test_every_hunter_acts_on_the_roles_of_the_same_iteration(ros_context, ros_node):
    config = str(default_scenario_path())
    scenario = load_scenario(config)
    graph = build_graph(ros_context, config, seed=2)
    probe = ros_node("probe")
    roles: dict[int, RoleArray] = {}
    decisions: list[HunterDecision] = []
    probe.create_subscription(RoleArray, ROLES.name, lambda m: roles.__setitem__(
        m.iteration, m), LATCHED_QOS)
    for name in scenario.robot_names:
        probe.create_subscription(HunterDecision, f"/{name}/decision", decisions.append,
                                  DECISION_QOS)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        graph.add_to(executor)
        executor.add_node(probe)
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC)
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    leaders = [roles[i].leader for i in sorted(roles)]
    assert len(set(leaders)) > 1, "seed 2 was chosen for a run with a change of leader"
    # The probe is no recorder (the world does not wait for it): it may miss the first
    # messages, and a latched topic keeps only the newest. Every decision whose iteration's
    # roles it heard must carry them.
    checked = [d for d in decisions if d.iteration in roles]
    assert len({d.iteration for d in checked}) >= len(roles) // 2
    for decision in checked:
        assignment = {a.robot: a.role for a in roles[decision.iteration].assignments}
        assert decision.role == assignment[decision.robot], (
            f"{decision.robot} acted as {decision.role} at iteration {decision.iteration}, "
            f"assigned {assignment[decision.robot]}")


def test_a_hunter_without_roles_holds_its_position(ros_context, ros_node):
    scenario = load_scenario(default_scenario_path())
    params = {**brain_params(lockstep=True), "roles_timeout": 0.2}
    hunter = HunterNode(context=ros_context, namespace="robot_1", parameter_overrides=[
        Parameter(name, value=value) for name, value in params.items()],
        cli_args=["--ros-args", "-r", *hunter_remaps(lockstep=True)])
    probe = ros_node("probe")  # the world of one step: every pose, then the barrier
    decisions: list[HunterDecision] = []
    commands: list[Twist] = []
    probe.create_subscription(HunterDecision, "/robot_1/decision", decisions.append,
                              STREAM_QOS)
    probe.create_subscription(Twist, "/robot_1/cmd_vel", commands.append, COMMAND_QOS)
    odom = {name: probe.create_publisher(Odometry, ROBOT_ODOM.of(name),
                                         STREAM_QOS) for name in scenario.robot_names}
    target = probe.create_publisher(Odometry, PREY_ODOM.of_prey(0), STREAM_QOS)
    barrier = probe.create_publisher(Step, STEP.name, STREAM_QOS)
    publishers = [*odom.values(), target, barrier]
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        executor.add_node(hunter)
        executor.add_node(probe)
        assert spin_until(executor, lambda: all(p.get_subscription_count() > 0
                                                for p in publishers), WAIT_SEC)
        period = scenario.control_period
        for robot in scenario.robots:
            odom[robot.name].publish(odometry_to_msg(robot.start, (0.0, 0.0, 0.0), 0, period, "b"))
        target.publish(odometry_to_msg(scenario.target.start, (0.0, 0.0, 0.0), 0, period, "t"))
        barrier.publish(step_to_msg(0, 0, True, ["robot_1"], [True], period))
        assert spin_until(executor, lambda: bool(decisions and commands), WAIT_SEC), \
            "the hunter never answered"
    finally:
        executor.shutdown(timeout_sec=5.0)
        hunter.destroy_node()
    decision = decisions[0]
    assert decision.iteration == 0
    assert decision.role == RoleAssignment.FOLLOWER
    start = scenario.robots[0].start
    assert (decision.virtual_target.x, decision.virtual_target.y) == start
    # robot_1 starts far from every obstacle and robot: holding means standing still.
    assert math.hypot(commands[0].linear.x, commands[0].linear.y) == 0.0
