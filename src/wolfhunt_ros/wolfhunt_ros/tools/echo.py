"""wolfhunt-echo: print a topic's messages as YAML, as ros2 topic echo does.

The topic's type is looked up in the graph (or given as the second argument), and the
subscription takes the QoS its publishers offer, so latched topics print their last
message. Each message is printed as YAML followed by ``---``.

Exit codes: 0 done (or Ctrl-C), 1 fewer messages than asked for (or none) arrived within
``--timeout``, 2 bad input (a type given that no publisher of the topic has, too).
"""

from __future__ import annotations

import argparse
import array
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import rclpy
import yaml
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from ..graph.support import (
    StopSignal,
    adapted_qos,
    message_class,
    spin_while,
    topic_name_problem,
)

ECHO_DEPTH = 10
#: Discovery of a publisher takes a moment; "no publisher" is said only after this long.
DISCOVERY_GRACE_SEC = 2.0


def message_to_data(msg: Any) -> Any:
    """A message as plain nested dicts and lists, fields in their declared order."""
    if hasattr(msg, "get_fields_and_field_types"):
        return {name: message_to_data(getattr(msg, name))
                for name in msg.get_fields_and_field_types()}
    if isinstance(msg, (bytes, bytearray)):
        return list(msg)
    if isinstance(msg, np.ndarray):
        return msg.tolist()
    if isinstance(msg, (list, tuple, array.array)):
        return [message_to_data(item) for item in msg]
    return msg


def message_to_yaml(msg: Any) -> str:
    """A message as ``ros2 topic echo`` prints it (without the ``---`` separator)."""
    return yaml.safe_dump(message_to_data(msg), default_flow_style=False, sort_keys=False,
                          allow_unicode=True, width=sys.maxsize)


class TypeMismatch(ValueError):
    """The type given is not the type of any publisher of the topic."""


class EchoNode(Node):
    """Finds the topic's type, subscribes, prints every message."""

    def __init__(self, topic: str, msgtype: str | None, count: int | None) -> None:
        super().__init__("echo", start_parameter_services=False)
        self.topic = self.resolve_topic_name(topic)
        self.msgtype = msgtype
        self.remaining = count
        self.received = 0
        self.subscription: Any = None

    @property
    def done(self) -> bool:
        """Tell whether ``--count`` messages have been printed."""
        return self.remaining is not None and self.remaining <= 0

    def try_subscribe(self) -> bool:
        """Subscribe once the topic has a publisher; tell whether it is subscribed.

        :raises TypeMismatch: the type given is none of its publishers' (nothing would come).
        """
        if self.subscription is not None:
            return True
        publishers = self.get_publishers_info_by_topic(self.topic)
        if not publishers:
            return False
        types = sorted({p.topic_type for p in publishers})
        if self.msgtype is not None and all(message_class(self.msgtype) is not message_class(t)
                                            for t in types):
            raise TypeMismatch(f"{self.topic} is published as {', '.join(types)}, not "
                               f"{self.msgtype}; allowed: that type, or none (looked up)")
        msgtype = self.msgtype or publishers[0].topic_type
        self.subscription = self.create_subscription(
            message_class(msgtype), self.topic, self._on_message,
            adapted_qos(publishers, ECHO_DEPTH))
        return True

    def _on_message(self, msg: Any) -> None:
        if self.done:
            return
        sys.stdout.write(message_to_yaml(msg) + "---\n")
        sys.stdout.flush()
        self.received += 1
        if self.remaining is not None:
            self.remaining -= 1


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    all_args = list(sys.argv if argv is None else ["wolfhunt-echo", *argv])
    parser = argparse.ArgumentParser(allow_abbrev=False, prog="wolfhunt-echo",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("topic", help="topic name, e.g. /robot_1/pose")
    parser.add_argument("type", nargs="?", help="message type, e.g. geometry_msgs/msg/Pose "
                        "(default: the publishers' type)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--once", action="store_true", help="print one message and exit")
    group.add_argument("--count", type=int, help="print N messages and exit")
    parser.add_argument("--timeout", type=float, help="stop after this many seconds; exit 1 "
                        "if fewer messages than asked for (or none) arrived (default: wait)")
    args = parser.parse_args(remove_ros_args(all_args)[1:])
    if args.count is not None and args.count < 1:
        parser.error(f"--count must be at least 1, got {args.count}")
    if args.timeout is not None and not args.timeout > 0:
        parser.error(f"--timeout must be > 0 seconds, got {args.timeout}")
    problem = topic_name_problem(args.topic)
    if problem:
        parser.error(problem)
    if args.type is not None:
        try:
            message_class(args.type)
        except ImportError as exc:
            parser.error(str(exc))
    count = 1 if args.once else args.count
    stop = StopSignal().catch(once=True)
    rclpy.init(args=all_args, signal_handler_options=SignalHandlerOptions.NO)
    node: EchoNode | None = None
    code = 0
    try:
        node = listener = EchoNode(args.topic, args.type, count)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        started = time.monotonic()
        deadline = None if args.timeout is None else started + args.timeout
        warned = False

        def listening() -> bool:
            nonlocal code, warned
            if listener.done or stop.requested:
                return False
            if deadline is not None and time.monotonic() > deadline:
                if listener.received == 0 or count is not None:
                    print(f"wolfhunt-echo: {listener.received} of {count or 'any'} messages "
                          f"on {listener.topic} within {args.timeout:g} s", file=sys.stderr)
                    code = 1
                return False
            if (not listener.try_subscribe() and not warned
                    and time.monotonic() - started > DISCOVERY_GRACE_SEC):
                print(f"wolfhunt-echo: no publisher on {listener.topic} after "
                      f"{DISCOVERY_GRACE_SEC:g} s; waiting for one", file=sys.stderr)
                warned = True
            return True

        spin_while(executor, listening, 0.05)
    except ImportError as exc:  # the publishers' type is not installed here
        print(f"wolfhunt-echo: error: {node.topic if node else args.topic}: {exc}",
              file=sys.stderr)
        code = 2
    except TypeMismatch as exc:
        print(f"wolfhunt-echo: error: type: {exc}", file=sys.stderr)
        code = 2
    except KeyboardInterrupt:  # a second Ctrl-C
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
