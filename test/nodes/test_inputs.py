"""Bad messages: each receiving node rejects them with a warning, and the graph goes on."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from geometry_msgs.msg import Point as PointMsg
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, RoleAssignment, Step
from wolfhunt_ros.core.config import default_scenario_path, load_scenario, with_hunt_overrides
from wolfhunt_ros.core.coordinator import Coordinator
from wolfhunt_ros.graph.convert import odometry_to_msg, roles_to_msg, step_to_msg
from wolfhunt_ros.graph.support import COMMAND_QOS, STREAM_QOS
from wolfhunt_ros.graph.topics import (
    PREY_ODOM,
    ROBOT_CMD_VEL,
    ROBOT_ODOM,
    STEP,
    brain_params,
    hunter_remap_args,
)
from wolfhunt_ros.graph.validate import (
    decision_problem,
    pose_problem,
    roles_problem,
    status_problem,
    step_problem,
    twist_problem,
)
from wolfhunt_ros.nodes.hunter import HunterNode
from wolfhunt_ros.nodes.inprocess import build_graph

WAIT_SEC = 120.0
PAPER = load_scenario(default_scenario_path())
ENCIRCLE = with_hunt_overrides(PAPER, "encircle", None, None)
NAMES = PAPER.robot_names


@pytest.mark.parametrize(("point", "words"), [
    ((math.nan, 1.0), "pose of robot_3 (nan, 1.0) is not finite"),
    ((1.0, math.inf), "pose of robot_3 (1.0, inf) is not finite"),
    ((25.0, 3.0), "pose of robot_3 (25.0, 3.0) is outside the workspace [0.0, 20.0]"),
    ((5.0, -1e-3), "pose of robot_3 (5.0, -0.001) is outside"),
])
def test_bad_poses_are_named(point, words):
    assert words in pose_problem("pose of robot_3", point, PAPER)


def test_good_messages_pass():
    assert pose_problem("pose", (20.0, 0.0), PAPER) is None  # on the wall is inside
    assert step_problem(step_to_msg(3, 0, False, ["robot_2", "robot_1"], [True], 0.1),
                        PAPER) is None
    assert decision_problem(HunterDecision(robot="robot_1", role=2, behaviour=3), PAPER) is None


def test_a_step_of_other_robots_is_rejected():
    assert "['robot_9'] are not robots of this scenario" in step_problem(
        step_to_msg(3, 0, False, ["robot_1", "robot_9"], [True], 0.1), PAPER)
    assert "name a robot twice" in step_problem(
        step_to_msg(3, 0, False, ["robot_1", "robot_1"], [True], 0.1), PAPER)
    assert "the world runs in real time, this node in lockstep" in step_problem(
        step_to_msg(3, 0, False, None, [True], 0.1), PAPER)
    assert step_problem(step_to_msg(3, 0, False, ["robot_1"], [True, False], 0.1), PAPER) \
        == "hunted has 2 entries for the 1 prey of this scenario"


def test_a_step_whose_iteration_or_decision_is_not_its_steps_is_rejected():
    # 10 steps per iteration: step 23 is iteration 2's, and not a decision.
    assert step_problem(step_to_msg(23, 3, False, ["robot_1"], [True], 0.1), PAPER) == \
        "iteration 3 is not step 23's (23 // 10 steps per iteration = 2)"
    assert step_problem(step_to_msg(23, 2, True, ["robot_1"], [True], 0.1), PAPER) == \
        ("decision is true at step 23: only the first step of an iteration (a multiple of "
         "10) is a decision")
    assert step_problem(step_to_msg(20, 2, True, ["robot_1"], [True], 0.1), PAPER) is None


def test_a_status_of_an_unknown_state_or_non_finite_prey_is_rejected():
    status = HuntStatus(state=7, prey_capture_iteration=[-1], prey_positions=[PointMsg()])
    assert status_problem(status, PAPER) == ("state 7 is none of 0 (running), 1 (captured), "
                                             "2 (iteration limit), 3 (aborted)")
    status.state = HuntStatus.CAPTURED
    assert status_problem(status, PAPER) is None
    status.prey_positions[0].y = math.nan
    assert status_problem(status, PAPER) == "prey_positions[0] (0.0, nan) is not finite"


def test_bad_decisions_and_commands_are_named():
    other = HunterDecision(robot="robot_9")
    assert decision_problem(other, PAPER) == "robot 'robot_9' is not a robot of this scenario"
    far = HunterDecision(robot="robot_1")
    far.virtual_target.x = -math.inf
    assert decision_problem(far, PAPER) == "virtual_target (-inf, 0.0) is not finite"
    role = HunterDecision(robot="robot_1", role=7)
    assert decision_problem(role, PAPER) == ("role 7 is none of 0 (leader), 1 (follower), "
                                             "2 (antagonist)")
    behaviour = HunterDecision(robot="robot_1", behaviour=9)
    assert "behaviour 9 is none of 0 (chasing)" in decision_problem(behaviour, PAPER)
    prey = HunterDecision(robot="robot_1", prey=1)
    assert decision_problem(prey, PAPER) == ("prey 1 is not a prey of this scenario (it has "
                                             "1: 0 to 0)")
    twist = Twist()
    twist.linear.x = math.inf
    assert twist_problem("cmd_vel", twist) == "cmd_vel (inf, 0.0) is not finite"


def test_bad_roles_are_named():
    def roles(leader, *assignments, prey=0, packs=1):
        return RoleArray(leader=leader, assignments=[RoleAssignment(robot=r, role=k)
                                                     for r, k in assignments],
                         prey=prey, packs=packs)
    assert roles_problem(roles("robot_1", ("robot_1", 0), ("robot_2", 1)), PAPER) is None
    assert "'robot_9', not a robot" in roles_problem(roles("robot_9", ("robot_9", 0)), PAPER)
    assert "role of robot_2 5 is none of" in roles_problem(
        roles("robot_1", ("robot_1", 0), ("robot_2", 5)), PAPER)
    assert "leader 'robot_2' is not assigned the leader role" in roles_problem(
        roles("robot_2", ("robot_1", 0), ("robot_2", 1)), PAPER)
    assert roles_problem(roles("robot_1", ("robot_1", 0), prey=1), PAPER) == (
        "prey 1 is not a prey of this scenario (it has 1: 0 to 0)")
    for packs in (0, 2):
        assert roles_problem(roles("robot_1", ("robot_1", 0), packs=packs), PAPER) == (
            f"packs {packs} is not a pack count of this scenario (1 to 1, one per prey "
            "hunted)")


def ring_roles(change=None) -> RoleArray:
    """The coordinator's first roles under encircle (a ring), changed by ``change(msg)``."""
    positions = np.array([r.start for r in PAPER.robots])
    roles = Coordinator(ENCIRCLE).assign(NAMES, positions, PAPER.target.start)
    msg = roles_to_msg(roles, 0, 0, NAMES, positions, PAPER.target.start, 3.0,
                       PAPER.control_period, prey=0, packs=1)
    if change is not None:
        change(msg)
    return msg


