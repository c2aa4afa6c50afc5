"""``wolfhunt-record``: record topics to a rosbag2 bag (MCAP), as ``ros2 bag record`` does.

Messages are taken as raw bytes (``raw=True`` subscriptions, no deserialisation) and
written with their receive time. Each topic is subscribed with the QoS its publishers
offer (reliable if they all are, transient-local if they all are), so latched topics are
recorded from their last message. Topics are looked up in the graph every
``--discovery-period`` seconds; a topic is recorded from when it is found.

The recorder announces its bag folder (absolute path, latched ``std_msgs/String``) on
``/wolfhunt/recorder/ready`` once every ``--require`` topic has a matched publisher and
every publisher of a recorded topic is matched. A world started with
``wait_for_recorder:=<that folder>`` waits for it before its first step, so a lockstep run
loses nothing (``run_demo.sh`` does this); another recorder's announcement does not count.

On SIGINT or SIGTERM it takes what is still queued (until no message came for
``DRAIN_QUIET_SEC`` or no publisher is left, at most ``DRAIN_SEC``; then each subscription
until it is empty), closes the bag (index, footer,
``metadata.yaml``) and exits 0. A bag cut short by SIGKILL has no ``metadata.yaml`` and
is reported as incomplete when read.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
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
from std_msgs.msg import String

from ..cli import counted, period
from ..core.io import unwritable_reason
from ..graph.support import StopSignal, spin_while, topic_name_problem, topic_qos
from ..graph.topics import RECORDER_READY
from .bagfile import BagError, BagWriter
from .raw_topics import RawTopicsNode

#: Queue depth of every recording subscription: far more than a burst of one step.
RECORD_DEPTH = 1000
#: Longest time spent spinning for queued messages after a stop signal, while publishers
#: are left. On a live graph messages never pause, and what comes after the stop is not
#: the user's: the drain ends here, and :meth:`RecorderNode.take_all` then takes the queues'
#: backlog without the executor (``run_demo.sh`` stops the recorder last, and its
#: publishers' end ends the drain at once).
DRAIN_SEC = 1.0
#: The queues are taken as empty once no message came for this long. One spin that takes
#: nothing does not say so: a spin whose wait outlasted its timeout ends on the timeout
#: after taking one message per subscription, with more queued (a recorder that fell behind
#: on a loaded machine lost the end of a hunt so). Once no publisher of a recorded topic is
#: left, the drain does not wait: every message those publishers had acknowledged is queued
#: here, and each subscription is taken until it is empty (:meth:`RecorderNode.take_all`).
DRAIN_QUIET_SEC = 0.25


def _qos_time(nanoseconds: int) -> QosTime:
    return QosTime(sec=nanoseconds // 1_000_000_000, nsec=nanoseconds % 1_000_000_000)


def qos_offer(q: QoSProfile) -> Qos:
    """A publisher's QoS (as the graph tells it) as rosbag2 metadata records it."""
    return Qos(
        history=QosHistory(int(q.history)), depth=q.depth,
        reliability=QosReliability(int(q.reliability)),
        durability=QosDurability(int(q.durability)),
        deadline=_qos_time(q.deadline.nanoseconds), lifespan=_qos_time(q.lifespan.nanoseconds),
        liveliness=QosLiveliness(int(q.liveliness)),
        liveliness_lease_duration=_qos_time(q.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions)


class RecorderNode(RawTopicsNode):
    """Subscribes to topics as raw bytes and writes them to a :class:`BagWriter`."""

    activity = "recording"

    def __init__(self, bag: BagWriter, topics: Sequence[str] | None,
                 required: Sequence[str] = (), discovery_period: float = 0.1,
                 **kwargs: Any) -> None:
        super().__init__("recorder", topics, RECORD_DEPTH, discovery_period,
                         ignored=(RECORDER_READY.name,), **kwargs)
        self.bag = bag
        self.required = {self.resolve_topic_name(t) for t in required}
        self.ready = False
        self.ready_pub = self.create_publisher(String, RECORDER_READY.name,
                                               topic_qos(RECORDER_READY))
        self.discover()

    def discover(self) -> None:
        """Subscribe to new topics; announce readiness once every publisher is matched."""
        super().discover()
        if not self.ready and self._all_matched():
            self.ready = True
            self.ready_pub.publish(String(data=str(self.bag.path)))
            opened = len(self.subscriptions_by_topic)
            waiting = "" if self.wanted is None or opened == len(self.wanted) else (
                f" of the {len(self.wanted)} asked for (the others once they are published)")
            self.get_logger().info(f"ready: recording {counted(opened, 'topic')}{waiting} to "
                                   f"{self.bag.path}")

    def open_topic(self, topic: str, msgtype: str,
                   publishers: Sequence[TopicEndpointInfo]) -> str | None:
        """Add the topic to the bag with the QoS its publishers offer."""
        if not self.bag.add_topic(topic, msgtype, [qos_offer(i.qos_profile) for i in publishers]):
            return f"no message definition of {msgtype} was found"
        return None

    def _all_matched(self) -> bool:
        if not self.required <= set(self.subscriptions_by_topic):
            return False
        for topic, sub in self.subscriptions_by_topic.items():
            matched, present = sub.get_publisher_count(), self.count_publishers(topic)
            if matched < present or (topic in self.required and matched == 0):
                return False
        return True

    def publishers_left(self) -> int:
        """Publishers of the recorded topics still in the graph, the recorder's own aside.

        With ``-a`` the recorder records its own ``/rosout`` too.
        """
        me = (self.get_name(), self.get_namespace())
        return sum((info.node_name, info.node_namespace) != me
                   for topic in self.subscriptions_by_topic
                   for info in self.get_publishers_info_by_topic(topic))

    def take_all(self) -> None:
        """Write every message still queued, until every subscription is empty.

        One message of each subscription in turn, as the executor takes them.
        """
        queued = dict(self.subscriptions_by_topic)
        while queued:
            for topic, sub in list(queued.items()):
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    del queued[topic]
                else:
                    self.on_message(topic, taken[0])

    def on_message(self, topic: str, data: bytes) -> None:
        """Write the message with its receive time."""
        self.bag.write(topic, self.get_clock().now().nanoseconds, data)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="wolfhunt-record",
        description="Record topics to a rosbag2 bag (MCAP storage).")
    parser.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("-a", "--all", action="store_true", help="record every topic")
    parser.add_argument("-o", "--output", help="bag folder to create (default: "
                        "rosbag2_<date>_<time> in the current folder)")
    parser.add_argument("--require", nargs="+", default=[], metavar="TOPIC",
                        help="announce readiness once these topics have matched publishers")
    parser.add_argument("--discovery-period", type=period, default=0.1,
                        help="seconds between looks for new topics (default 0.1)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (2: bad arguments or output folder)."""
    all_args = list(sys.argv if argv is None else ["wolfhunt-record", *argv])
    parser = _parser()
    args = parser.parse_args(remove_ros_args(all_args)[1:])
    if args.all == bool(args.topics):
        parser.error("give topics to record, or -a for all of them (not both)")
    for topic in [*args.topics, *args.require]:
        problem = topic_name_problem(topic)
        if problem:
            parser.error(problem)
    stray = sorted(set(args.require) - set(args.topics)) if args.topics else []
    if stray:
        parser.error(f"--require {' '.join(stray)}: not among the topics to record")
    output = Path(args.output or time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    stop = StopSignal().catch()
    try:
        bag = BagWriter(output)
    except (BagError, OSError) as exc:
        why = unwritable_reason(output, exc, folder=True) if isinstance(exc, OSError) else exc
        print(f"wolfhunt-record: error: output {output}: {why}", file=sys.stderr)
        return 2
    try:
        rclpy.init(args=all_args, signal_handler_options=SignalHandlerOptions.NO)
        node = RecorderNode(bag, None if args.all else args.topics, args.require,
                            args.discovery_period)
        try:
            _record(node, stop)
        finally:
            node.destroy_node()
    finally:
        bag.close()
        rclpy.try_shutdown()
    print(f"wolfhunt-record: {counted(sum(bag.counts.values()), 'message')} on "
          f"{counted(len(bag.counts), 'topic')}, "
          f"bag closed: {bag.path}", flush=True)
    return 0


def _record(node: RecorderNode, stop: StopSignal) -> None:
    """Spin until a stop signal, then take what is still queued (up to DRAIN_SEC)."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    spin_while(executor, lambda: not stop.requested, context=node.context)
    # Only the subscriptions may run now: until none has brought a message for a while.
    node.discovery.cancel()
    deadline = time.monotonic() + DRAIN_SEC
    heard = [sum(node.bag.counts.values()), time.monotonic()]  # messages, when they changed

    def draining() -> bool:
        now, count = time.monotonic(), sum(node.bag.counts.values())
        if count != heard[0]:
            heard[:] = [count, now]
        return now < deadline and now - heard[1] < DRAIN_QUIET_SEC \
            and node.publishers_left() > 0

    spin_while(executor, draining, 0.05, node.context)
    node.take_all()


if __name__ == "__main__":
    sys.exit(main())
