"""Each wolfhunt_msgs message survives a trip through a real rclpy publisher and subscriber."""

from __future__ import annotations

import array
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, RoleAssignment, Step

#: Generous: discovery on a loaded 2-core machine can take a few seconds.
WAIT_SEC = 30.0

QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


def header(sec: int, frame_id: str = "map") -> Header:
    """Return a header with a distinctive stamp."""
    return Header(stamp=Time(sec=sec, nanosec=123_456_789), frame_id=frame_id)


def role_assignment(robot: str, role: int, behaviour: int, fitness: float,
                    slot: int = 1) -> RoleAssignment:
    """Return a role assignment with every field set (a slot on a ring too)."""
    return RoleAssignment(
        robot=robot, role=role, behaviour=behaviour, fitness=fitness,
        distance_to_leader=-fitness / 2.0, has_slot=True, slot=slot,
        slot_angle=-3.0 + slot, slot_position=Point(x=fitness, y=1.0 / 3.0 + slot, z=0.0),
    )


def make_role_assignment() -> RoleAssignment:
    """Return a RoleAssignment with non-default values."""
    return role_assignment(
        "robot_3", RoleAssignment.ANTAGONIST, RoleAssignment.BEHAVIOUR_SEARCHING, -7.25,
        slot=2**32 - 1)


def make_role_array() -> RoleArray:
    """Return a RoleArray with a non-empty array of assignments."""
    return RoleArray(
        header=header(11),
        iteration=42,
        step=2**40 + 3,
        leader="robot_1",
        assignments=[
            role_assignment("robot_1", RoleAssignment.LEADER,
                            RoleAssignment.BEHAVIOUR_CHASING, -1.5, slot=0),
            role_assignment("robot_2", RoleAssignment.FOLLOWER,
                            RoleAssignment.BEHAVIOUR_SUMMONING, -3.0, slot=1),
            role_assignment("robot_3", RoleAssignment.FOLLOWER,
                            RoleAssignment.BEHAVIOUR_PREYING, -4.5, slot=2),
            role_assignment("robot_4", RoleAssignment.ANTAGONIST,
                            RoleAssignment.BEHAVIOUR_ENCIRCLING, -9.75, slot=3),
        ],
        prey=2**32 - 2,
        packs=3,
        has_ring=True,
        ring_centre=Point(x=9.0, y=-11.5, z=0.0),
        ring_radius=1.2,
        escape_bearing=-2.0943951023931957,
    )


def make_step() -> Step:
    """Return a Step with a non-empty array of active robots."""
    return Step(
        header=header(12),
        step=987_654_321_012,
        iteration=17,
        decision=True,
        lockstep=True,
        active=["robot_1", "robot_3"],
        hunted=[False, True, False],
    )


def make_hunter_decision() -> HunterDecision:
    """Return a HunterDecision with non-default values."""
    return HunterDecision(
        header=header(13),
        robot="robot_2",
        iteration=77,
        role=RoleAssignment.FOLLOWER,
        behaviour=RoleAssignment.BEHAVIOUR_PREYING,
        virtual_target=Point(x=10.0, y=-20.0, z=0.5),
        prey=5,
    )


def make_hunt_status() -> HuntStatus:
    """Return a HuntStatus with non-default values."""
    return HuntStatus(
        header=header(14),
        state=HuntStatus.CAPTURED,
        iteration=120,
        step=2400,
        captured=True,
        capture_iteration=119,
        capture_position=Point(x=33.0, y=-44.0, z=0.0),
        leader="robot_4",
        encircling=["robot_1", "robot_4", "robot_5"],
        best_cost=0.375,
        prey_capture_iteration=[119, -1, 2**31 - 1, -2**31],
        prey_positions=[Point(x=33.0, y=-44.0, z=0.0), Point(x=1e-300, y=-0.0, z=0.0)],
    )


