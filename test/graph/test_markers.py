"""The scene markers: under encircle, the ring, its escape bearing and every robot's slot."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from rclpy.executors import SingleThreadedExecutor
from visualization_msgs.msg import Marker, MarkerArray

from ros_testing import spin_until
from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    scenario_to_dict,
    with_hunt_overrides,
)
from wolfhunt_ros.core.coordinator import Coordinator
from wolfhunt_ros.graph.markers import ESCAPE_COLOUR, scene_markers
from wolfhunt_ros.graph.support import topic_qos
from wolfhunt_ros.graph.topics import MARKERS
from wolfhunt_ros.nodes import world as world_node
from wolfhunt_ros.nodes.inprocess import build_graph

WAIT_SEC = 120.0
PAPER = load_scenario(default_scenario_path())
ENCIRCLE = with_hunt_overrides(PAPER, "encircle", None, None)
NAMES = PAPER.robot_names
POSITIONS = [r.start for r in PAPER.robots]
RING_NAMESPACES = {"ring", "escape", "slots", "slot_lines"}


def first_ring():
    roles = Coordinator(ENCIRCLE).assign(NAMES, np.array(POSITIONS), PAPER.target.start)
    assert roles.ring is not None
    return roles


def markers(roles, ring):
    return scene_markers(PAPER, Time(sec=3), POSITIONS, roles.roles, [PAPER.target.start],
                         {}, {}, [None], {0: ring} if ring else None).markers


def by_ns(found, ns):
    return {m.id: m for m in found if m.ns == ns}


def xy(point):
    return (point.x, point.y)


def test_the_markers_hold_the_ring_its_escape_bearing_and_every_slot():
    roles = first_ring()
    ring = roles.ring
    found = markers(roles, ring)
    (circle,) = by_ns(found, "ring").values()
    assert circle.type == Marker.LINE_STRIP and len(circle.points) > 16
    assert xy(circle.points[0]) == xy(circle.points[-1])  # closed
    for p in circle.points:
        assert math.isclose(math.dist(xy(p), ring.centre), ring.radius, rel_tol=1e-12)
    (arrow,) = by_ns(found, "escape").values()
    assert arrow.type == Marker.ARROW and xy(arrow.points[0]) == ring.centre
    tip = xy(arrow.points[1])
    assert math.isclose(math.atan2(tip[1] - ring.centre[1], tip[0] - ring.centre[0]),
                        ring.escape, abs_tol=1e-12)
    assert math.dist(tip, ring.centre) > ring.radius  # it points out through the ring
    slots, lines = by_ns(found, "slots"), by_ns(found, "slot_lines")
    assert sorted(slots) == sorted(lines) == list(range(len(NAMES)))
    for i, name in enumerate(NAMES):
        slot = ring.slots[name]
        assert slots[i].type == Marker.SPHERE and slots[i].action == Marker.ADD
        assert xy(slots[i].pose.position) == slot.point
        assert [xy(p) for p in lines[i].points] == [POSITIONS[i], slot.point]
        escape = (slots[i].color.r, slots[i].color.g, slots[i].color.b) == ESCAPE_COLOUR
        assert escape == (slot.index == 0), f"{name}'s slot {slot.index}"


def test_without_a_ring_there_are_no_ring_markers_and_a_robot_without_slot_has_none():
    roles = first_ring()
    assert not RING_NAMESPACES & {m.ns for m in markers(roles, None)}
    # robot_3 inactive: the ring has no slot for it, its slot markers are deleted
    partial = dataclasses.replace(roles.ring, slots={
        n: s for n, s in roles.ring.slots.items() if n != "robot_3"})
    found = markers(roles, partial)
    for ns in ("slots", "slot_lines"):
        actions = {i: m.action for i, m in by_ns(found, ns).items()}
        assert actions == {0: Marker.ADD, 1: Marker.ADD, 2: Marker.DELETE, 3: Marker.ADD}


def test_the_world_draws_the_coordinators_ring(ros_context, tmp_path):
    config = tmp_path / "encircle.yaml"
    config.write_text(yaml.safe_dump(scenario_to_dict(ENCIRCLE)))
    graph = build_graph(ros_context, str(config), 0, {"max_iterations": 3})
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        graph.add_to(executor)
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC), "no end"
        latest = graph.coordinator.coordinator.roles
        # the latched roles reach the world, which keeps their ring for its markers
        assert spin_until(executor, lambda: graph.world.rings == {0: latest.ring},
                          WAIT_SEC), \
            f"the world's rings {graph.world.rings} are not the coordinator's {latest.ring}"
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    assert latest.ring is not None
    assert graph.world.guard.rejected == {}


def test_diff_drive_robots_get_an_arrow_along_their_heading():
    roles = first_ring()
    headings = [0.0, math.pi / 2, -2.0, math.pi]
    found = scene_markers(PAPER, Time(sec=3), POSITIONS, roles.roles, [PAPER.target.start],
                          {}, {}, [None], None, headings).markers
    arrows = by_ns(found, "headings")
    assert sorted(arrows) == list(range(len(NAMES)))
    for i, heading in enumerate(headings):
        arrow = arrows[i]
        assert arrow.type == Marker.ARROW and xy(arrow.pose.position) == POSITIONS[i]
        q = arrow.pose.orientation
        assert (q.x, q.y) == (0.0, 0.0)
        assert (q.z, q.w) == (math.sin(heading / 2), math.cos(heading / 2))
        assert arrow.scale.x == pytest.approx(2.5 * PAPER.robot.radius)
    # holonomic robots (no headings) have none, and the rest is the same either way
    plain = markers(roles, None)
    assert "headings" not in {m.ns for m in plain}
    assert [m for m in found if m.ns != "headings"] == plain


def test_each_prey_has_its_own_markers_and_each_pack_its_ring():
    # Two prey, robots 1-2 around the first and 3-4 around the second; the first is caught.
    roles = first_ring()
    ring = roles.ring
    first = dataclasses.replace(ring, slots={n: ring.slots[n] for n in NAMES[:2]})
    second = dataclasses.replace(ring, centre=(15.0, 15.0), escape=0.5,
                                 slots={n: ring.slots[n] for n in NAMES[2:]})
    targets = [(4.0, 4.0), (15.0, 15.0)]
    trails = {"target": [(4.0, 3.0), (4.0, 4.0)], "target_2": [(15.0, 14.0)]}

    def drawn(rings, captures):
        return scene_markers(PAPER, Time(sec=3), POSITIONS, roles.roles, targets, {}, trails,
                             captures, rings).markers

    found = drawn({0: first, 1: second}, [None, None])
    spheres = by_ns(found, "target")
    assert {k: xy(m.pose.position) for k, m in spheres.items()} == dict(enumerate(targets))
    prey_trails = {k - len(NAMES): [xy(p) for p in m.points]
                   for k, m in by_ns(found, "trails").items() if k >= len(NAMES)}
    assert prey_trails == {0: trails["target"], 1: trails["target_2"]}
    assert not by_ns(found, "capture")
    assert {k: xy(m.points[0]) for k, m in by_ns(found, "ring").items()} == {
        0: (ring.centre[0] + ring.radius, ring.centre[1]), 1: (15.0 + ring.radius, 15.0)}
    assert {k: xy(m.points[0]) for k, m in by_ns(found, "escape").items()} == {
        0: ring.centre, 1: (15.0, 15.0)}
    slots = by_ns(found, "slots")  # one per robot, from its own pack's ring
    assert {i: xy(m.pose.position) for i, m in slots.items()} == {
        i: ring.slots[n].point for i, n in enumerate(NAMES)}
    # The first prey caught: its disc is drawn, its ring deleted, the second pack goes on.
    found = drawn({1: second}, [targets[0], None])
    assert {k: xy(m.pose.position) for k, m in by_ns(found, "capture").items()} == {
        0: targets[0]}
    for ns in ("ring", "escape"):
        assert {k: m.action for k, m in by_ns(found, ns).items()} == {
            0: Marker.DELETE, 1: Marker.ADD}
    assert {i: m.action for i, m in by_ns(found, "slots").items()} == {
        0: Marker.DELETE, 1: Marker.DELETE, 2: Marker.ADD, 3: Marker.ADD}


@pytest.mark.parametrize("watched", [True, False], ids=["a subscriber", "none"])
def test_the_world_draws_its_markers_only_while_someone_subscribes(ros_context, ros_node,
                                                                  monkeypatch, watched):
    drawn, received = [], []

    def counted(*args, **kwargs):
        drawn.append(True)
        return scene_markers(*args, **kwargs)

    monkeypatch.setattr(world_node, "scene_markers", counted)
    viewer = ros_node("viewer")
    if watched:
        viewer.create_subscription(MarkerArray, MARKERS.name, received.append,
                                   topic_qos(MARKERS))
    graph = build_graph(ros_context, str(default_scenario_path()), 0, {"max_iterations": 3})
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        graph.add_to(executor)
        executor.add_node(viewer)
        assert spin_until(executor, lambda: graph.world.finished and (
            bool(received) or not watched), WAIT_SEC), "no end, or no markers"
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    assert bool(drawn) == watched
