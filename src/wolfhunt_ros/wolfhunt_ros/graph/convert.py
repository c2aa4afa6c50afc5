"""Conversions between the core's plain values and ROS messages: pure functions only.

Positions travel as ``float64`` message fields, so every conversion here is exact: a value
that goes through a message comes back bit for bit.

A robot's or the prey's pose arrives as one of :data:`POSE_TYPES`: a plain
``geometry_msgs/Pose`` (no stamp), a ``geometry_msgs/PoseStamped`` or a
``nav_msgs/Odometry``; in lockstep the stamp is the sim time of the pose's step
(:func:`sim_time`, :func:`step_of`).

The ``*_problem`` functions check a received message before a node acts on it: each
returns why the message must be rejected, or ``None``.

Under the ``encircle`` strategy a ``RoleArray`` also carries the ring of
:class:`~wolfhunt_ros.core.types.Ring` and each ``RoleAssignment`` its robot's
:class:`~wolfhunt_ros.core.types.Slot`; :data:`RING_FIELDS` and :data:`SLOT_FIELDS` say
which message field holds which attribute, so that a new attribute is one more line there
(and one more field in the ``.msg`` file).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point as PointMsg
from geometry_msgs.msg import Pose, PoseStamped, Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, RoleAssignment, Step

from ..core.config import Scenario
from ..core.packs import PackRoles, Reported
from ..core.strategy import STRATEGIES
from ..core.types import Array, Point, Ring, Slot
from ..core.wsa import Behaviour, Decision, Role, RoleState, behaviour_of, fitness

FRAME = "map"


def sim_time_ns(step: int, control_period: float) -> int:
    """The sim time of control step ``step`` in nanoseconds."""
    return round(step * control_period * 1e9)


def sim_time(step: int, control_period: float) -> Time:
    """The sim time of control step ``step`` as a ROS time."""
    nanoseconds = sim_time_ns(step, control_period)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def header(step: int, control_period: float) -> Header:
    """A ``map``-frame header stamped with the sim time of ``step``."""
    return Header(stamp=sim_time(step, control_period), frame_id=FRAME)


def step_of(stamp_ns: int, control_period: float) -> int:
    """The control step whose sim time is ``stamp_ns`` nanoseconds (see :func:`sim_time`)."""
    return round(stamp_ns / (control_period * 1e9))


#: The message types a pose may arrive as (the hunters' and coordinator's ``pose_type``).
POSE_TYPES: dict[str, type] = {"pose": Pose, "pose_stamped": PoseStamped,
                               "odometry": Odometry}


#: The yaw quaternion ``(z, w)`` of heading 0, the orientation of a holonomic robot's pose.
IDENTITY = (0.0, 1.0)
Orientation = tuple[float, float]
"""A pose's yaw quaternion ``(z, w)``: ``(0, 0, z, w)`` is its orientation."""
#: A Twist's fields that a planar robot reads: ``(linear.x, linear.y, angular.z)``.
TwistFields = tuple[float, float, float]


def pose_from_point(point: Sequence[float], orientation: Sequence[float] = IDENTITY) -> Pose:
    """A pose at ``point`` (z = 0) with the yaw quaternion ``orientation`` ``(z, w)``."""
    pose = Pose()
    pose.position.x = float(point[0])
    pose.position.y = float(point[1])
    pose.orientation.z = float(orientation[0])
    pose.orientation.w = float(orientation[1])
    return pose


def odometry_msg(point: Sequence[float], twist: Sequence[float], step: int,
                 control_period: float, child_frame: str,
                 orientation: Sequence[float] = IDENTITY) -> Odometry:
    """The odometry of a body at ``point`` with ``orientation``, at ``step``.

    The pose is in the ``map`` frame; ``twist`` is ``(linear.x, linear.y, angular.z)`` in
    the body's frame ``child_frame``, as ``nav_msgs/Odometry`` wants it.
    """
    msg = Odometry(header=header(step, control_period), child_frame_id=child_frame)
    msg.pose.pose = pose_from_point(point, orientation)
    msg.twist.twist = twist_msg(twist)
    return msg