def slot_of(msg: RoleArray, robot: str) -> RoleAssignment:
    return next(a for a in msg.assignments if a.robot == robot)


def no_ring(msg: RoleArray) -> None:
    msg.has_ring = False
    for a in msg.assignments:
        a.has_slot = False


def shared_slot(msg: RoleArray) -> None:
    slot_of(msg, "robot_1").slot = slot_of(msg, "robot_4").slot = 7


@pytest.mark.parametrize(("change", "words"), [
    (lambda m: setattr(m, "ring_centre", PointMsg(x=math.nan, y=2.0)),
     "ring_centre (nan, 2.0) is not finite"),
    (lambda m: setattr(m, "ring_radius", math.inf), "ring_radius inf is not finite"),
    (lambda m: setattr(m, "ring_radius", -1.2), "ring_radius -1.2 is negative"),
    (lambda m: setattr(m, "escape_bearing", math.nan), "escape_bearing nan is not finite"),
    (lambda m: setattr(slot_of(m, "robot_3"), "slot_angle", -math.inf),
     "slot_angle of robot_3 -inf is not finite"),
    (lambda m: setattr(slot_of(m, "robot_2"), "slot_position", PointMsg(x=1.0, y=math.inf)),
     "slot_position of robot_2 (1.0, inf) is not finite"),
    (shared_slot, "slot 7 of robot_4 is also robot_1's"),
    (lambda m: setattr(slot_of(m, "robot_3"), "has_slot", False),
     "robot_3 has no slot on the ring"),
    (lambda m: setattr(m, "has_ring", False), "slot of robot_1 without a ring (has_ring is "
     "false)"),
    (no_ring, "has_ring is false under strategy 'encircle', which plans a ring"),
    (lambda m: setattr(slot_of(m, "robot_2"), "robot", "robot_9"),
     "assignment of 'robot_9', not a robot of this scenario"),
    (lambda m: setattr(slot_of(m, "robot_2"), "robot", "robot_1"), "robot_1 is assigned twice"),
], ids=["centre", "radius", "negative-radius", "escape", "slot-angle", "slot-position",
        "shared-slot", "missing-slot", "slots-without-ring", "no-ring", "unknown-robot",
        "twice"])
