"""``wolfhunt-bag``: tell what a bag holds, or play it back onto its topics.

``wolfhunt-bag info BAG`` prints what ``ros2 bag info`` prints (files, size, storage,
duration, start and end, messages, each topic's type, count and offered QoS) and whether
the bag is complete. ``wolfhunt-bag play BAG`` publishes the recorded messages again, raw
(their CDR bytes, unchanged), each topic with the reliability and durability its publishers
offered when it was recorded, at the recorded pace (``--rate`` scales it), ``/clock``
included as recorded: to RViz, Foxglove or any node the graph is live again.

An incomplete bag (no ``metadata.yaml``: its recorder was killed) is read from its MCAP
file record by record, without the index that was never written, up to where the file was
cut; ``info`` says so and exits 1, ``play`` plays it after a warning.

Exit codes: ``info``: 0 complete, 1 incomplete, 2 bad input (no such bag, not a bag, an
unreadable one). ``play``: 0 played to the end (or stopped by Ctrl-C or SIGTERM), 2 bad
input (the same, a bad ``--rate``, a topic not in the bag).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Iterable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from rosbags.interfaces import Qos, QosDurability, QosReliability
from std_msgs.msg import String

from ..cli import EXIT_BAD_INPUT, EXIT_INCOMPLETE, counted
from ..graph.support import (
    StopSignal,
    flush_publishers,
    message_class,
    spin_while,
    topic_qos,
    unmatched_by_recorder,
)
from ..graph.topics import RECORDER_READY
from .bagfile import (
    METADATA,
    BagError,
    BagIncompleteError,
    BagSummary,
    RawMessage,
    TopicSummary,
    raw_messages,
    summarise_bag,
)

#: Queue depth of a played topic whose recorded offer does not say (publishers' depths are
#: not seen across the graph); a latched topic keeps its newest message only.
PLAY_DEPTH = 100
#: Longest single sleep while waiting for a message's time: a stop signal is seen this fast.
SLEEP_STEP_SEC = 0.1
#: Longest wait at the end for the subscribers to acknowledge the last messages. They
#: answer a reliable writer's periodic heartbeat, which Fast DDS sends every 3 s.
FLUSH_SEC = 5.0
LABEL_WIDTH = 19


def recorded_qos(offers: Sequence[Qos]) -> QoSProfile:
    """The publisher QoS that replays ``offers``: reliable, transient local if they all were."""
    reliable = all(q.reliability == QosReliability.RELIABLE for q in offers)
    latched = bool(offers) and all(q.durability == QosDurability.TRANSIENT_LOCAL for q in offers)
    depths = [q.depth for q in offers if q.depth > 0]
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(depths, default=1 if latched else PLAY_DEPTH),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def qos_label(offers: Sequence[Qos]) -> str:
    """``reliable, volatile``, as :func:`recorded_qos` replays ``offers``."""
    qos = recorded_qos(offers)
    reliable = qos.reliability == ReliabilityPolicy.RELIABLE
    latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
    return (f"{'reliable' if reliable else 'best effort'}, "
            f"{'transient local' if latched else 'volatile'}")


def _seconds(ns: int) -> str:
    return f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}"


def _stamp(ns: int) -> str:
    when = datetime.fromtimestamp(ns // 1_000_000_000, UTC)
    return f"{when:%b %d %Y %H:%M:%S}.{ns % 1_000_000_000:09d} UTC ({_seconds(ns)})"


def _size(size: int) -> str:
    if size < 1024:
        return f"{size} B"
    kib = size / 1024
    return f"{kib:.1f} KiB" if kib < 1024 else f"{kib / 1024:.1f} MiB"


def unindexed_note(summary: BagSummary) -> str:
    """How an incomplete bag is read, in one line."""
    return (f"no {METADATA}, its recorder never closed it (killed?): read from "
            f"{', '.join(summary.files)} record by record without an index, up to where the "
            "file ends; what the recorder still held in memory is lost")


def info_text(summary: BagSummary) -> str:
    """``wolfhunt-bag info``'s report, in ``ros2 bag info``'s layout."""
    rows = [("Files:", ", ".join(summary.files)), ("Bag size:", _size(summary.size)),
            ("Storage id:", summary.storage),
            ("Complete:", "yes" if summary.complete else f"no ({unindexed_note(summary)})")]
    if summary.message_count:
        rows += [("Duration:", f"{_seconds(summary.duration_ns)}s"),
                 ("Start:", _stamp(summary.start_ns)), ("End:", _stamp(summary.end_ns))]
    rows.append(("Messages:", str(summary.message_count)))
    topics = [f"Topic: {topic} | Type: {t.msgtype} | Count: {t.count} | Serialization Format: "
              f"{t.serialization} | Offered QoS: {qos_label(t.qos)}"
              for topic, t in sorted(summary.topics.items())]
    rows += [("Topic information:" if i == 0 else "", line) for i, line in enumerate(topics)]
    return "\n".join(f"{label:<{LABEL_WIDTH}}{value}".rstrip() for label, value in rows)


class PlayerNode(Node):
    """One publisher per played topic, with the topic's recorded QoS."""

    def __init__(self, topics: dict[str, TopicSummary], wait_for_recorder: str | None = None,
                 **kwargs: Any) -> None:
        super().__init__("player", start_parameter_services=False, **kwargs)
        self.outputs = {topic: self.create_publisher(message_class(t.msgtype), topic,
                                                     recorded_qos(t.qos))
                        for topic, t in topics.items()}
        self.wait_for_recorder = wait_for_recorder
        self.recorder_ready = wait_for_recorder is None
        if wait_for_recorder is not None:
            self.create_subscription(String, RECORDER_READY.name, self._on_ready,
                                     topic_qos(RECORDER_READY))

    def _on_ready(self, msg: String) -> None:
        if msg.data == self.wait_for_recorder:
            self.recorder_ready = True

    @property
    def ready(self) -> bool:
        """Tell whether playing may start: the awaited recorder hears every topic."""
        return self.recorder_ready and (self.wait_for_recorder is None
                                        or not unmatched_by_recorder(self, self.outputs.values()))

    def play(self, messages: Iterable[RawMessage], rate: float, stop: StopSignal) -> int:
        """Publish ``messages`` at their recorded pace times ``rate``; return how many went."""
        published = 0
        start: tuple[float, int] | None = None
        for m in messages:
            if start is None:
                start = (time.monotonic(), m.timestamp_ns)
            due = start[0] + (m.timestamp_ns - start[1]) / 1e9 / rate
            while not stop.requested and (left := due - time.monotonic()) > 0:
                time.sleep(min(left, SLEEP_STEP_SEC))
            if stop.requested:
                break
            self.outputs[m.topic].publish(m.data)
            published += 1
        return published


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="wolfhunt-bag",
        description="Tell what a rosbag2 bag holds, or play it back onto its topics.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="{info,play}")
    info = commands.add_parser("info", allow_abbrev=False,
                               help="what a bag holds, and whether it is complete")
    info.add_argument("bag", metavar="BAG", help="a bag folder")
    play = commands.add_parser("play", allow_abbrev=False,
                               help="publish a bag's messages again, at its pace")
    play.add_argument("bag", metavar="BAG", help="a bag folder")
    play.add_argument("--rate", type=float, default=1.0,
                      help="pace factor: 2 plays twice as fast (default 1)")
    play.add_argument("--loop", action="store_true", help="play again from the start at "
                      "the end, until stopped")
    play.add_argument("--topics", nargs="+", metavar="TOPIC",
                      help="play only these topics (default: all)")
    play.add_argument("--wait-for-recorder", metavar="FOLDER",
                      help="start once the wolfhunt-record writing the bag FOLDER hears "
                      "every played topic (as the world's wait_for_recorder)")
    return parser


