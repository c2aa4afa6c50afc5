"""``wolfhunt-record``: record topics to a rosbag2 bag (MCAP), as ``ros2 bag record`` does.

Messages are taken as raw bytes (``raw=True`` subscriptions, no deserialisation) and
written with their receive time. Each topic is subscribed with the QoS its publishers
offer (reliable if they all are, transient-local if they all are), so latched topics are
recorded from their last message. Topics are looked up in the graph every
``--discovery-period`` seconds; a topic is recorded from when it is found.

With ``--require``, the recorder announces on ``/wolfhunt/recorder/ready`` (latched
``std_msgs/Bool``) once every required topic has a matched publisher and every publisher
of a recorded topic is matched. The world, started with ``wait_for_recorder:=true``, waits
for that before its first step, so a lockstep run loses nothing (``run_demo.sh`` does
this).

On SIGINT or SIGTERM it takes what is still queued, closes the bag (index, footer,
``metadata.yaml``) and exits 0. A bag cut short by SIGKILL has no ``metadata.yaml`` and
is reported as incomplete when read.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from types import FrameType
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.topic_endpoint_info import TopicEndpointInfo
from rclpy.utilities import remove_ros_args
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from std_msgs.msg import Bool

from .bag import BagError, BagWriter
from .ros_common import LATCHED_QOS, adapted_qos, message_class
from .topics import RECORDER_READY_TOPIC

#: Queue depth of every recording subscription: far more than a burst of one step.
RECORD_DEPTH = 1000
#: Longest time spent taking queued messages after a stop signal.
DRAIN_SEC = 2.0


def _qos_time(nanoseconds: int) -> QosTime:
    return QosTime(sec=nanoseconds // 1_000_000_000, nsec=nanoseconds % 1_000_000_000)


def offered_qos(info: TopicEndpointInfo) -> Qos:
    """A publisher's QoS as rosbag2 metadata records it."""
    q = info.qos_profile
    return Qos(
        history=QosHistory(int(q.history)), depth=q.depth,
        reliability=QosReliability(int(q.reliability)),
        durability=QosDurability(int(q.durability)),
        deadline=_qos_time(q.deadline.nanoseconds), lifespan=_qos_time(q.lifespan.nanoseconds),
        liveliness=QosLiveliness(int(q.liveliness)),
        liveliness_lease_duration=_qos_time(q.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions)


class RecorderNode(Node):
    """Subscribes to topics as raw bytes and writes them to a :class:`BagWriter`."""

    def __init__(self, bag: BagWriter, topics: Sequence[str] | None,
                 required: Sequence[str] = (), discovery_period: float = 0.1,
                 **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        self.bag = bag
        self.wanted = None if topics is None else set(topics)
        self.required = set(required)
        self.subscriptions_by_topic: dict[str, Any] = {}
        self.skipped: set[str] = set()
        self.ready = False
        self.ready_pub = self.create_publisher(Bool, RECORDER_READY_TOPIC, LATCHED_QOS)
        self.create_timer(discovery_period, self._discover)
        self._discover()

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_by_topic or topic in self.skipped \
                    or topic == RECORDER_READY_TOPIC:
                continue
            if self.wanted is not None and topic not in self.wanted:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            self._subscribe(topic, types[0], publishers)
        if not self.ready and self._all_matched():
            self.ready = True
            self.ready_pub.publish(Bool(data=True))
            self.get_logger().info(f"ready: recording {len(self.subscriptions_by_topic)} "
                                   f"topics to {self.bag.path}")

    def _subscribe(self, topic: str, msgtype: str,
                   publishers: Sequence[TopicEndpointInfo]) -> None:
        try:
            cls = message_class(msgtype)
        except ImportError as exc:
            self._skip(topic, f"its type {msgtype} is not installed ({exc})")
            return
        if not self.bag.add_topic(topic, msgtype, [offered_qos(i) for i in publishers]):
            self._skip(topic, f"no message definition of {msgtype} was found")
            return
        self.subscriptions_by_topic[topic] = self.create_subscription(
            cls, topic, lambda data, t=topic: self._on_message(t, data),
            adapted_qos(publishers, RECORD_DEPTH), raw=True)

    def _skip(self, topic: str, reason: str) -> None:
        self.skipped.add(topic)
        self.get_logger().warn(f"not recording {topic}: {reason}")

    def _all_matched(self) -> bool:
        if not self.required <= set(self.subscriptions_by_topic):
            return False
        for topic, sub in self.subscriptions_by_topic.items():
            matched, present = sub.get_publisher_count(), self.count_publishers(topic)
            if matched < present or (topic in self.required and matched == 0):
                return False
        return True

    def _on_message(self, topic: str, data: bytes) -> None:
        self.bag.write(topic, self.get_clock().now().nanoseconds, data)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wolfhunt-record", description="Record topics to a rosbag2 bag (MCAP storage).")
    parser.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("-a", "--all", action="store_true", help="record every topic")
    parser.add_argument("-o", "--output", help="bag folder to create (default: "
                        "rosbag2_<date>_<time> in the current folder)")
    parser.add_argument("--require", nargs="+", default=[], metavar="TOPIC",
                        help="announce readiness once these topics have matched publishers")
    parser.add_argument("--discovery-period", type=float, default=0.1,
                        help="seconds between looks for new topics (default 0.1)")
    return parser


class _Stop:
    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        self.requested = True


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (2: bad arguments or output folder)."""
    all_args = list(sys.argv if argv is None else ["wolfhunt-record", *argv])
    parser = _parser()
    args = parser.parse_args(remove_ros_args(all_args)[1:])
    if args.all == bool(args.topics):
        parser.error("give topics to record, or -a for all of them (not both)")
    if not args.discovery_period > 0:
        parser.error(f"--discovery-period must be > 0 seconds, got {args.discovery_period}")
    output = Path(args.output or time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    try:
        bag = BagWriter(output)
    except (BagError, OSError) as exc:
        print(f"wolfhunt-record: error: -o: {exc}", file=sys.stderr)
        return 2
    stop = _Stop()
    rclpy.init(args=all_args, signal_handler_options=SignalHandlerOptions.NO)
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, stop)
    node = RecorderNode(bag, None if args.all else args.topics, args.require,
                        args.discovery_period)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop.requested and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        # Take what is still queued: spin until one spin finds nothing to record.
        deadline = time.monotonic() + DRAIN_SEC
        while time.monotonic() < deadline:
            before = sum(bag.counts.values())
            executor.spin_once(timeout_sec=0.05)
            if sum(bag.counts.values()) == before:
                break
    finally:
        bag.close()
        node.destroy_node()
        rclpy.try_shutdown()
    total = sum(bag.counts.values())
    print(f"wolfhunt-record: {total} messages on {len(bag.counts)} topics, bag closed: "
          f"{bag.path}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
