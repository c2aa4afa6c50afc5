"""Who else is talking: the publishers on the graph's topics that the design does not expect.

Any node on the domain may publish on any topic (``docs/security.md``). The world and the
coordinator watch the graph: every :data:`WATCH_PERIOD` seconds they list the publishers
of each topic they watch (:func:`expected_publishers`) and report each that is not the
node the design has there, once: a log line, and in the world's summary
(``foreign_publishers``). Two publishers of one expected name (a second hunter started
for the same robot) are reported too. With the policy ``abort`` the first report ends
the node's run with exit code 1 (``graph.foreign_publishers`` of the scenario).

The world also gathers what every node rejected (:class:`Traffic`): each node's guard
reports it on ``/wolfhunt/rejections`` (:class:`~wolfhunt_ros.graph.support.InputGuard`).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from rclpy.node import Node
from std_msgs.msg import String

from ..core.scenario import Scenario
from .support import InputGuard, reader_qos
from .topics import (
    CLOCK,
    PREY_ODOM,
    PREY_POSE,
    REJECTIONS,
    ROBOT_CMD_VEL,
    ROBOT_DECISION,
    ROBOT_ODOM,
    ROBOT_POSE,
    ROLES,
    STATUS,
    STEP,
)

#: Seconds between two looks at the graph: a publisher is named within about this long.
WATCH_PERIOD = 0.25

#: The node name of an endpoint whose node discovery has not told yet (rmw's placeholder).
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
#: Why a node under ``graph.foreign_publishers: abort`` stops: this, then who and where.
FOREIGN_ABORT = "graph.foreign_publishers: abort"

#: Seconds an endpoint may stay without a known node before it is reported as it is.
UNKNOWN_GRACE = 5.0

#: The nodes of the design, as ``(name, namespace)``.
WORLD = ("world", "/")
COORDINATOR = ("coordinator", "/")


def full_name(node: str, namespace: str) -> str:
    """A node's fully qualified name, e.g. ``/robot_1/hunter`` (``/world`` in ``/``)."""
    return f"{namespace.rstrip('/')}/{node}"


def hunter_of(robot: str) -> tuple[str, str]:
    """The hunter node of ``robot``: ``hunter`` in the robot's namespace."""
    return ("hunter", f"/{robot}")


@dataclass(frozen=True, order=True)
class Foreign:
    """A publisher the design does not expect on a topic (as the summary lists it)."""

    topic: str
    node: str
    namespace: str

    def as_dict(self) -> dict[str, str]:
        """The summary's entry: ``topic``, ``node``, ``namespace``."""
        return {"topic": self.topic, "node": self.node, "namespace": self.namespace}

    @property
    def full_name(self) -> str:
        """The node's fully qualified name, e.g. ``/robot_1/hunter``."""
        return full_name(self.node, self.namespace)


def expected_publishers(scenario: Scenario, world: bool = True,
                        poses: bool = True) -> dict[str, tuple[str, str]]:
    """Each watched topic of the graph and the one node the design has publish on it.

    A robot's ``cmd_vel`` and ``decision``: its hunter; the roles: the coordinator. With
    ``world`` (the graph's own), the status, the step and ``/clock``: the world, and with
    ``poses`` too (read from the graph's own topics) every robot's and prey's ``pose`` and
    ``odom``. Another world's (``run_demo.sh --no-world``) are not watched: its node may
    have any name.
    """
    expected: dict[str, tuple[str, str]] = {ROLES.name: COORDINATOR}
    for robot in scenario.robot_names:
        expected[ROBOT_CMD_VEL.of(robot)] = hunter_of(robot)
        expected[ROBOT_DECISION.of(robot)] = hunter_of(robot)
    if not world:
        return expected
    expected.update({STATUS.name: WORLD, STEP.name: WORLD, CLOCK.name: WORLD})
    if not poses:
        return expected
    for robot in scenario.robot_names:
        expected[ROBOT_POSE.of(robot)] = expected[ROBOT_ODOM.of(robot)] = WORLD
    for k in range(len(scenario.target.starts)):
        expected[PREY_POSE.of_prey(k)] = expected[PREY_ODOM.of_prey(k)] = WORLD
    return expected


def foreign_among(topic: str, expected: tuple[str, str],
                  publishers: Iterable[tuple[str, str, bytes]]) -> list[tuple[Foreign, bytes]]:
    """The publishers ``(name, namespace, gid)`` of ``topic`` beyond the one expected.

    Every publisher of another name, and each of the expected name after its first (in
    the order of their endpoints' ids), with its endpoint id.
    """
    foreign, seen = [], False
    for name, namespace, gid in sorted(publishers, key=lambda p: p[2]):
        if (name, namespace) == expected and not seen:
            seen = True
            continue
        foreign.append((Foreign(topic, name, namespace), gid))
    return foreign


