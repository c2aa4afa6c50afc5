"""Conversions between the core's plain values and ROS messages: pure functions only.

Each is named after what it makes: ``X_to_msg`` a message (``X_to_cdr`` its serialised
bytes) from the core's values, ``X_from_msg`` (``X_from_cdr``) the core's values from one.

Positions travel as ``float64`` message fields, so every conversion here is exact: a value
that goes through a message comes back bit for bit.

A robot's or the prey's pose arrives as one of :data:`POSE_TYPES`: a plain
``geometry_msgs/Pose`` (no stamp), a ``geometry_msgs/PoseStamped`` or a
``nav_msgs/Odometry``; in lockstep the stamp is the sim time of the pose's step
(:func:`sim_time_to_msg`, :func:`step_from_stamp`).

The checks of a received message are :mod:`~wolfhunt_ros.graph.validate`'s.

Under the ``encircle`` strategy a ``RoleArray`` also carries the ring of
:class:`~wolfhunt_ros.core.types.Ring` and each ``RoleAssignment`` its robot's
:class:`~wolfhunt_ros.core.types.Slot`; :data:`RING_FIELDS` and :data:`SLOT_FIELDS` say
which message field holds which attribute, so that a new attribute is one more line there
(and one more field in the ``.msg`` file).
"""

from __future__ import annotations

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

from ..core.drive import TwistFields
from ..core.packs import PackRoles, Packs, Reported
from ..core.trust import EndClaim
from ..core.types import Array, Point, Ring, Slot
from ..core.world import CaptureResult, World
from ..core.wsa import Behaviour, Decision, Role, RoleState, behaviour_of, fitness

FRAME = "map"


def sim_time_ns(step: int, control_period: float) -> int:
    """The sim time of control step ``step`` in nanoseconds."""
    return round(step * control_period * 1e9)


def sim_time_to_msg(step: int, control_period: float) -> Time:
    """The sim time of control step ``step`` as a ROS time."""
    nanoseconds = sim_time_ns(step, control_period)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def header_to_msg(step: int, control_period: float) -> Header:
    """A ``map``-frame header stamped with the sim time of ``step``."""
    return Header(stamp=sim_time_to_msg(step, control_period), frame_id=FRAME)


def step_from_stamp(stamp_ns: int, control_period: float) -> int:
    """The control step of the sim time ``stamp_ns`` nanoseconds (:func:`sim_time_to_msg`)."""
    return round(stamp_ns / (control_period * 1e9))


#: The message types a pose may arrive as (the hunters' and coordinator's ``pose_type``).
POSE_TYPES: dict[str, type] = {"pose": Pose, "pose_stamped": PoseStamped,
                               "odometry": Odometry}


#: The yaw quaternion ``(z, w)`` of heading 0, the orientation of a holonomic robot's pose.
IDENTITY = (0.0, 1.0)
Orientation = tuple[float, float]
"""A pose's yaw quaternion ``(z, w)``: ``(0, 0, z, w)`` is its orientation."""
def pose_to_msg(point: Sequence[float], orientation: Sequence[float] = IDENTITY) -> Pose:
    """A pose at ``point`` (z = 0) with the yaw quaternion ``orientation`` ``(z, w)``."""
    pose = Pose()
    pose.position.x = float(point[0])
    pose.position.y = float(point[1])
    pose.orientation.z = float(orientation[0])
    pose.orientation.w = float(orientation[1])
    return pose


def odometry_to_msg(point: Sequence[float], twist: Sequence[float], step: int,
                    control_period: float, child_frame: str,
                    orientation: Sequence[float] = IDENTITY) -> Odometry:
    """The odometry of a body at ``point`` with ``orientation``, at ``step``.

    The pose is in the ``map`` frame; ``twist`` is ``(linear.x, linear.y, angular.z)`` in
    the body's frame ``child_frame``, as ``nav_msgs/Odometry`` wants it.
    """
    msg = Odometry(header=header_to_msg(step, control_period), child_frame_id=child_frame)
    msg.pose.pose = pose_to_msg(point, orientation)
    msg.twist.twist = twist_to_msg(twist)
    return msg


def pose_from_msg(msg: Pose | PoseStamped | Odometry) -> tuple[Point, Orientation, int | None]:
    """The position, yaw quaternion and stamp (ns; ``Pose``: none) of a pose message."""
    stamp = None
    if isinstance(msg, Odometry | PoseStamped):
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        msg = msg.pose.pose if isinstance(msg, Odometry) else msg.pose
    return point_from_msg(msg), (msg.orientation.z, msg.orientation.w), stamp


#: The byte order of each plain-CDR encapsulation (XCDR1, big and little endian).
_CDR_ORDER = {b"\x00\x00": ">", b"\x00\x01": "<"}
#: Strings before the pose in each of :data:`POSE_TYPES`: a header's frame, a child frame.
_STRINGS_BEFORE_POSE = {"pose": 0, "pose_stamped": 1, "odometry": 2}


def pose_from_cdr(data: bytes, pose_type: str
                  ) -> tuple[Point, Orientation, int | None] | None:
    """What :func:`pose_from_msg` reads, from a serialised pose without building the message.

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


def odometry_to_cdr(point: Sequence[float], twist: Sequence[float], stamp_ns: int,
                    child_frame: str, orientation: Sequence[float] = IDENTITY) -> bytes:
    """:func:`odometry_to_msg` already serialised (plain CDR, little endian), for ``publish``.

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