def test_bad_rings_are_named(change, words):
    assert roles_problem(ring_roles(), ENCIRCLE) is None
    assert words in roles_problem(ring_roles(change), ENCIRCLE)


def test_a_ring_under_a_strategy_without_one_is_rejected():
    assert roles_problem(ring_roles(), PAPER) == ("has_ring is true under strategy 'paper', "
                                                  "which plans no ring")


class FakeLockstepWorld:
    """A lockstep hunter of robot_1 and a node that sends it the paper scene's steps."""

    def __init__(self, ros_context, ros_node) -> None:
        params = brain_params(lockstep=True)
        self.hunter = HunterNode(context=ros_context, namespace="robot_1", parameter_overrides=[
            Parameter(name, value=value) for name, value in params.items()],
            cli_args=["--ros-args", *hunter_remap_args(lockstep=True)])
        self.node = ros_node("fake_world")
        self.odom = [self.node.create_publisher(Odometry, ROBOT_ODOM.of(n), STREAM_QOS)
                     for n in NAMES]
        self.target = self.node.create_publisher(Odometry, PREY_ODOM.of_prey(0), STREAM_QOS)
        self.barrier = self.node.create_publisher(Step, STEP.name, STREAM_QOS)

    def matched(self) -> bool:
        """Whether the hunter's subscriptions are matched."""
        return all(p.get_subscription_count() > 0 for p in (*self.odom, self.target,
                                                             self.barrier))

    def publish_step(self, step: int, bad: tuple[int, tuple[float, float]] | None = None
                     ) -> None:
        """Step ``step``'s poses (robot ``bad[0]`` at ``bad[1]``) and its barrier."""
        for i, robot in enumerate(PAPER.robots):
            point = bad[1] if bad is not None and bad[0] == i else robot.start
            self.odom[i].publish(odometry_to_msg(point, (0.0, 0.0, 0.0), step,
                                                 PAPER.control_period, "b"))
        self.target.publish(odometry_to_msg(PAPER.target.start, (0.0, 0.0, 0.0), step,
                                            PAPER.control_period, "t"))
        self.barrier.publish(step_to_msg(step, 0, False, ["robot_1"], [True],
                                         PAPER.control_period))


def test_a_hunter_rejects_bad_poses_and_answers_the_next_good_step(ros_context, ros_node,
                                                                   ros_executor):
    world = FakeLockstepWorld(ros_context, ros_node)
    hunter = world.hunter
    commands: list[Twist] = []
    world.node.create_subscription(Twist, ROBOT_CMD_VEL.of("robot_1"), commands.append,
                                   COMMAND_QOS)
    ros_executor.add_node(hunter)
    ros_executor.add_node(world.node)
    try:
        assert spin_until(ros_executor, world.matched, WAIT_SEC)
        world.publish_step(1, (0, (math.nan, 0.0)))  # its own pose is not finite
        world.publish_step(2, (3, (-50.0, 3.0)))  # another robot's is outside the workspace
        world.publish_step(3)
        assert spin_until(ros_executor, lambda: commands, WAIT_SEC), "no command came"
        assert spin_until(ros_executor, lambda: hunter.inbox.taken == 3, WAIT_SEC)
        assert len(commands) == 1  # the answer to step 3 only: 1 and 2 lack a pose
        assert hunter.guard.rejected["/robot_1/odom"] == 1
        assert hunter.guard.rejected["/robot_4/odom"] == 1
    finally:
        hunter.destroy_node()


def test_the_world_rejects_bad_commands_and_goes_on_without_their_robot(ros_context, ros_node,
                                                                         ros_executor):
    config = str(default_scenario_path())
    graph = build_graph(ros_context, config, seed=4, robots=["robot_2", "robot_3", "robot_4"],
                        world_params={"hunter_timeout": 0.3, "max_iterations": 2})
    fake = ros_node("fake_robot_1")
    pub = fake.create_publisher(Twist, ROBOT_CMD_VEL.of("robot_1"), COMMAND_QOS)

    def answer(msg: Step) -> None:
        command = Twist()
        command.linear.x = math.nan
        pub.publish(command)

    fake.create_subscription(Step, STEP.name, answer, STREAM_QOS)
    # As a hunter does, it hears every stamped pose: the world starts once all are matched.
    for topic in [*(ROBOT_ODOM.of(n) for n in PAPER.robot_names), PREY_ODOM.of_prey(0)]:
        fake.create_subscription(Odometry, topic, lambda msg: None, STREAM_QOS)
    graph.add_to(ros_executor)
    ros_executor.add_node(fake)
    try:
        assert spin_until(ros_executor, lambda: graph.world.finished, WAIT_SEC), \
            "the hunt stalled"
    finally:
        graph.destroy()
    world = graph.world
    assert world.guard.rejected[ROBOT_CMD_VEL.of("robot_1")] >= 1
    assert world.pacer.active["robot_1"] is False
    hunt = world.hunt
    assert hunt.world.iteration == 2 or hunt.capture.captured
    start = PAPER.robots[0].start
    assert tuple(hunt.world.positions[0]) == start  # robot_1 never moved


