"""Bad messages: each receiving node rejects them with a warning, and the graph goes on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import Twist

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterCommand, RoleArray, RoleAssignment, WorldState
from wolfhunt_ros.convert import (
    StateSnapshot,
    command_problem,
    pose_from_point,
    roles_problem,
    state_problem,
    twist_problem,
    world_state_msg,
)
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.graph import build_graph
from wolfhunt_ros.nodes.hunter import HunterNode
from wolfhunt_ros.ros_common import STREAM_QOS
from wolfhunt_ros.topics import STATE_TOPIC, robot_topic

WAIT_SEC = 120.0
PAPER = load_scenario(default_scenario_path())
NAMES = PAPER.robot_names


def state(step: int = 1, positions=None, target=(9.0, 11.5), decision=False) -> WorldState:
    positions = positions or [r.start for r in PAPER.robots]
    snapshot = StateSnapshot(step=step, iteration=0, decision=decision, names=NAMES,
                             positions=np.array(positions, dtype=float),
                             active=(True,) * len(NAMES), target=target, finished=False)
    return world_state_msg(snapshot, PAPER.control_period)


def with_pose(msg: WorldState, index: int, point) -> WorldState:
    msg.robot_poses[index] = pose_from_point(point)
    return msg


@pytest.mark.parametrize(("msg", "words"), [
    (with_pose(state(), 2, (math.nan, 1.0)), "robot_poses[2] (nan, 1.0) is not finite"),
    (state(target=(1.0, math.inf)), "target_pose (1.0, inf) is not finite"),
    (with_pose(state(), 0, (25.0, 3.0)), "robot_poses[0] (25.0, 3.0) is outside the workspace"),
    (with_pose(state(), 1, (5.0, -1e-3)), "robot_poses[1] (5.0, -0.001) is outside"),
])
def test_bad_states_are_named(msg, words):
    assert words in state_problem(msg, PAPER)


def test_a_state_of_other_robots_or_uneven_fields_is_rejected():
    other = state()
    other.robot_names = ["a", "b", "c", "d"]
    assert "are not this scenario's" in state_problem(other, PAPER)
    uneven = state()
    uneven.robot_active = [True]
    assert "4 poses and 1 active flags for 4 robots" in state_problem(uneven, PAPER)


def test_good_messages_pass():
    edge = with_pose(state(), 0, (20.0, 0.0))  # on the wall is inside
    assert state_problem(edge, PAPER) is None
    assert command_problem(HunterCommand(robot="robot_1", role=2, behaviour=3)) is None


def test_bad_commands_are_named():
    nan = HunterCommand(robot="robot_1")
    nan.cmd_vel.linear.y = math.nan
    assert command_problem(nan) == "cmd_vel (0.0, nan) is not finite"
    far = HunterCommand(robot="robot_1")
    far.virtual_target.x = -math.inf
    assert command_problem(far) == "virtual_target (-inf, 0.0) is not finite"
    role = HunterCommand(robot="robot_1", role=7)
    assert command_problem(role) == ("role 7 is none of 0 (leader), 1 (follower), "
                                     "2 (antagonist)")
    behaviour = HunterCommand(robot="robot_1", behaviour=9)
    assert "behaviour 9 is none of 0 (chasing)" in command_problem(behaviour)
    twist = Twist()
    twist.linear.x = math.inf
    assert twist_problem("cmd_vel", twist) == "cmd_vel (inf, 0.0) is not finite"


def test_bad_roles_are_named():
    def roles(leader, *assignments):
        return RoleArray(leader=leader, assignments=[RoleAssignment(robot=r, role=k)
                                                     for r, k in assignments])
    assert roles_problem(roles("robot_1", ("robot_1", 0), ("robot_2", 1)), PAPER) is None
    assert "'robot_9', not a robot" in roles_problem(roles("robot_9", ("robot_9", 0)), PAPER)
    assert "role of robot_2 5 is none of" in roles_problem(
        roles("robot_1", ("robot_1", 0), ("robot_2", 5)), PAPER)
    assert "leader 'robot_2' is not assigned the leader role" in roles_problem(
        roles("robot_2", ("robot_1", 0), ("robot_2", 1)), PAPER)


def test_a_hunter_rejects_bad_states_and_answers_the_next_good_one(ros_context, ros_node,
                                                                    ros_executor):
    hunter = HunterNode(context=ros_context, namespace="robot_1")
    source = ros_node("state_source")
    pub = source.create_publisher(WorldState, STATE_TOPIC, STREAM_QOS)
    commands = []
    source.create_subscription(HunterCommand, robot_topic("robot_1", "command"),
                               commands.append, STREAM_QOS)
    ros_executor.add_node(hunter)
    ros_executor.add_node(source)
    try:
        assert spin_until(ros_executor, lambda: pub.get_subscription_count() > 0, WAIT_SEC)
        pub.publish(with_pose(state(step=1), 0, (math.nan, 0.0)))
        pub.publish(with_pose(state(step=2), 3, (-50.0, 3.0)))
        pub.publish(state(step=3))
        assert spin_until(ros_executor, lambda: commands, WAIT_SEC), "no command came"
        assert [c.step for c in commands] == [3]
        assert hunter.guard.rejected[STATE_TOPIC] == 2
    finally:
        hunter.destroy_node()


def test_the_world_rejects_bad_commands_and_goes_on_without_their_robot(ros_context, ros_node,
                                                                         ros_executor):
    config = str(default_scenario_path())
    graph = build_graph(ros_context, config, seed=4, robots=["robot_2", "robot_3", "robot_4"],
                        world_params={"hunter_timeout": 0.3, "max_iterations": 4})
    fake = ros_node("fake_robot_1")
    pub = fake.create_publisher(HunterCommand, robot_topic("robot_1", "command"), STREAM_QOS)

    def answer(msg: WorldState) -> None:
        command = HunterCommand(robot="robot_1", step=msg.step)
        command.cmd_vel.linear.x = math.nan
        pub.publish(command)

    fake.create_subscription(WorldState, STATE_TOPIC, answer, STREAM_QOS)
    graph.add_to(ros_executor)
    ros_executor.add_node(fake)
    try:
        assert spin_until(ros_executor, lambda: graph.world.finished, WAIT_SEC), \
            "the hunt stalled"
    finally:
        graph.destroy()
    world = graph.world
    assert world.guard.rejected[robot_topic("robot_1", "command")] >= 1
    assert world.active["robot_1"] is False
    assert world.world.iteration == 4 or world.capture.captured
    start = PAPER.robots[0].start
    assert tuple(world.world.positions[0]) == start  # robot_1 never moved