def pose_of(msg: Pose | PoseStamped | Odometry) -> tuple[Point, Orientation, int | None]:
    """The position, yaw quaternion and stamp (ns; ``Pose``: none) of a pose message."""
    stamp = None
    if isinstance(msg, Odometry | PoseStamped):
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        msg = msg.pose.pose if isinstance(msg, Odometry) else msg.pose
    return point_from_pose(msg), (msg.orientation.z, msg.orientation.w), stamp


#: The byte order of each plain-CDR encapsulation (XCDR1, big and little endian).
_CDR_ORDER = {b"\x00\x00": ">", b"\x00\x01": "<"}
#: Strings before the pose in each of :data:`POSE_TYPES`: a header's frame, a child frame.
_STRINGS_BEFORE_POSE = {"pose": 0, "pose_stamped": 1, "odometry": 2}


def pose_from_cdr(data: bytes, pose_type: str
                  ) -> tuple[Point, Orientation, int | None] | None:
    """What :func:`pose_of` reads, from a serialised pose without building the message.

    ``data`` is a message of ``POSE_TYPES[pose_type]`` as DDS delivers it (the raw bytes
    of a ``raw=True`` subscription). Building the message in Python costs far more than
    reading the few numbers wanted here, and a lockstep hunter reads every robot's pose at
    every step. Returns ``None`` for an encoding other than plain CDR (then deserialise
    the message).
    """
    order = _CDR_ORDER.get(bytes(data[:2]))
    if order is None:
        return None
    offset = 0  # CDR aligns relative to the payload, after the 4-byte encapsulation
    stamp = None
    strings = _STRINGS_BEFORE_POSE[pose_type]
    if strings:
        sec, nanosec = struct.unpack_from(order + "iI", data, 4)
        stamp = sec * 1_000_000_000 + nanosec
        offset = 8
    for _ in range(strings):
        offset += -offset % 4
        (length,) = struct.unpack_from(order + "I", data, 4 + offset)
        offset += 4 + length
    offset += -offset % 8
    x, y, _, _, _, qz, qw = struct.unpack_from(order + "7d", data, 4 + offset)
    return (x, y), (qz, qw), stamp


def _cdr_string(text: str, offset: int) -> bytes:
    """A CDR string at payload ``offset`` (aligned to 4): its length, bytes and a NUL."""
    data = text.encode("utf-8") + b"\x00"
    return bytes(-offset % 4) + struct.pack("<I", len(data)) + data


_COVARIANCE = bytes(36 * 8)


def odometry_cdr(point: Sequence[float], twist: Sequence[float], stamp_ns: int,
                 child_frame: str, orientation: Sequence[float] = IDENTITY) -> bytes:
    """:func:`odometry_msg` already serialised (plain CDR, little endian), for ``publish``.

    Building an ``Odometry`` in Python and serialising it costs far more than packing its
    bytes, and the world publishes every robot's at every step. The bytes deserialise to
    the same message (tested); the padding bytes are zero.
    """
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    head = struct.pack("<iI", sec, nanosec)
    head += _cdr_string(FRAME, len(head))
    head += _cdr_string(child_frame, len(head))
    head += bytes(-len(head) % 8)
    return (b"\x00\x01\x00\x00" + head
            + struct.pack("<7d", float(point[0]), float(point[1]), 0.0, 0.0, 0.0,
                          float(orientation[0]), float(orientation[1]))
            + _COVARIANCE
            + struct.pack("<6d", float(twist[0]), float(twist[1]), 0.0, 0.0, 0.0,
                          float(twist[2]))
            + _COVARIANCE)


def point_from_pose(pose: Pose) -> Point:
    """The planar position of a pose."""
    return (pose.position.x, pose.position.y)


def point_msg(point: Sequence[float]) -> PointMsg:
    """A ``geometry_msgs/Point`` at ``point``."""
    return PointMsg(x=float(point[0]), y=float(point[1]), z=0.0)


def twist_msg(fields: Sequence[float]) -> Twist:
    """A twist of ``(linear.x, linear.y, angular.z)`` (see core ``drive.twist_fields``)."""
    twist = Twist()
    twist.linear.x = float(fields[0])
    twist.linear.y = float(fields[1])
    twist.angular.z = float(fields[2])
    return twist


def twist_fields_of(twist: Twist) -> TwistFields:
    """The fields of a twist a planar robot reads: ``(linear.x, linear.y, angular.z)``."""
    return (twist.linear.x, twist.linear.y, twist.angular.z)