def test_a_hunter_answers_only_once_the_world_hears_its_commands(ros_context, ros_node,
                                                                  ros_executor):
    # cmd_vel is volatile: an answer sent before the world's subscription is matched would
    # be lost, and the world would wait for it. Another subscriber (a recorder) is not enough.
    world = FakeLockstepWorld(ros_context, ros_node)
    hunter = world.hunter
    heard: list[Twist] = []
    recorder = ros_node("fake_recorder")
    recorder.create_subscription(Twist, ROBOT_CMD_VEL.of("robot_1"), heard.append,
                                 COMMAND_QOS)
    for node in (hunter, world.node, recorder):
        ros_executor.add_node(node)
    try:
        assert spin_until(ros_executor, lambda: world.matched()
                          and hunter.cmd_vel_pub.get_subscription_count() == 1, WAIT_SEC)
        world.publish_step(1)
        assert not spin_until(ros_executor, lambda: heard, 1.0), "it answered unheard"
        assert hunter.inbox.taken == -1
        commands: list[Twist] = []
        world.node.create_subscription(Twist, ROBOT_CMD_VEL.of("robot_1"), commands.append,
                                       COMMAND_QOS)
        assert spin_until(ros_executor, lambda: commands and heard, WAIT_SEC), \
            "no answer once the world listened"
        assert hunter.inbox.taken == 1
    finally:
        hunter.destroy_node()


def test_the_world_saturates_a_foreign_nodes_command_to_the_robots_limits(ros_context,
                                                                          ros_node,
                                                                          ros_executor):
    # Real time, as in the trial of issue 28: another node sends robot_1 50 units/s, back
    # and forth (the sign flips at each message), and watches robot_1's odometry.
    config = str(default_scenario_path())
    graph = build_graph(ros_context, config, seed=4, robots=["robot_2", "robot_3", "robot_4"],
                        world_params={"mode": "realtime", "max_iterations": 3})
    intruder = ros_node("teleop_of_someone_else")
    pub = intruder.create_publisher(Twist, ROBOT_CMD_VEL.of("robot_1"), COMMAND_QOS)
    command = Twist()
    command.linear.x = 50.0

    def send() -> None:
        command.linear.x = -command.linear.x
        pub.publish(command)
    intruder.create_timer(0.02, send)
    velocities: dict[int, tuple[float, float]] = {}  # robot_1's twist, by odometry stamp

    def on_odom(msg: Odometry) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        velocities[stamp] = (msg.twist.twist.linear.x, msg.twist.twist.linear.y)
    intruder.create_subscription(Odometry, ROBOT_ODOM.of("robot_1"), on_odom, STREAM_QOS)
    graph.add_to(ros_executor)
    ros_executor.add_node(intruder)
    try:
        assert spin_until(ros_executor, lambda: graph.world.finished, WAIT_SEC), \
            "the hunt stalled"
        summary = graph.world.hunt.summary()
    finally:
        graph.destroy()
    world = graph.world.hunt.world
    assert summary["saturated_commands"]["robot_1"] > 0
    assert summary["saturated_commands"]["robot_2"] == 0  # its own hunter's: within limits
    # Each step of robot_1 is at most v_max x dt long: 0.2 units, not 50 x 0.1 = 5.
    step = PAPER.robot.max_speed * PAPER.control_period
    assert 0.0 < summary["path_length"]["robot_1"] <= world.step * step * (1 + 1e-9)
    # Its velocity changes by at most a_max x dt from one step to the next (eq. D5).
    stamps = sorted(velocities)
    period_ns = round(PAPER.control_period * 1e9)
    pairs = [(velocities[a], velocities[b]) for a, b in itertools.pairwise(stamps)
             if b - a == period_ns]
    assert len(pairs) >= 5, f"too few consecutive odometry messages: {len(pairs)}"
    change = PAPER.robot.max_accel * PAPER.control_period
    assert max(math.dist(a, b) for a, b in pairs) <= change * (1 + 1e-9)
    assert max(math.hypot(*v) for v in velocities.values()) <= PAPER.robot.max_speed * (1 + 1e-9)
    assert any(math.dist(a, b) > 0.5 * change for a, b in pairs)  # the limit was reached