class PublisherWatch:
    """A node's watch of the publishers on the topics of ``expected``.

    Each new foreign publisher (a topic and an endpoint) is logged once and kept in
    :attr:`foreign`; ``on_foreign`` is called with it (the node's policy).
    """

    def __init__(self, node: Node, expected: Mapping[str, tuple[str, str]],
                 on_foreign: Callable[[Foreign], None]) -> None:
        self.node = node
        self.expected = dict(expected)
        self.on_foreign = on_foreign
        self.foreign: list[Foreign] = []
        self._known: set[tuple[str, bytes]] = set()
        self._unknown: dict[tuple[str, bytes], float] = {}  # first seen without a node
        node.create_timer(WATCH_PERIOD, self.look)

    def look(self) -> None:
        """List each watched topic's publishers now; report the new foreign ones.

        An endpoint whose node is not known yet (discovery has its endpoint before its
        node's name: ``_NODE_NAME_UNKNOWN_``) waits for a later look, at most
        :data:`UNKNOWN_GRACE` seconds: a DDS participant that names no ROS node is foreign.
        """
        now = time.monotonic()
        for topic, expected in self.expected.items():
            endpoints = []
            for i in self.node.get_publishers_info_by_topic(topic):
                gid = bytes(i.endpoint_gid)
                if i.node_name == UNKNOWN_NODE and \
                        now - self._unknown.setdefault((topic, gid), now) < UNKNOWN_GRACE:
                    continue
                endpoints.append((i.node_name, i.node_namespace, gid))
            for found, gid in foreign_among(topic, expected, endpoints):
                if (topic, gid) not in self._known:
                    self._known.add((topic, gid))
                    self._report(found, expected)

    def _report(self, found: Foreign, expected: tuple[str, str]) -> None:
        if found not in self.foreign:
            self.foreign.append(found)
        if (found.node, found.namespace) == expected:
            what = f"a second node named {found.full_name} publishes on {found.topic}"
            if found.node == "hunter":
                what += f": a second hunter for {found.namespace.strip('/')}? Stop one of them"
        else:
            what = (f"{found.full_name} publishes on {found.topic}, where only "
                    f"{full_name(*expected)} should")
        self.node.get_logger().warn(f"foreign publisher: {what}")
        self.on_foreign(found)


def report_problem(report: Any) -> str | None:
    """Why a rejections report is malformed, or ``None`` (see :class:`InputGuard`)."""
    if not isinstance(report, dict) or not isinstance(report.get("node"), str):
        return "not a JSON object with a node name"
    counts, last = report.get("rejected"), report.get("last")
    if not isinstance(counts, dict) or not all(
            isinstance(k, str) and type(v) is int and v >= 0 for k, v in counts.items()):
        return "rejected is not an object of counts (integers >= 0) per topic"
    if not isinstance(last, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in last.items()):
        return "last is not an object of problems (strings) per topic"
    return None


class Traffic:
    """A node's record of other nodes' traffic: foreign publishers, what every node rejected.

    The rejections are gathered with ``reports`` only (the world). ``on_foreign`` is
    called with each foreign publisher (``abort`` ends the run there).
    """

    def __init__(self, node: Node, guard: InputGuard, expected: Mapping[str, tuple[str, str]],
                 on_foreign: Callable[[Foreign], None], reports: bool = False) -> None:
        self.node = node
        self.guard = guard
        self.watch = PublisherWatch(node, expected, on_foreign)
        self.reports: dict[str, dict[str, Any]] = {}
        if reports:
            # Each node's newest report: as deep as the nodes that may send one.
            node.create_subscription(String, REJECTIONS.name, self._on_report,
                                     reader_qos(REJECTIONS))

    def _on_report(self, msg: String) -> None:
        try:
            report = json.loads(msg.data)
        except ValueError:
            report = None
        if self.guard.accepts(REJECTIONS.name, report_problem(report)):
            self.reports[report["node"]] = report

    def foreign_publishers(self) -> list[dict[str, str]]:
        """The summary's ``foreign_publishers``, in the order they were found."""
        return [f.as_dict() for f in self.watch.foreign]

    def rejected(self) -> list[dict[str, Any]]:
        """The summary's ``rejected``: per node and topic, the count and the last problem.

        This node's own from its guard, the others' from their newest report.
        """
        own = self.guard.report()
        reports = {**self.reports, own["node"]: own}
        return [{"node": node, "topic": topic, "count": count,
                 "last": reports[node]["last"].get(topic, "")}
                for node in sorted(reports)
                for topic, count in sorted(reports[node]["rejected"].items())]
