"""The scene as ``visualization_msgs`` markers, built from core values (pure functions).

Every marker keeps a fixed ``(ns, id)`` for the whole run and is re-sent with action ADD
(which RViz treats as modify), so a viewer updates it in place; nothing is ever cleared
and redrawn. Each prey has its own sphere, trail and capture disc (id: the prey's index;
its trail's after the robots'). The rings' markers (strategy ``encircle``, one ring per
pack, id the pack's prey index) are there only once there is a ring; a robot's slot
markers are sent with action DELETE while no ring has a slot for it, and a ring's while
its prey has none (caught).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from builtin_interfaces.msg import Time
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from ..core.drive import yaw_quaternions
from ..core.prey import prey_name
from ..core.scenario import Scenario
from ..core.types import Point, Ring
from ..core.wsa import Role
from .convert import point_to_msg

ROLE_COLOURS: Mapping[Role | None, tuple[float, float, float]] = {
    Role.LEADER: (0.85, 0.1, 0.1),
    Role.FOLLOWER: (0.1, 0.35, 0.85),
    Role.ANTAGONIST: (0.95, 0.6, 0.0),
    None: (0.5, 0.5, 0.5),
}
PREY_COLOUR = (0.1, 0.7, 0.2)
RING_COLOUR = (0.55, 0.35, 0.85)
#: The escape slot (index 0) and the escape-bearing arrow.
ESCAPE_COLOUR = (0.9, 0.0, 0.55)
ROBOT_HEIGHT = 0.3
#: Points of the ring's line strip (the first repeated at the end to close it).
RING_SEGMENTS = 72
#: How far the escape arrow reaches beyond the ring, in distance units.
ESCAPE_ARROW_BEYOND = 0.6
#: A diff-drive robot's heading arrow: its length, in robot radii.
HEADING_ARROW_RADII = 2.5


def _colour(rgb: tuple[float, float, float], alpha: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)


def _marker(stamp: Time, ns: str, marker_id: int, kind: int, at: Point, scale: tuple[float,
            float, float], rgb: tuple[float, float, float], alpha: float = 1.0) -> Marker:
    marker = Marker(header=Header(stamp=stamp, frame_id="map"), ns=ns, id=marker_id,
                    type=kind, action=Marker.ADD)
    marker.pose.position.x, marker.pose.position.y = float(at[0]), float(at[1])
    marker.pose.position.z = scale[2] / 2.0
    marker.scale.x, marker.scale.y, marker.scale.z = scale
    marker.color = _colour(rgb, alpha)
    return marker


def _lines(stamp: Time, ns: str, marker_id: int, kind: int, points: Sequence[Point],
           width: float, rgb: tuple[float, float, float], alpha: float = 1.0) -> Marker:
    """A marker drawn through ``points`` (map coordinates), e.g. a line strip or an arrow."""
    marker = _marker(stamp, ns, marker_id, kind, (0.0, 0.0), (width, 0.0, 0.0), rgb, alpha)
    marker.pose.position.z = 0.0
    marker.points = [point_to_msg(p) for p in points]
    return marker


def _delete(stamp: Time, namespaces: Sequence[str], marker_id: int) -> list[Marker]:
    return [Marker(header=Header(stamp=stamp, frame_id="map"), ns=ns, id=marker_id,
                   action=Marker.DELETE) for ns in namespaces]


def ring_markers(stamp: Time, rings: Mapping[int, Ring], prey_count: int,
                 names: Sequence[str], positions: Sequence[Point]) -> list[Marker]:
    """Each pack's ring (a circle) and escape bearing (an arrow), each robot's slot and line.

    ``rings`` maps a prey's index to its pack's ring; the ring and arrow have that index
    as id, and a prey without a ring has both deleted. The slot sphere and the line from
    the robot to it have the robot's index as id; slot 0 (the escape slot) has the escape
    colour. A robot without a slot on any ring has both deleted.
    """
    markers: list[Marker] = []
    for k in range(prey_count):
        ring = rings.get(k)
        if ring is None:
            markers += _delete(stamp, ("ring", "escape"), k)
            continue
        cx, cy = ring.centre
        circle = [(cx + ring.radius * math.cos(2.0 * math.pi * j / RING_SEGMENTS),
                   cy + ring.radius * math.sin(2.0 * math.pi * j / RING_SEGMENTS))
                  for j in range(RING_SEGMENTS)]
        circle.append(circle[0])  # closed exactly (cos, sin of 2π are not those of 0)
        reach = ring.radius + ESCAPE_ARROW_BEYOND
        tip = (cx + reach * math.cos(ring.escape), cy + reach * math.sin(ring.escape))
        arrow = _lines(stamp, "escape", k, Marker.ARROW, [ring.centre, tip], 0.06,
                       ESCAPE_COLOUR)
        arrow.scale.y, arrow.scale.z = 0.15, 0.25  # head diameter and length
        markers += [_lines(stamp, "ring", k, Marker.LINE_STRIP, circle, 0.04, RING_COLOUR,
                           0.8), arrow]
    for i, name in enumerate(names):
        slot = next((r.slots[name] for r in rings.values() if name in r.slots), None)
        if slot is None:
            markers += _delete(stamp, ("slots", "slot_lines"), i)
            continue
        rgb = ESCAPE_COLOUR if slot.index == 0 else RING_COLOUR
        markers.append(_marker(stamp, "slots", i, Marker.SPHERE, slot.point, (0.25, 0.25, 0.25),
                               rgb, 0.8))
        markers.append(_lines(stamp, "slot_lines", i, Marker.LINE_STRIP,
                              [positions[i], slot.point], 0.02, rgb, 0.6))
    return markers


def scene_markers(
    scenario: Scenario,
    stamp: Time,
    positions: Sequence[Point],
    roles: Mapping[str, Role],
    targets: Sequence[Point],
    virtual_targets: Mapping[str, Point],
    trails: Mapping[str, Sequence[Point]],
    captures: Sequence[Point | None],
    rings: Mapping[int, Ring] | None = None,
    headings: Sequence[float] | None = None,
) -> MarkerArray:
    """Obstacles, robots coloured by role, the prey, trails, virtual targets, the captures.

    ``targets`` are the prey's positions and ``captures`` where each was caught (``None``
    while hunted); ``trails`` maps each robot's and prey's name (``target``, ``target_2``,
    ...) to its recent positions. With ``rings`` (strategy ``encircle``; prey index to its
    pack's ring), also :func:`ring_markers`. With ``headings`` (diff_drive robots,
    radians), also an arrow along each robot's heading (namespace ``headings``, id the
    robot's index, on top of its body, oriented by the yaw quaternion its pose carries).
    """
    markers: list[Marker] = []
    for i, obstacle in enumerate(scenario.obstacles):
        d = 2.0 * obstacle.radius
        markers.append(_marker(stamp, "obstacles", i, Marker.CYLINDER, obstacle.center,
                               (d, d, 1.0), (0.4, 0.4, 0.4)))
    d_robot = 2.0 * scenario.robot.radius
    for i, name in enumerate(scenario.robot_names):
        rgb = ROLE_COLOURS[roles.get(name)]
        markers.append(_marker(stamp, "robots", i, Marker.CYLINDER, positions[i],
                               (d_robot, d_robot, ROBOT_HEIGHT), rgb))
        label = _marker(stamp, "labels", i, Marker.TEXT_VIEW_FACING, positions[i],
                        (0.0, 0.0, 0.4), (1.0, 1.0, 1.0))
        label.pose.position.z = 0.8
        role = roles.get(name)
        label.text = f"{name} ({role.label if role is not None else '-'})"
        markers.append(label)
        if name in virtual_targets:
            markers.append(_marker(stamp, "virtual_targets", i, Marker.CUBE,
                                   virtual_targets[name], (0.2, 0.2, 0.05), rgb, 0.7))
        if headings is not None:
            arrow = _marker(stamp, "headings", i, Marker.ARROW, positions[i],
                            (HEADING_ARROW_RADII * scenario.robot.radius, 0.08, 0.08), rgb)
            arrow.pose.position.z = ROBOT_HEIGHT + 0.05
            (z, w), = yaw_quaternions(np.array([headings[i]], dtype=np.float64)).tolist()
            arrow.pose.orientation.z, arrow.pose.orientation.w = z, w
            markers.append(arrow)
    for k, target in enumerate(targets):
        markers.append(_marker(stamp, "target", k, Marker.SPHERE, target, (0.4, 0.4, 0.4),
                               PREY_COLOUR))
    for i, name in enumerate(scenario.robot_names):
        markers.append(_lines(stamp, "trails", i, Marker.LINE_STRIP, trails.get(name, ()),
                              0.05, ROLE_COLOURS[roles.get(name)], 0.6))
    for k in range(len(targets)):
        markers.append(_lines(stamp, "trails", len(scenario.robot_names) + k,
                              Marker.LINE_STRIP, trails.get(prey_name(k), ()), 0.05,
                              PREY_COLOUR, 0.6))
    r = 2.0 * scenario.capture.radius
    for k, capture in enumerate(captures):
        if capture is not None:
            markers.append(_marker(stamp, "capture", k, Marker.CYLINDER, capture,
                                   (r, r, 0.02), (1.0, 0.9, 0.0), 0.35))
    if rings:
        markers += ring_markers(stamp, rings, len(targets), scenario.robot_names, positions)
    return MarkerArray(markers=markers)
