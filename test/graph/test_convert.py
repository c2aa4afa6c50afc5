"""Conversions between core values and messages: round trips, bit for bit."""

from __future__ import annotations

import dataclasses
import math
import struct

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message

from wolfhunt_msgs.msg import HuntStatus, RoleArray, RoleAssignment
from wolfhunt_ros.core.config import default_scenario_path, load_scenario, with_hunt_overrides
from wolfhunt_ros.core.coordinator import Coordinator
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.packs import PackRoles
from wolfhunt_ros.core.types import Ring, Slot
from wolfhunt_ros.core.wsa import Behaviour, Decision, Role, RoleState, convergence_distance
from wolfhunt_ros.graph.convert import (
    POSE_TYPES,
    RING_FIELDS,
    SLOT_FIELDS,
    decision_from_msg,
    decision_to_msg,
    header_to_msg,
    hunted_from_msg,
    odometry_to_cdr,
    odometry_to_msg,
    pack_roles_from_msg,
    pose_from_cdr,
    pose_from_msg,
    pose_to_msg,
    roles_from_msg,
    roles_to_msg,
    sim_time_to_msg,
    step_from_stamp,
    step_to_msg,
)
from wolfhunt_ros.graph.validate import decision_problem, roles_problem

PAPER = load_scenario(default_scenario_path())
ENCIRCLE = with_hunt_overrides(PAPER, "encircle", None, None)
NAMES = PAPER.robot_names
D_CONV = convergence_distance(PAPER.workspace, PAPER.wsa.convergence)


def assignment_msg(roles: RoleState, positions, target=(9.0, 11.5)) -> RoleArray:
    return roles_to_msg(roles, 3, 30, NAMES, np.asarray(positions, dtype=float), target,
                        D_CONV, PAPER.control_period, prey=0, packs=1)


def coordinated(scenario, rounds=5, seed=11):
    """The coordinator's roles for a few random states (positions and prey)."""
    rng = np.random.default_rng(seed)
    coordinator = Coordinator(scenario)
    for _ in range(rounds):
        positions = rng.uniform(0.5, 19.5, (len(NAMES), 2))
        target = tuple(float(v) for v in rng.uniform(0.5, 19.5, 2))
        yield coordinator.assign(NAMES, positions, target), positions, target


@pytest.mark.parametrize("scenario", [PAPER, ENCIRCLE], ids=["paper", "encircle"])
def test_roles_survive_the_message_exactly(scenario):
    for roles, positions, target in coordinated(scenario):
        msg = assignment_msg(roles, positions, target)
        assert roles_problem(msg, scenario) is None
        assert roles_from_msg(msg) == roles
        assert (roles.ring is None) == (scenario is PAPER)


def test_a_ring_of_awkward_floats_survives_bit_for_bit():
    tiny, odd = 5e-324, math.nextafter(math.pi, 4.0)
    slots = {name: Slot(k, -odd + k * tiny, (math.nextafter(k + 0.1, 0.0), 1.0 / 3.0 + k))
             for k, name in enumerate(NAMES)}
    ring = Ring((odd, 1e-300), 1.0 / 7.0, -odd, slots)
    roles = RoleState("robot_1", {n: Role.LEADER if n == "robot_1" else Role.FOLLOWER
                                  for n in NAMES}, ring)
    back = roles_from_msg(assignment_msg(roles, [r.start for r in PAPER.robots])).ring
    assert back == ring
    pairs = [(back.centre, ring.centre), (back.radius, ring.radius), (back.escape, ring.escape),
             *((back.slots[n].point, ring.slots[n].point) for n in NAMES),
             *((back.slots[n].angle, ring.slots[n].angle) for n in NAMES)]
    for got, want in pairs:
        assert np.array(got).tobytes() == np.array(want).tobytes()


def test_slotted_robots_are_encircling_and_other_strategies_keep_their_behaviours():
    (roles, positions, target), = coordinated(ENCIRCLE, rounds=1)
    msg = assignment_msg(roles, positions, target)
    assert msg.has_ring
    assert [a.behaviour for a in msg.assignments] == [RoleAssignment.BEHAVIOUR_ENCIRCLING] * 4
    assert sorted(a.slot for a in msg.assignments) == [0, 1, 2, 3]
    # the same roles without their ring: each role's own behaviour, as before the ring
    plain = assignment_msg(dataclasses.replace(roles, ring=None), positions, target)
    assert not plain.has_ring and not any(a.has_slot for a in plain.assignments)
    assert {a.behaviour for a in plain.assignments} <= {
        RoleAssignment.BEHAVIOUR_CHASING, RoleAssignment.BEHAVIOUR_SUMMONING,
        RoleAssignment.BEHAVIOUR_PREYING}


def test_every_ring_and_slot_attribute_has_its_message_field():
    # A new attribute of Ring or Slot needs a line in RING_FIELDS or SLOT_FIELDS (and a
    # field in the .msg file).
    ring = {f.name for f in dataclasses.fields(Ring)} - {"slots"}
    assert {f.core for f in RING_FIELDS} == ring
    assert {f.core for f in SLOT_FIELDS} == {f.name for f in dataclasses.fields(Slot)}
    assert {f.msg for f in RING_FIELDS} <= set(RoleArray.get_fields_and_field_types())
    assert {f.msg for f in SLOT_FIELDS} <= set(RoleAssignment.get_fields_and_field_types())