def step_msg(step: int, iteration: int, decision: bool, active: Sequence[str] | None,
             hunted: Sequence[bool], control_period: float) -> Step:
    """The world's step ``step``: a lockstep barrier naming ``active``.

    ``active`` ``None``: a real-time step, for which nobody is waited for. ``hunted``: per
    prey, whether it is still hunted.
    """
    return Step(header=header(step, control_period), step=step, iteration=iteration,
                decision=decision, lockstep=active is not None, active=list(active or ()),
                hunted=[bool(h) for h in hunted])


def decision_msg(robot: str, iteration: int, decision: Decision, prey: int,
                 stamp: Time) -> HunterDecision:
    """A hunter's decision of ``iteration``, hunting prey ``prey``."""
    return HunterDecision(
        header=Header(stamp=stamp, frame_id=FRAME), robot=robot, iteration=iteration,
        role=int(decision.role), behaviour=int(decision.behaviour),
        virtual_target=point_msg(decision.virtual_target), prey=prey)


def decision_from_msg(msg: HunterDecision) -> Reported:
    """What a hunter reports: its prey and its decision."""
    return msg.prey, Decision(Role(msg.role), Behaviour(msg.behaviour),
                              (msg.virtual_target.x, msg.virtual_target.y))


def hunted_of(status: HuntStatus) -> list[bool]:
    """Per prey, whether the hunt status says it is still hunted."""
    return [iteration < 0 for iteration in status.prey_capture_iteration]


FieldKind = Literal["point", "angle", "length", "index"]


@dataclass(frozen=True)
class MsgField:
    """An attribute of a core value and the message field it travels in.

    ``kind`` says how: ``point`` a ``geometry_msgs/Point`` (z = 0), ``angle`` a finite
    ``float64``, ``length`` a finite, non-negative ``float64``, ``index`` a ``uint32``.
    """

    core: str
    msg: str
    kind: FieldKind


#: The :class:`~wolfhunt_ros.core.types.Ring` in a ``RoleArray`` (its ``slots`` travel in
#: the assignments).
RING_FIELDS = (
    MsgField("centre", "ring_centre", "point"),
    MsgField("radius", "ring_radius", "length"),
    MsgField("escape", "escape_bearing", "angle"),
)
#: A robot's :class:`~wolfhunt_ros.core.types.Slot` in its ``RoleAssignment``.
SLOT_FIELDS = (
    MsgField("index", "slot", "index"),
    MsgField("angle", "slot_angle", "angle"),
    MsgField("point", "slot_position", "point"),
)


def _write_fields(value: Any, fields: Sequence[MsgField], msg: Any) -> None:
    for f in fields:
        v = getattr(value, f.core)
        setattr(msg, f.msg, point_msg(v) if f.kind == "point"
                else int(v) if f.kind == "index" else float(v))


def _read_fields(msg: Any, fields: Sequence[MsgField]) -> dict[str, Any]:
    values = {}
    for f in fields:
        v = getattr(msg, f.msg)
        values[f.core] = (v.x, v.y) if f.kind == "point" else v
    return values


def role_array_msg(roles: RoleState, iteration: int, step: int, names: Sequence[str],
                   positions: Array, target: Point, d_conv: float, control_period: float,
                   *, prey: int, packs: int) -> RoleArray:
    """The coordinator's assignment of one pack: every robot's role, behaviour and fitness.

    ``names`` and ``positions`` are the pack's robots, ``target`` its prey's position,
    ``prey`` its index and ``packs`` the number of packs (one message each) of the
    iteration. With a ring (strategy ``encircle``), also the ring and every robot's slot; a
    robot with a slot is ``ENCIRCLING`` (what
    :class:`~wolfhunt_ros.core.hunter.HunterBrain` decides).
    """
    index = {name: i for i, name in enumerate(names)}
    leader = positions[index[roles.leader]]
    ring = roles.ring
    assignments = []
    for name, role in roles.roles.items():
        position = positions[index[name]]
        distance = float(np.hypot(*(leader - position)))
        point = (float(position[0]), float(position[1]))
        slot = ring.slots.get(name) if ring is not None else None
        behaviour = Behaviour.ENCIRCLING if slot is not None \
            else behaviour_of(role, distance, d_conv)
        assignment = RoleAssignment(
            robot=name, role=int(role), behaviour=int(behaviour),
            fitness=fitness(point, target), distance_to_leader=distance,
            has_slot=slot is not None)
        if slot is not None:
            _write_fields(slot, SLOT_FIELDS, assignment)
        assignments.append(assignment)
    msg = RoleArray(header=header(step, control_period), iteration=iteration, step=step,
                    leader=roles.leader, assignments=assignments, prey=prey, packs=packs,
                    has_ring=ring is not None)
    if ring is not None:
        _write_fields(ring, RING_FIELDS, msg)
    return msg


