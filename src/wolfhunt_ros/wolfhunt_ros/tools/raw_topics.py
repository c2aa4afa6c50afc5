"""Topics of a graph taken as raw (CDR) bytes as they appear: what the recorder and the view share.

A :class:`RawTopicsNode` looks at the graph every ``discovery_period`` and subscribes to each
new topic (every topic, or the ones it was given; or only when asked, for the view) once the
topic has a publisher, with ``raw=True`` (no deserialisation) and a QoS that every publisher
offered is compatible with
(:func:`~wolfhunt_ros.graph.support.adapted_qos`: reliable if they all are, transient local if
they all are, so latched topics come with their last message). Nothing is hard-coded about
the graph's topics: whatever a graph publishes is found.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Sequence
from typing import Any, cast

from rclpy.node import Node
from rclpy.topic_endpoint_info import TopicEndpointInfo

from ..graph.support import adapted_qos, message_class


class RawTopicsNode(Node):
    """Subscribes to the graph's topics as raw bytes, as they appear (or as asked).

    A subclass says what a new topic needs (:meth:`open_topic`) and what to do with each
    message (:meth:`on_message`), and calls :meth:`discover` once it is set up (the timer
    calls it from then on). With ``on_demand`` a topic found is only opened; the subclass
    subscribes to it with :meth:`take` and unsubscribes with :meth:`release`.
    """

    #: What the node does with a topic, for its warnings ("not recording /x: ...").
    activity = "taking"

    def __init__(self, name: str, topics: Iterable[str] | None, depth: int,
                 discovery_period: float, ignored: Collection[str] = (),
                 on_demand: bool = False, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        # Names resolve as ros2 bag record resolves them: relative ones in the namespace.
        self.wanted = None if topics is None else {self.resolve_topic_name(t) for t in topics}
        self.ignored = set(ignored)
        self.depth = depth
        self.on_demand = on_demand
        self.message_classes: dict[str, Any] = {}
        self.subscriptions_by_topic: dict[str, Any] = {}
        self.skipped: set[str] = set()
        self.discovery = self.create_timer(discovery_period, self.discover)

    def open_topic(self, topic: str, msgtype: str,
                   publishers: Sequence[TopicEndpointInfo]) -> str | None:
        """Prepare for ``topic``'s messages; return why it cannot be taken, or ``None``."""
        return None

    def on_message(self, topic: str, data: bytes) -> None:
        """Take one serialised message of ``topic``."""

    def discover(self) -> None:
        """Open every wanted topic that has appeared since the last look."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.message_classes or topic in self.skipped \
                    or topic in self.ignored:
                continue
            if self.wanted is not None and topic not in self.wanted:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if publishers:
                self._open(topic, types[0], publishers)

    def take(self, topic: str) -> None:
        """Subscribe to an open ``topic`` (if not yet), in a QoS its publishers offer now."""
        if topic in self.subscriptions_by_topic:
            return
        self.subscriptions_by_topic[topic] = self.create_subscription(
            self.message_classes[topic], topic,
            lambda data: self.on_message(topic, cast(bytes, data)),  # raw: the CDR bytes
            adapted_qos(self.get_publishers_info_by_topic(topic), self.depth), raw=True)

    def release(self, topic: str) -> None:
        """Unsubscribe from ``topic`` (if subscribed)."""
        subscription = self.subscriptions_by_topic.pop(topic, None)
        if subscription is not None:
            self.destroy_subscription(subscription)

    def _open(self, topic: str, msgtype: str,
              publishers: Sequence[TopicEndpointInfo]) -> None:
        try:
            cls = message_class(msgtype)
        except ImportError as exc:
            self._skip(topic, f"its type {msgtype} is not installed ({exc})")
            return
        problem = self.open_topic(topic, msgtype, publishers)
        if problem is not None:
            self._skip(topic, problem)
            return
        self.message_classes[topic] = cls
        if not self.on_demand:
            self.take(topic)

    def _skip(self, topic: str, reason: str) -> None:
        self.skipped.add(topic)
        self.get_logger().warn(f"not {self.activity} {topic}: {reason}")
