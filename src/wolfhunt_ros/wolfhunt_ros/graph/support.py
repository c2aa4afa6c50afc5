"""What the nodes share: QoS profiles, the input guard, pose subscriptions, ``main()``.

Their parameters are :mod:`~wolfhunt_ros.graph.params`'.
"""

from __future__ import annotations

import importlib
import json
import math
import signal
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from types import FrameType
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.exceptions import InvalidTopicNameException
from rclpy.executors import Executor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.topic_endpoint_info import TopicEndpointInfo
from rclpy.validate_topic_name import validate_topic_name
from std_msgs.msg import String

from ..core.config import ConfigError
from ..core.prey import prey_name
from ..core.scenario import Scenario
from ..core.types import Point
from .convert import pose_from_cdr, pose_from_msg, step_from_stamp
from .params import BrainParams, ParameterError
from .topics import (
    COMMANDS,
    DECISIONS,
    LATCHED,
    RECORDER_READY,
    REJECTIONS,
    ROBOT_POSE,
    SENSOR,
    STREAM,
    GraphTopic,
    QosSpec,
)
from .validate import pose_problem

#: Longest wait of a finishing node for its last messages to be acknowledged.
FLUSH_SEC = 2.0

#: Shortest time between two reports of a node's rejections (:class:`InputGuard`).
REPORT_PERIOD = 0.5

#: The executor a node process spins (:func:`run_node`). rclpy's EventsExecutor dispatches
#: from C++ instead of rebuilding a wait set in Python at every ``spin_once``, so a
#: lockstep step takes less time and CPU than with the SingleThreadedExecutor.
NodeExecutor = EventsExecutor