MESSAGES: dict[str, Callable[[], Any]] = {
    "RoleAssignment": make_role_assignment,
    "RoleArray": make_role_array,
    "Step": make_step,
    "HunterDecision": make_hunter_decision,
    "HuntStatus": make_hunt_status,
}


def assert_fields_equal(expected: Any, actual: Any, path: str) -> None:
    """Assert two ROS messages (or field values) are equal, naming the first differing field."""
    if hasattr(expected, "get_fields_and_field_types"):
        assert type(actual) is type(expected), f"{path}: {type(actual)} != {type(expected)}"
        for field in expected.get_fields_and_field_types():
            assert_fields_equal(getattr(expected, field), getattr(actual, field),
                                f"{path}.{field}")
    elif isinstance(expected, list | tuple | array.array | np.ndarray):
        assert len(actual) == len(expected), f"{path}: length {len(actual)} != {len(expected)}"
        for index, (item_e, item_a) in enumerate(zip(expected, actual, strict=True)):
            assert_fields_equal(item_e, item_a, f"{path}[{index}]")
    else:
        assert actual == expected, f"{path}: {actual!r} != {expected!r}"


def test_constants() -> None:
    """The constants have the values the interface promises."""
    assert (RoleAssignment.LEADER, RoleAssignment.FOLLOWER, RoleAssignment.ANTAGONIST) == (
        0, 1, 2)
    assert (
        RoleAssignment.BEHAVIOUR_CHASING,
        RoleAssignment.BEHAVIOUR_SUMMONING,
        RoleAssignment.BEHAVIOUR_PREYING,
        RoleAssignment.BEHAVIOUR_SEARCHING,
        RoleAssignment.BEHAVIOUR_ENCIRCLING,
    ) == (0, 1, 2, 3, 4)
    assert (
        HuntStatus.RUNNING, HuntStatus.CAPTURED, HuntStatus.ITERATION_LIMIT, HuntStatus.ABORTED
    ) == (0, 1, 2, 3)


@pytest.mark.parametrize("name", sorted(MESSAGES))
def test_message_differs_from_default(name: str) -> None:
    """The test messages really are non-default in every top-level field."""
    message = MESSAGES[name]()
    default = type(message)()
    for field in message.get_fields_and_field_types():
        assert getattr(message, field) != getattr(default, field), f"{name}.{field} is default"


@pytest.mark.parametrize("name", sorted(MESSAGES))
def test_serialization_roundtrip(name: str) -> None:
    """serialize_message / deserialize_message give back an equal message."""
    message = MESSAGES[name]()
    received = deserialize_message(serialize_message(message), type(message))
    assert_fields_equal(message, received, name)
    assert received == message


@pytest.mark.parametrize("name", sorted(MESSAGES))
def test_pubsub_roundtrip(
    name: str, ros_executor: Executor, ros_node: Callable[..., Node]
) -> None:
    """A message published on one node arrives unchanged at a subscriber on another."""
    message = MESSAGES[name]()
    msg_type = type(message)
    topic = f"roundtrip/{name.lower()}"
    received: list[Any] = []

    talker = ros_node("roundtrip_talker")
    listener = ros_node("roundtrip_listener")
    publisher = talker.create_publisher(msg_type, topic, QOS)
    listener.create_subscription(msg_type, topic, received.append, QOS)
    ros_executor.add_node(talker)
    ros_executor.add_node(listener)

    matched = spin_until(
        ros_executor,
        lambda: publisher.get_subscription_count() >= 1,
        WAIT_SEC,
    )
    assert matched, f"publisher on {topic} found no subscriber within {WAIT_SEC} s"

    publisher.publish(message)
    arrived = spin_until(ros_executor, lambda: len(received) >= 1, WAIT_SEC)
    assert arrived, f"no {name} arrived on {topic} within {WAIT_SEC} s"
    assert len(received) == 1, f"expected one {name}, got {len(received)}"
    assert_fields_equal(message, received[0], name)
    assert received[0] == message