def test_behaviour_values_are_the_message_constants():
    assert {b.name: int(b) for b in Behaviour} == {
        b.name: getattr(RoleAssignment, f"BEHAVIOUR_{b.name}") for b in Behaviour}


FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)


def pose_message(pose_type: str, x: float, y: float, step: int, frame: str,
                 orientation=(0.0, 1.0)):
    """A message of ``pose_type`` at ``(x, y)`` with ``orientation``, stamped with ``step``."""
    if pose_type == "odometry":
        return odometry_to_msg((x, y), (0.25, -0.5, 1.5), step, PAPER.control_period, frame,
                               orientation)
    pose = pose_to_msg((x, y), orientation)
    if pose_type == "pose":
        return pose
    stamped = PoseStamped(header=header_to_msg(step, PAPER.control_period), pose=pose)
    stamped.header.frame_id = frame
    return stamped


@settings(max_examples=200)
@given(st.sampled_from(sorted(POSE_TYPES)), FINITE, FINITE,
       st.integers(min_value=0, max_value=10**9), st.text(alphabet="ab_/1", max_size=21),
       st.floats(-math.pi, math.pi))
def test_a_pose_read_from_its_bytes_is_the_pose_deserialised(pose_type, x, y, step, frame,
                                                             heading):
    orientation = (math.sin(heading / 2), math.cos(heading / 2))
    msg = pose_message(pose_type, x, y, step, frame, orientation)
    data = serialize_message(msg)
    read = pose_from_cdr(data, pose_type)
    assert read == pose_from_msg(deserialize_message(data, POSE_TYPES[pose_type]))
    point, yaw, stamp = read
    assert point == (x, y) and yaw == orientation  # bit for bit
    assert stamp is None if pose_type == "pose" else step_from_stamp(stamp, PAPER.control_period) \
        == step


def test_a_big_endian_pose_is_read_and_another_encoding_is_left_to_the_deserialiser():
    data = b"\x00\x00\x00\x00" + struct.pack(">7d", 1.5, -2.25, 0.0, 0.0, 0.0, 0.0, 1.0)
    assert pose_from_cdr(data, "pose") == ((1.5, -2.25), (0.0, 1.0), None)
    xcdr2 = b"\x00\x07\x00\x00" + bytes(56)  # plain CDR2, aligned otherwise
    assert pose_from_cdr(xcdr2, "pose") is None


@pytest.mark.parametrize("rate", [10.0, 20.0, 30.0, 7.0])
def test_the_step_of_a_sim_time_is_the_step_it_was_made_of(rate):
    period = 1.0 / rate
    for step in (0, 1, 2, 29, 30, 12345, 10**7):
        stamp = sim_time_to_msg(step, period)
        assert step_from_stamp(stamp.sec * 1_000_000_000 + stamp.nanosec, period) == step


@settings(max_examples=100)
@given(FINITE, FINITE, FINITE, FINITE, st.integers(min_value=0, max_value=10**12),
       st.text(alphabet="ab_/1", max_size=21))
def test_odometry_packed_as_bytes_is_the_message(x, y, vx, vy, stamp_ns, frame):
    orientation = (0.6, 0.8)
    data = odometry_to_cdr((x, y), (vx, vy, vx - vy), stamp_ns, frame, orientation)
    step = stamp_ns  # a period of 1 ns: any stamp is a step's
    expected = odometry_to_msg((x, y), (vx, vy, vx - vy), step, 1e-9, frame, orientation)
    assert deserialize_message(data, Odometry) == expected
    # the same length as rclpy's own bytes (which leave the padding bytes undefined)
    assert len(data) == len(serialize_message(expected))


def test_each_packs_roles_and_each_robots_prey_survive_their_messages():
    scenario = random_scenario(0, 6, 6, n_prey=2)
    names = scenario.robot_names
    positions = np.array([r.start for r in scenario.robots])
    packs = Coordinator(scenario).assign_packs(names, positions, scenario.target.starts,
                                               [True, True])
    for k, roles in enumerate(packs.roles):
        members = packs.members(k)
        msg = roles_to_msg(roles, 3, 30, members, positions[[names.index(n) for n in members]],
                           scenario.target.starts[k], D_CONV, PAPER.control_period, prey=k,
                           packs=2)
        assert roles_problem(msg, scenario) is None
        assert pack_roles_from_msg(msg) == PackRoles(3, k, 2, roles)
    decision = Decision(Role.ANTAGONIST, Behaviour.SEARCHING, (1.0 / 3.0, 5e-324))
    msg = decision_to_msg("robot_2", 4, decision, 1, sim_time_to_msg(40, 0.1))
    assert decision_problem(msg, scenario) is None
    assert decision_from_msg(msg) == (1, decision)
    assert step_to_msg(40, 4, True, ["robot_2"], [False, True], 0.1).hunted == [False, True]
    assert hunted_from_msg(HuntStatus(prey_capture_iteration=[3, -1])) == [False, True]
