"""The scene as ``visualization_msgs`` markers, built from core values (pure functions).

Every marker keeps a fixed ``(ns, id)`` for the whole run and is re-sent with action ADD
(which RViz treats as modify), so a viewer updates it in place; nothing is ever cleared
and redrawn.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point as PointMsg
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from .core.config import Scenario
from .core.wsa import Point, Role

ROLE_COLOURS: Mapping[Role | None, tuple[float, float, float]] = {
    Role.LEADER: (0.85, 0.1, 0.1),
    Role.FOLLOWER: (0.1, 0.35, 0.85),
    Role.ANTAGONIST: (0.95, 0.6, 0.0),
    None: (0.5, 0.5, 0.5),
}
PREY_COLOUR = (0.1, 0.7, 0.2)
ROBOT_HEIGHT = 0.3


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


def scene_markers(
    scenario: Scenario,
    stamp: Time,
    positions: Sequence[Point],
    roles: Mapping[str, Role],
    target: Point,
    virtual_targets: Mapping[str, Point],
    trails: Mapping[str, Sequence[Point]],
    capture_position: Point | None,
) -> MarkerArray:
    """Obstacles, robots coloured by role, the prey, trails, virtual targets, the capture.

    ``trails`` maps each robot name (and ``"target"``) to its recent positions.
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
    markers.append(_marker(stamp, "target", 0, Marker.SPHERE, target, (0.4, 0.4, 0.4),
                           PREY_COLOUR))
    for i, name in enumerate([*scenario.robot_names, "target"]):
        trail = _marker(stamp, "trails", i, Marker.LINE_STRIP, (0.0, 0.0), (0.05, 0.0, 0.0),
                        PREY_COLOUR if name == "target" else ROLE_COLOURS[roles.get(name)],
                        0.6)
        trail.pose.position.z = 0.0
        trail.points = [PointMsg(x=float(p[0]), y=float(p[1]), z=0.0)
                        for p in trails.get(name, ())]
        markers.append(trail)
    if capture_position is not None:
        r = 2.0 * scenario.capture.radius
        markers.append(_marker(stamp, "capture", 0, Marker.CYLINDER, capture_position,
                               (r, r, 0.02), (1.0, 0.9, 0.0), 0.35))
    return MarkerArray(markers=markers)
