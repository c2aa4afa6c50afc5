"""``wolfhunt-view``: serve a running hunt to Foxglove or Lichtblick, live.

Speaks the Foxglove WebSocket protocol through the ``foxglove-sdk`` server, under both of
its names: ``foxglove.sdk.v1`` (Foxglove, Lichtblick from 1.22, foxglove_bridge 3) and the
classic ``foxglove.websocket.v1`` (Lichtblick up to 1.21, Foxglove Studio, the
``@foxglove/ws-protocol`` client), through :mod:`.view_proxy` on the public address, the SDK
server on loopback behind it. Every topic the graph publishes (found as ``wolfhunt-record -a``
finds them, every ``--discovery-period``) becomes a channel of message encoding ``cdr``
with its ROS 2 message definition as a ``ros2msg`` schema, named ``pkg/msg/Name``; the raw
CDR bytes of each message are forwarded unchanged, stamped with their receive time.

The view subscribes to a topic only while a client subscribes to its channel (looked at
every ``--discovery-period``): unwatched, it costs the graph nothing but discovery, and a
latched topic's last message reaches a client when it subscribes. It only subscribes: it
never publishes on the graph's topics and never holds a publisher up (the SDK queues each
client's messages and drops the oldest when a client falls behind), so a lockstep run's
trace is the same with or without it.

Exit codes: 0 stopped (Ctrl-C, SIGTERM), 2 bad input (an option out of range, an address
that cannot be served: a port in use, an unknown host).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import foxglove
from rclpy.topic_endpoint_info import TopicEndpointInfo
from rclpy.utilities import remove_ros_args

from ..cli import period
from ..core.config import ConfigError, default_scenario_path, load_scenario
from ..core.io import unwritable_reason, write_json
from ..graph.support import run_node
from .bagfile import ensure_type, make_typestore
from .raw_topics import RawTopicsNode
from .view_layout import layout
from .view_proxy import SubprotocolProxy

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
#: Queue depth of every subscription of the view.
VIEW_DEPTH = 100
#: The line the view prints once it serves (``run_demo.sh --view`` waits for it).
SERVING = "wolfhunt-view: serving"


class ViewNode(RawTopicsNode):
    """Forwards every topic of the graph, raw, to channels of ``channels_context``.

    ``channels_context`` is the Foxglove SDK context of the server that serves them.
    """

    activity = "serving"

    def __init__(self, channels_context: foxglove.Context, discovery_period: float = 0.1,
                 **kwargs: Any) -> None:
        super().__init__("view", None, VIEW_DEPTH, discovery_period, on_demand=True,
                         start_parameter_services=False, **kwargs)
        self.channels_context = channels_context
        self.store = make_typestore()
        self.channels: dict[str, foxglove.Channel] = {}
        self.discover()

    def discover(self) -> None:
        """Advertise new topics; subscribe to those a client watches, and only to those."""
        super().discover()
        for topic, channel in self.channels.items():
            if channel.has_sinks():
                self.take(topic)
            else:
                self.release(topic)

    def open_topic(self, topic: str, msgtype: str,
                   publishers: Sequence[TopicEndpointInfo]) -> str | None:
        """Open the topic's channel, its schema the type's ``.msg`` definition."""
        if not ensure_type(self.store, msgtype):
            return f"no message definition of {msgtype} was found"
        definition, _ = self.store.generate_msgdef(msgtype, ros_version=2)
        schema = foxglove.Schema(name=msgtype, encoding="ros2msg",
                                 data=definition.encode("utf-8"))
        self.channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr",
                                                context=self.channels_context)
        return None

    def on_message(self, topic: str, data: bytes) -> None:
        """Forward the message's bytes to the clients subscribed to its channel."""
        self.channels[topic].log(data, log_time=self.get_clock().now().nanoseconds)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="wolfhunt-view", description="Serve a running hunt to Foxglove "
        "or Lichtblick (Foxglove WebSocket protocol).")
    parser.add_argument("--host", default=DEFAULT_HOST,
                        help=f"address to serve on (default {DEFAULT_HOST}: this machine only; "
                        "0.0.0.0 for every interface)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT,
                        help=f"TCP port (default {DEFAULT_PORT}; 0: any free port)")
    parser.add_argument("--discovery-period", type=period, default=0.1,
                        help="seconds between looks for new topics (default 0.1)")
    parser.add_argument("--layout", metavar="OUT", help="write the Foxglove layout of the "
                        "--config scenario's team and prey to OUT (JSON) and exit; serve "
                        "nothing (--host and --port do not apply)")
    parser.add_argument("--config", help="with --layout: the scenario YAML (default: the "
                        "paper's)")
    return parser


def write_layout(out: str, config: str | None) -> int:
    """``--layout``: write the scenario's layout; the exit code (2: bad input)."""
    if not out:
        print("wolfhunt-view: error: --layout: an empty path; allowed: a file path",
              file=sys.stderr)
        return 2
    try:
        scenario = load_scenario(config) if config else load_scenario(default_scenario_path())
        write_json(Path(out), layout(scenario))
    except ConfigError as exc:
        print(f"wolfhunt-view: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"wolfhunt-view: error: --layout: {out} cannot be written "
              f"({unwritable_reason(out, exc)})", file=sys.stderr)
        return 2
    print(f"wolfhunt-view: layout of {len(scenario.robots)} robots and "
          f"{len(scenario.target.starts)} prey in {out}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (2: bad input or an address that cannot be served)."""
    all_args = list(sys.argv if argv is None else ["wolfhunt-view", *argv])
    parser = _parser()
    args = parser.parse_args(remove_ros_args(all_args)[1:])
    if not 0 <= args.port <= 65535:
        parser.error(f"--port must be in [0, 65535], got {args.port}")
    if args.layout is not None:
        return write_layout(args.layout, args.config)
    if args.config is not None:
        parser.error("--config goes with --layout (the view serves any graph)")
    channels = foxglove.Context()
    try:  # the SDK's server on loopback, for the proxy only
        server = foxglove.start_server(name="wolfhunt", host="127.0.0.1", port=0,
                                       context=channels)
    except RuntimeError as exc:
        reason = str(exc).removeprefix("FoxgloveError: ")
        print(f"wolfhunt-view: error: cannot start the Foxglove server: {reason}",
              file=sys.stderr)
        return 2
    proxy = SubprotocolProxy(args.host, args.port, f"ws://127.0.0.1:{server.port}")
    try:
        port = proxy.start()
    except OSError as exc:
        server.stop()
        print(f"wolfhunt-view: error: cannot serve on {args.host}:{args.port}: "
              f"{exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"{SERVING} ws://{args.host}:{port}", flush=True)
    try:
        return run_node(lambda: ViewNode(channels, args.discovery_period), all_args,
                        "wolfhunt-view")
    finally:
        try:
            proxy.stop()
        finally:
            server.stop()

if __name__ == "__main__":
    sys.exit(main())