def roles_from_msg(msg: RoleArray) -> RoleState:
    """The role state an assignment message carries (its ring too, bit for bit)."""
    ring = None
    if msg.has_ring:
        slots = {a.robot: Slot(**_read_fields(a, SLOT_FIELDS))
                 for a in msg.assignments if a.has_slot}
        ring = Ring(**_read_fields(msg, RING_FIELDS), slots=slots)
    return RoleState(leader=msg.leader,
                     roles={a.robot: Role(a.role) for a in msg.assignments}, ring=ring)


def pack_roles_from_msg(msg: RoleArray) -> PackRoles:
    """One pack's roles of an iteration: :func:`roles_from_msg` with the pack's prey."""
    return PackRoles(msg.iteration, msg.prey, msg.packs, roles_from_msg(msg))


def _point_problem(name: str, x: float, y: float) -> str | None:
    if not (math.isfinite(x) and math.isfinite(y)):
        return f"{name} ({x}, {y}) is not finite"
    return None


def _fields_problem(msg: Any, fields: Sequence[MsgField], owner: str = "") -> str | None:
    """The first field of ``msg`` whose value its kind refuses (``owner``: " of robot_1")."""
    for f in fields:
        v = getattr(msg, f.msg)
        name = f"{f.msg}{owner}"
        if f.kind == "point":
            problem = _point_problem(name, v.x, v.y)
            if problem:
                return problem
        elif f.kind != "index" and not math.isfinite(v):
            return f"{name} {v} is not finite"
        elif f.kind == "length" and v < 0.0:
            return f"{name} {v} is negative"
    return None


def _enum_problem(name: str, value: int, kind: type[Role] | type[Behaviour]) -> str | None:
    if value in {int(m) for m in kind}:
        return None
    allowed = ", ".join(f"{int(m)} ({m.name.lower()})" for m in kind)
    return f"{name} {value} is none of {allowed}"


def twist_problem(name: str, msg: Twist) -> str | None:
    """A velocity command must be finite (the fields a planar robot reads)."""
    return _point_problem(name, msg.linear.x, msg.linear.y) or (
        None if math.isfinite(msg.angular.z) else f"{name} angular.z {msg.angular.z} is "
        "not finite")


def _prey_problem(name: str, prey: int, scenario: Scenario) -> str | None:
    count = len(scenario.target.starts)
    if prey < count:
        return None
    return f"{name} {prey} is not a prey of this scenario (it has {count}: 0 to {count - 1})"


def decision_problem(msg: HunterDecision, scenario: Scenario) -> str | None:
    """A hunter's decision: a robot and prey of the scenario, finite, known role, behaviour."""
    if msg.robot not in scenario.robot_names:
        return f"robot {msg.robot!r} is not a robot of this scenario"
    return (_prey_problem("prey", msg.prey, scenario)
            or _point_problem("virtual_target", msg.virtual_target.x, msg.virtual_target.y)
            or _enum_problem("role", msg.role, Role)
            or _enum_problem("behaviour", msg.behaviour, Behaviour))


def pose_problem(name: str, point: Point, scenario: Scenario,
                 orientation: Sequence[float] = IDENTITY) -> str | None:
    """A robot's or the prey's position: finite, inside the workspace; its yaw finite.

    Nothing of a hunt is ever outside the workspace, so a position outside it (by more
    than a rounding error) is an error, not a position.
    """
    problem = _point_problem(name, *point) or _point_problem(
        f"orientation (z, w) of {name}", *orientation)
    if problem:
        return problem
    ws = scenario.workspace
    slack = 1e-9 * max(ws.x_max - ws.x_min, ws.y_max - ws.y_min)
    x, y = point
    if not (ws.x_min - slack <= x <= ws.x_max + slack
            and ws.y_min - slack <= y <= ws.y_max + slack):
        return (f"{name} ({x}, {y}) is outside the workspace "
                f"[{ws.x_min}, {ws.x_max}] x [{ws.y_min}, {ws.y_max}]")
    return None