def _error(message: str) -> int:
    print(f"wolfhunt-bag: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    all_args = list(sys.argv if argv is None else ["wolfhunt-bag", *argv])
    args = _parser().parse_args(remove_ros_args(all_args)[1:])
    try:
        summary = summarise_bag(args.bag)
    except BagIncompleteError as exc:
        print(f"wolfhunt-bag: error: {exc}", file=sys.stderr)
        return EXIT_INCOMPLETE if args.command == "info" else EXIT_BAD_INPUT
    except (BagError, OSError) as exc:
        return _error(str(exc))
    if args.command == "info":
        try:
            print(info_text(summary), flush=True)
        except BrokenPipeError:  # its reader had enough (| head): not an error
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0 if summary.complete else EXIT_INCOMPLETE
    return _play(args, summary, all_args)


def _play(args: argparse.Namespace, summary: BagSummary, all_args: list[str]) -> int:
    if not (args.rate > 0 and math.isfinite(args.rate)):
        return _error(f"--rate must be a number > 0, got {args.rate}")
    missing = sorted(set(args.topics or ()) - set(summary.topics))
    if missing:
        return _error(f"--topics {' '.join(missing)}: not in the bag (it holds "
                      f"{', '.join(sorted(summary.topics)) or 'no topic'})")
    topics = {topic: t for topic, t in summary.topics.items()
              if args.topics is None or topic in args.topics}
    for topic, t in list(topics.items()):
        try:
            message_class(t.msgtype)
        except ImportError as exc:
            print(f"wolfhunt-bag: warning: not playing {topic}: {exc}", file=sys.stderr)
            del topics[topic]
    if not summary.complete:
        print(f"wolfhunt-bag: warning: {summary.path} is incomplete: {unindexed_note(summary)}",
              file=sys.stderr)
    count = sum(t.count for t in topics.values())
    print(f"wolfhunt-bag: playing {counted(count, 'message')} on {counted(len(topics), 'topic')} "
          f"({summary.duration_ns / 1e9:.3f} s recorded) at rate {args.rate:g}"
          + (", in a loop" if args.loop else ""), flush=True)
    stop = StopSignal().catch()
    wait = str(Path(args.wait_for_recorder).absolute()) if args.wait_for_recorder else None
    if wait is not None:
        print(f"wolfhunt-bag: waiting for the recorder of {wait} to say it is ready (on "
              f"{RECORDER_READY.name}) and for a subscriber on every played topic; Ctrl-C "
              "stops", flush=True)
    rclpy.init(args=all_args, signal_handler_options=SignalHandlerOptions.NO)
    node = PlayerNode(topics, wait)
    published, played = 0, 0.0
    try:
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        spin_while(executor, lambda: not stop.requested and not node.ready, SLEEP_STEP_SEC)
        started = time.monotonic()
        while not stop.requested:
            published += node.play(raw_messages(summary.path, topics), args.rate, stop)
            if not args.loop or not count:
                break
        played = time.monotonic() - started
        if not flush_publishers(node, FLUSH_SEC):
            print(f"wolfhunt-bag: warning: not every subscriber acknowledged the last messages "
                  f"within {FLUSH_SEC:g} s", file=sys.stderr)
    except BagError as exc:
        return _error(str(exc))
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    print(f"wolfhunt-bag: played {counted(published, 'message')} in {played:.3f} s"
          + (" (stopped)" if stop.requested else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