def point_from_msg(pose: Pose) -> Point:
    """The planar position of a pose."""
    return (pose.position.x, pose.position.y)


def point_to_msg(point: Sequence[float]) -> PointMsg:
    """A ``geometry_msgs/Point`` at ``point``."""
    return PointMsg(x=float(point[0]), y=float(point[1]), z=0.0)


def twist_to_msg(fields: Sequence[float]) -> Twist:
    """A twist of ``(linear.x, linear.y, angular.z)`` (see core ``drive.Drive.twist_fields``)."""
    twist = Twist()
    twist.linear.x = float(fields[0])
    twist.linear.y = float(fields[1])
    twist.angular.z = float(fields[2])
    return twist


def twist_from_msg(twist: Twist) -> TwistFields:
    """The fields of a twist a planar robot reads: ``(linear.x, linear.y, angular.z)``."""
    return (twist.linear.x, twist.linear.y, twist.angular.z)


def step_to_msg(step: int, iteration: int, decision: bool, active: Sequence[str] | None,
                hunted: Sequence[bool], control_period: float) -> Step:
    """The world's step ``step``: a lockstep barrier naming ``active``.

    ``active`` ``None``: a real-time step, for which nobody is waited for. ``hunted``: per
    prey, whether it is still hunted.
    """
    return Step(header=header_to_msg(step, control_period), step=step, iteration=iteration,
                decision=decision, lockstep=active is not None, active=list(active or ()),
                hunted=[bool(h) for h in hunted])


def decision_to_msg(robot: str, iteration: int, decision: Decision, prey: int,
                    stamp: Time) -> HunterDecision:
    """A hunter's decision of ``iteration``, hunting prey ``prey``."""
    return HunterDecision(
        header=Header(stamp=stamp, frame_id=FRAME), robot=robot, iteration=iteration,
        role=int(decision.role), behaviour=int(decision.behaviour),
        virtual_target=point_to_msg(decision.virtual_target), prey=prey)


def decision_from_msg(msg: HunterDecision) -> Reported:
    """What a hunter reports: its prey and its decision."""
    return msg.prey, Decision(Role(msg.role), Behaviour(msg.behaviour),
                              (msg.virtual_target.x, msg.virtual_target.y))


def status_to_msg(world: World, capture: CaptureResult | None, packs: Packs | None,
                  finished: bool, control_period: float, aborted: bool = False) -> HuntStatus:
    """The hunt's status: running, captured, at its limit or aborted, and each prey's capture.

    ``capture`` is the first hunted pack's at the last decision, ``packs`` its packs;
    ``finished`` whether the hunt is over, ``aborted`` whether it was stopped. The
    top-level capture fields describe the last capture, once every prey is caught (with
    one prey: the capture).
    """
    captured = all(caught is not None for caught in world.caught)
    if aborted:
        state = HuntStatus.ABORTED
    elif captured:
        state = HuntStatus.CAPTURED
    elif finished:
        state = HuntStatus.ITERATION_LIMIT
    else:
        state = HuntStatus.RUNNING
    last = max(range(len(world.targets)), key=lambda k: (world.caught[k] or 0, k))
    return HuntStatus(
        header=header_to_msg(world.step, control_period), state=state,
        iteration=world.iteration, step=world.step, captured=captured,
        capture_iteration=world.caught[last] if captured else -1,
        capture_position=point_to_msg(world.targets[last] if captured else (0.0, 0.0)),
        leader=packs.first.leader if packs else "",
        encircling=list(capture.encircling) if capture else [],
        best_cost=world.best_cost(),
        prey_capture_iteration=[-1 if c is None else c for c in world.caught],
        prey_positions=[point_to_msg(t) for t in world.targets])


#: The end states of a status, by the name of :class:`~wolfhunt_ros.core.trust.EndClaim`.
END_STATES = {HuntStatus.CAPTURED: "captured", HuntStatus.ITERATION_LIMIT: "iteration_limit",
              HuntStatus.ABORTED: "aborted"}


def end_claim_from_msg(status: HuntStatus) -> EndClaim | None:
    """What a status claims of the hunt's end (``None``: it runs on).

    The prey it says caught, in the order of their capture (the last caught last).
    """
    state = END_STATES.get(status.state)
    if state is None:
        return None
    caught = sorted((iteration, k) for k, iteration in enumerate(status.prey_capture_iteration)
                    if iteration >= 0)
    return EndClaim(state, status.iteration, tuple(
        (status.prey_positions[k].x, status.prey_positions[k].y) for _, k in caught))


def hunted_from_msg(status: HuntStatus) -> list[bool]:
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
        setattr(msg, f.msg, point_to_msg(v) if f.kind == "point"
                else int(v) if f.kind == "index" else float(v))


def _read_fields(msg: Any, fields: Sequence[MsgField]) -> dict[str, Any]:
    values = {}
    for f in fields:
        v = getattr(msg, f.msg)
        values[f.core] = (v.x, v.y) if f.kind == "point" else v
    return values


def roles_to_msg(roles: RoleState, iteration: int, step: int, names: Sequence[str],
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
    msg = RoleArray(header=header_to_msg(step, control_period), iteration=iteration, step=step,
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