def qos_profile(spec: QosSpec, prey_count: int = 1) -> QoSProfile:
    """The rclpy profile of ``spec`` (the topics' QoS, declared in :mod:`.topics`)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=spec.depth_for(prey_count),
        reliability=(ReliabilityPolicy.RELIABLE if spec.reliable
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local
                    else DurabilityPolicy.VOLATILE))


def topic_qos(topic: GraphTopic, prey_count: int = 1) -> QoSProfile:
    """The profile a graph topic is published and subscribed with, in a hunt of that many prey."""
    return qos_profile(topic.qos, prey_count)


#: The least history a node's subscription of commands, roles or status keeps
#: (:func:`reader_qos`): as deep as the streams'.
READER_DEPTH = 100


def reader_qos(topic: GraphTopic, prey_count: int = 1) -> QoSProfile:
    """The profile a node subscribes to a graph topic with: its own, >= READER_DEPTH deep.

    A reader's keep-last history is shared by every writer of the topic: at the depth of
    a latched topic (1) or of the commands (10), messages from any other node that come
    before the node has taken the world's, the coordinator's or the hunter's would push it
    out. The deeper queue keeps it through a burst (a flood faster than the node takes
    its messages still can); a late joiner still gets only the newest of each publisher.
    """
    profile = topic_qos(topic, prey_count)
    profile.depth = max(profile.depth, READER_DEPTH)
    return profile


#: The profiles of :mod:`.topics`, for endpoints that are not of a declared graph topic.
STREAM_QOS = qos_profile(STREAM)
DECISION_QOS = qos_profile(DECISIONS)
LATCHED_QOS = qos_profile(LATCHED)
COMMAND_QOS = qos_profile(COMMANDS)
SENSOR_QOS = qos_profile(SENSOR)
CLOCK_QOS = SENSOR_QOS


def message_class(msgtype: str) -> Any:
    """The Python class of ``pkg/msg/Name`` (or ``pkg/Name``).

    :raises ImportError: the type is malformed or not installed; the message says which.
    """
    parts = msgtype.split("/")
    if len(parts) == 2:
        parts.insert(1, "msg")
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        raise ImportError(f"{msgtype!r} is not a message type name; expected pkg/msg/Name")
    package, _, name = parts
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise ImportError(f"message type {package}/msg/{name} is not installed") from None


def topic_name_problem(name: str) -> str | None:
    """Why ``name`` is not a valid ROS topic name, or ``None``."""
    try:
        validate_topic_name(name)
    except InvalidTopicNameException as exc:
        reason = str(exc).splitlines()[0].removeprefix("Invalid topic name: ").rstrip(":")
        return f"topic {name!r} is not a valid topic name: {reason}"
    return None


def adapted_qos(infos: Sequence[TopicEndpointInfo], depth: int) -> QoSProfile:
    """A subscription QoS that every publisher in ``infos`` is compatible with."""
    reliable = bool(infos) and all(
        i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    latched = bool(infos) and all(
        i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class InputGuard:
    """Counts the messages a node rejects, warns of them (throttled), and reports them.

    The report, the node's counts and last problem per topic, goes out on
    ``/wolfhunt/rejections`` (JSON in a ``std_msgs/String``, latched) at most every
    :data:`REPORT_PERIOD` seconds, for the world's summary.
    """

    def __init__(self, node: Node, throttle_sec: float = 5.0) -> None:
        self.node = node
        self.throttle_sec = throttle_sec
        self.rejected: Counter[str] = Counter()
        self.last: dict[str, str] = {}
        self._report_pub = node.create_publisher(String, REJECTIONS.name,
                                                 qos_profile(REJECTIONS.qos))
        self._sent_at = -math.inf
        self._unsent = False
        node.create_timer(REPORT_PERIOD, self._send)

    def accepts(self, topic: str, problem: str | None) -> bool:
        """Tell whether a message on ``topic`` with ``problem`` (or ``None``) may be used."""
        if problem is None:
            return True
        self.rejected[topic] += 1
        self.last[topic] = problem
        self.node.get_logger().warn(
            f"rejected a message on {topic}: {problem} ({self.rejected[topic]} so far)",
            throttle_duration_sec=self.throttle_sec)
        self._unsent = True
        if time.monotonic() - self._sent_at >= REPORT_PERIOD:
            self._send()
        return False

    def report(self) -> dict[str, Any]:
        """What the node rejected: its full name, the count and last problem per topic."""
        return {"node": self.node.get_fully_qualified_name(),
                "rejected": dict(self.rejected), "last": dict(self.last)}

    def _send(self) -> None:
        if self._unsent:
            self._report_pub.publish(String(data=json.dumps(self.report())))
            self._sent_at, self._unsent = time.monotonic(), False


class StopSignal:
    """A stop request: set by SIGINT or SIGTERM once :meth:`catch` installed it.

    For programs that end their own work cleanly (a node ends its spin loop and tears down
    its executor and node, the recorder closes its bag, the player flushes its publishers);
    pair it with ``rclpy.init(..., signal_handler_options=SignalHandlerOptions.NO)``.
    rclpy's own handlers shut the context down from another thread at once, so that a
    callback running at that moment fails on its next ROS call ("context is invalid"), and
    the exception it leaves can hold the executor, and the node in it, until the
    interpreter's last garbage collection (docs/graph.md, "How a node stops").
    """

    def __init__(self) -> None:
        self.requested = False
        self._before: dict[int, Any] = {}
        self._once = False

    def catch(self, once: bool = False) -> StopSignal:
        """Take SIGINT and SIGTERM as a stop request from now on; return self.

        ``once``: only the first; it gives both signals back what they did before, so
        that a second one acts at once (SIGTERM's default ends the process wherever it
        waits).
        """
        self._once = once
        for s in (signal.SIGINT, signal.SIGTERM):
            self._before[s] = signal.signal(s, self._on_signal)
        return self

    def _on_signal(self, signum: int, frame: FrameType | None) -> None:
        self.requested = True
        if self._once:
            for s, handler in self._before.items():
                signal.signal(s, handler)


PoseCallback = Callable[[str, Point, Point, int | None], None]


def subscribe_poses(node: Node, scenario: Scenario, params: BrainParams,
                    on_pose: PoseCallback, guard: InputGuard,
                    own: str | None = None) -> dict[str, str]:
    """Subscribe to every robot's and the prey's pose, as the node's ``params`` say.

    ``on_pose(who, point, orientation, step)`` gets each checked pose: ``who`` a robot's
    name or a prey's (``target``, ``target_2``, ...), ``orientation`` its yaw quaternion's
    ``(z, w)``, ``step`` the control step of its stamp (``None`` for a plain ``Pose``).
    Robot ``own`` (a hunter's) is read on the node's relative topic ``pose``. Lockstep
    subscribes reliably (every step counts), real time best effort (the newest counts,
    from any publisher). Return each one's topic, remappings applied (``{who: topic}``).
    """
    params.check(len(scenario.target.starts))
    msg_type, pose_type = params.pose_class, params.pose_type
    qos = topic_qos(ROBOT_POSE) if params.lockstep else SENSOR_QOS
    period = scenario.control_period
    topics: dict[str, str] = {}

    def subscribe(who: str, topic: str) -> None:
        try:
            resolved = node.resolve_topic_name(topic)  # remappings applied
        except (InvalidTopicNameException, RuntimeError) as exc:
            raise ParameterError(f"the pose topic of {who}, {topic!r}, is not valid: "
                                 f"{str(exc).splitlines()[0]}") from None
        topics[who] = resolved

        def callback(data: bytes) -> None:
            read = pose_from_cdr(data, pose_type)
            point, orientation, stamp = read if read is not None else pose_from_msg(
                deserialize_message(data, msg_type))
            if guard.accepts(resolved, pose_problem(f"pose of {who}", point, scenario,
                                                    orientation)):
                on_pose(who, point, orientation,
                        None if stamp is None else step_from_stamp(stamp, period))
        node.create_subscription(msg_type, topic, callback, qos, raw=True)

    for name in scenario.robot_names:
        subscribe(name, ROBOT_POSE.leaf if name == own else
                  params.robot_pose_topic.replace("{robot}", name))
    for k in range(len(scenario.target.starts)):
        subscribe(prey_name(k), params.target_pose_topic.replace("{prey}", prey_name(k)))
    return topics


def unmatched_by_recorder(node: Node, publishers: Iterable[Any]) -> list[str]:
    """The topics of ``node``'s ``publishers`` whose writer has not matched a recorder yet.

    A recorder is a node that announces itself on ``/wolfhunt/recorder/ready``. A match is
    made on each side apart, and rclpy counts a writer's matches without naming them: the
    count must reach every reader of the topic the graph shows that can match (its type, a
    compatible QoS), a recorder's among them.
    """
    announcers = {i.node_name for i in node.get_publishers_info_by_topic(RECORDER_READY.name)}
    unmatched = []
    for publisher in publishers:
        msg_type, offered = publisher.msg_type, publisher.qos_profile
        ours = f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"
        readers = [r for r in node.get_subscriptions_info_by_topic(publisher.topic_name)
                   if r.topic_type == ours and _can_match(offered, r.qos_profile)]
        if not (any(r.node_name in announcers for r in readers)
                and publisher.get_subscription_count() >= len(readers)):
            unmatched.append(publisher.topic_name)
    return unmatched


def _can_match(offered: QoSProfile, requested: QoSProfile) -> bool:
    """Whether a reader asking ``requested`` can match a writer offering ``offered``.

    By the two policies the graph's nodes set: a reliable reader does not match a
    best-effort writer, nor a transient-local reader a volatile one. (rclpy's
    ``qos_check_compatible`` misreads a discovered endpoint's infinite deadline and lease
    as set ones.)
    """
    return not (offered.reliability == ReliabilityPolicy.BEST_EFFORT
                and requested.reliability == ReliabilityPolicy.RELIABLE) \
        and not (offered.durability == DurabilityPolicy.VOLATILE
                 and requested.durability == DurabilityPolicy.TRANSIENT_LOCAL)


def flush_publishers(node: Node, timeout_sec: float = FLUSH_SEC) -> bool:
    """Wait until every subscriber has acknowledged what ``node`` published (bounded).

    A node that ends its run calls this before it goes, so that its last messages still
    reach the world and the recorder. Tell whether all were acknowledged in time.
    """
    deadline = time.monotonic() + timeout_sec
    acked = True
    for publisher in node.publishers:
        left = max(deadline - time.monotonic(), 0.0)
        acked = publisher.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and acked
    return acked


def spin_while(executor: Executor, keep_going: Callable[[], bool], period: float = 0.1,
               context: Context | None = None) -> None:
    """Spin ``executor`` while ``keep_going()`` says so and ROS is up (``context``'s).

    The one spin loop of the nodes and the tools: ``keep_going`` is asked before each
    ``spin_once`` of at most ``period`` seconds. (The EventsExecutor's ``spin()`` does not
    return on SIGTERM with these wheels; a ``spin_once`` loop does.)
    """
    while rclpy.ok(context=context) and keep_going():
        executor.spin_once(timeout_sec=period)


def run_node(factory: Callable[[], Node], args: Sequence[str] | None, program: str) -> int:
    """The Jazzy ``main()``: init, spin until the node is done or a signal, shut down.

    A node ends its own run by setting its ``finished`` attribute (the world does when the
    hunt is over, the others when they hear it); its ``exit_code`` attribute, if any, is
    the process's. The first SIGINT or SIGTERM ends the spin loop (a :class:`StopSignal`);
    then the node is destroyed, the executor shut down (which lets the node go) and the
    context shut down, in that order and each even if the one before failed, so that the
    node and its DDS participant are gone before ``main()`` returns. A second signal acts
    as if none were caught. A bad parameter or configuration ends the process with exit
    code 2 and a one-line message, ``<program>: error: ...``, never a traceback.
    """
    stop = StopSignal().catch(once=True)
    rclpy.init(args=None if args is None else list(args),
               signal_handler_options=SignalHandlerOptions.NO)
    node: Node | None = None
    executor: Executor | None = None
    code = 0
    try:
        node = factory()
        executor = NodeExecutor()
        executor.add_node(node)
        spin_while(executor, lambda: not (stop.requested or getattr(node, "finished", False)))
        if not stop.requested:
            flush_publishers(node)
        code = getattr(node, "exit_code", 0)
    except (ParameterError, ConfigError) as exc:
        print(f"{program}: error: {exc}", file=sys.stderr)
        code = 2
    except KeyboardInterrupt:  # a second SIGINT
        code = getattr(node, "exit_code", 0) if node is not None else 0
    finally:
        try:
            if node is not None:
                node.destroy_node()  # the world stops its tick thread, writes its results
        finally:
            try:
                if executor is not None:
                    executor.shutdown()  # it holds the node: only now is the node destroyed
            finally:
                rclpy.try_shutdown()
    return code