def step_problem(msg: Step, scenario: Scenario) -> str | None:
    """A lockstep barrier: its active robots are robots of this scenario, each named once.

    It says of every prey of the scenario whether it is hunted. A real-time step
    (``lockstep`` false) is refused: only lockstep nodes read the steps, and every node of
    a graph must run in the world's mode.
    """
    if not msg.lockstep:
        return ("a real-time step (lockstep is false): the world runs in real time, this "
                "node in lockstep; every node of a graph must use the same mode")
    unknown = [name for name in msg.active if name not in scenario.robot_names]
    if unknown:
        return f"active robots {unknown} are not robots of this scenario"
    if len(set(msg.active)) != len(msg.active):
        return f"active robots {list(msg.active)} name a robot twice"
    return _count_problem("hunted", len(msg.hunted), scenario)


def _count_problem(name: str, count: int, scenario: Scenario) -> str | None:
    """A per-prey array of ``count`` entries: one per prey of the scenario."""
    prey = len(scenario.target.starts)
    if count != prey:
        return f"{name} has {count} entries for the {prey} prey of this scenario"
    return None


def status_problem(msg: HuntStatus, scenario: Scenario) -> str | None:
    """A hunt status: one entry per prey of the scenario in each per-prey array."""
    return (_count_problem("prey_capture_iteration", len(msg.prey_capture_iteration),
                           scenario)
            or _count_problem("prey_positions", len(msg.prey_positions), scenario))


def roles_problem(msg: RoleArray, scenario: Scenario) -> str | None:
    """One pack's role assignment: known robots and roles, its leader among them as the leader.

    Its prey is one of the scenario's, and the packs of the iteration are at least one and
    at most one per prey. Its ring, too (:func:`ring_problem`).
    """
    problem = _prey_problem("prey", msg.prey, scenario)
    if problem:
        return problem
    if not 1 <= msg.packs <= len(scenario.target.starts):
        return (f"packs {msg.packs} is not a pack count of this scenario (1 to "
                f"{len(scenario.target.starts)}, one per prey hunted)")
    roles = {}
    for a in msg.assignments:
        if a.robot not in scenario.robot_names:
            return f"assignment of {a.robot!r}, not a robot of this scenario"
        if a.robot in roles:
            return f"{a.robot} is assigned twice"
        problem = _enum_problem(f"role of {a.robot}", a.role, Role)
        if problem:
            return problem
        roles[a.robot] = Role(a.role)
    if roles.get(msg.leader) is not Role.LEADER:
        return f"leader {msg.leader!r} is not assigned the leader role"
    return ring_problem(msg, scenario)


def ring_problem(msg: RoleArray, scenario: Scenario) -> str | None:
    """The ring of a role assignment: there under ``encircle`` only, finite, a slot each.

    No slot without a ring; with a ring, every assigned robot has a slot, each slot index
    is taken once, and the ring's and slots' values are finite (the radius not negative).
    The strategy is the scenario's: a ring where the scenario plans none (or none where it
    plans one) comes from a coordinator with another configuration.
    """
    slotted = next((a.robot for a in msg.assignments if a.has_slot), None)
    if slotted is not None and not msg.has_ring:
        return f"slot of {slotted} without a ring (has_ring is false)"
    planned = STRATEGIES[scenario.strategy].targeting == "slots"
    if msg.has_ring != planned:
        return (f"has_ring is {str(msg.has_ring).lower()} under strategy "
                f"{scenario.strategy!r}, which plans {'a' if planned else 'no'} ring")
    if not msg.has_ring:
        return None
    problem = _fields_problem(msg, RING_FIELDS)
    if problem:
        return problem
    owners: dict[int, str] = {}
    for a in msg.assignments:
        if not a.has_slot:
            return f"{a.robot} has no slot on the ring"
        problem = _fields_problem(a, SLOT_FIELDS, f" of {a.robot}")
        if problem:
            return problem
        if a.slot in owners:
            return f"slot {a.slot} of {a.robot} is also {owners[a.slot]}'s"
        owners[a.slot] = a.robot
    return None
