"""``wolfhunt-view``: a client of the Foxglove WebSocket protocol sees the graph, live.

The client here is written from the protocol's specification (JSON text frames, binary
message frames: opcode 1, subscription id, timestamp, CDR payload) on the ``websockets``
package; it shares no code with the server. It decodes the payloads with a type store built
from the schemas the server advertised, as Foxglove does, and checks them against rclpy.
"""

from __future__ import annotations

import json
import socket
import struct
import subprocess
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import foxglove
import pytest
from builtin_interfaces.msg import Time
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from ros_testing import (
    DEMO,
    RUN_TIMEOUT_SEC,
    demo_env,
    processes_mentioning,
    reserved_domain_id,
    spin_until,
)
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.graph.markers import scene_markers
from wolfhunt_ros.graph.support import LATCHED_QOS, STREAM_QOS
from wolfhunt_ros.graph.topics import MARKERS, SCENARIO
from wolfhunt_ros.launch import demo as launcher
from wolfhunt_ros.nodes.inprocess import build_graph
from wolfhunt_ros.tools.view import ViewNode
from wolfhunt_ros.tools.view_layout import layout
from wolfhunt_ros.tools.view_proxy import SubprotocolProxy

#: Bounded waits, generous for a loaded 2-core machine.
WAIT_SEC = 120.0
#: The protocol's names: the SDK's server speaks it as foxglove.sdk.v1 (the same messages).
SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"]
MESSAGE_DATA = 0x01
PAPER = load_scenario(default_scenario_path())


class ProtocolClient(threading.Thread):
    """A Foxglove WebSocket client in a thread: subscribes to the channels ``wanted`` accepts.

    Keeps every channel advertised, and per topic the payloads received.
    """

    def __init__(self, url: str, wanted: Callable[[str], bool],
                 subprotocols: list[str] = SUBPROTOCOLS) -> None:
        super().__init__(daemon=True)
        self.url = url
        self.offered = subprotocols
        self.wanted = wanted
        self.subprotocol: str | None = None
        self.server_info: dict[str, Any] | None = None
        self.channels: dict[int, dict[str, Any]] = {}
        self.subscriptions: dict[int, int] = {}  # subscription id -> channel id
        self.payloads: dict[str, list[bytes]] = defaultdict(list)
        self.error: BaseException | None = None
        self.done = threading.Event()

    def run(self) -> None:
        deadline = time.monotonic() + WAIT_SEC
        try:
            with connect(self.url, subprotocols=self.offered, open_timeout=WAIT_SEC,
                         max_size=None) as ws:
                self.subprotocol = ws.subprotocol
                while not self.done.is_set() and time.monotonic() < deadline:
                    try:
                        frame = ws.recv(timeout=0.05)
                    except TimeoutError:
                        continue
                    if isinstance(frame, str):
                        self._on_text(ws, json.loads(frame))
                    else:
                        self._on_binary(frame)
        except Exception as exc:  # noqa: BLE001 - reported by the test that reads it
            self.error = exc

    def _on_text(self, ws: Any, message: dict[str, Any]) -> None:
        if message["op"] == "serverInfo":
            self.server_info = message
        elif message["op"] == "advertise":
            new = []
            for channel in message["channels"]:
                self.channels[channel["id"]] = channel
                if self.wanted(channel["topic"]):
                    subscription = len(self.subscriptions) + 1
                    new.append({"id": subscription, "channelId": channel["id"]})
                    self.subscriptions[subscription] = channel["id"]
            if new:
                ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))

    def _on_binary(self, frame: bytes) -> None:
        assert frame[0] == MESSAGE_DATA, f"unexpected binary opcode {frame[0]}"
        subscription, _timestamp = struct.unpack_from("<IQ", frame, 1)
        channel = self.channels[self.subscriptions[subscription]]
        self.payloads[channel["topic"]].append(bytes(frame[13:]))

    def decode(self, topic: str, payload: bytes) -> Any:
        """``payload`` decoded with nothing but the schema advertised for ``topic``."""
        channel = next(c for c in self.channels.values() if c["topic"] == topic)
        assert channel["encoding"] == "cdr" and channel["schemaEncoding"] == "ros2msg"
        store = get_typestore(Stores.EMPTY)
        store.register(get_types_from_msg(channel["schema"], channel["schemaName"]))
        return store.deserialize_cdr(payload, channel["schemaName"])


@contextmanager
def served_view(ros_context) -> Iterator[tuple[ViewNode, str]]:
    """A view node on ``ros_context`` and its server on a free port of 127.0.0.1.

    As ``wolfhunt-view`` serves: the SDK's server behind the proxy of both subprotocols.
    """
    context = foxglove.Context()
    server = foxglove.start_server(name="test", host="127.0.0.1", port=0, context=context)
    proxy = SubprotocolProxy("127.0.0.1", 0, f"ws://127.0.0.1:{server.port}")
    port = proxy.start()
    view = ViewNode(context, context=ros_context)
    try:
        yield view, f"ws://127.0.0.1:{port}"
    finally:
        view.destroy_node()
        proxy.stop()
        server.stop()


@contextmanager
def running(client: ProtocolClient) -> Iterator[ProtocolClient]:
    client.start()
    try:
        yield client
    finally:
        client.done.set()
        client.join(timeout=WAIT_SEC)


def paper_markers() -> MarkerArray:
    starts = [r.start for r in PAPER.robots]
    return scene_markers(PAPER, Time(sec=3), starts, {}, list(PAPER.target.starts), {}, {},
                         [None] * len(PAPER.target.starts))


@pytest.mark.parametrize("offered", [["foxglove.websocket.v1"], ["foxglove.sdk.v1"]])
def test_a_protocol_client_decodes_the_markers_it_subscribed_to(ros_context, ros_executor,
                                                                ros_node, offered):
    markers = paper_markers()
    source = ros_node("marker_source")
    publisher = source.create_publisher(MarkerArray, MARKERS.name, STREAM_QOS)
    source.create_timer(0.1, lambda: publisher.publish(markers))
    latched = source.create_publisher(String, SCENARIO.name, LATCHED_QOS)
    latched.publish(String(data="published once, before anyone watched"))
    ros_executor.add_node(source)
    with served_view(ros_context) as (view, url):
        ros_executor.add_node(view)
        assert spin_until(ros_executor, lambda: {MARKERS.name, SCENARIO.name}
                          <= set(view.channels), WAIT_SEC), "the view never found the topics"
        assert view.subscriptions_by_topic == {}  # nobody watches: the view takes nothing
        wanted = {MARKERS.name, SCENARIO.name}
        with running(ProtocolClient(url, lambda topic: topic in wanted, offered)) as client:
            assert spin_until(ros_executor, lambda: all(client.payloads[t] for t in wanted)
                              or client.error is not None, WAIT_SEC), "no message arrived"
    assert client.error is None, client.error
    assert client.subprotocol == offered[0]  # either name of the protocol is served
    assert client.server_info is not None and client.server_info["op"] == "serverInfo"
    channel = next(c for c in client.channels.values() if c["topic"] == MARKERS.name)
    assert channel["schemaName"] == "visualization_msgs/msg/MarkerArray"
    assert channel["schema"].startswith("visualization_msgs/Marker[] markers\n")
    assert "\nMSG: visualization_msgs/Marker\n" in channel["schema"]
    payload = client.payloads[MARKERS.name][0]
    # as published (float32 fields compared as they travel)
    sent = deserialize_message(serialize_message(markers), MarkerArray)
    assert deserialize_message(payload, MarkerArray) == sent
    decoded = client.decode(MARKERS.name, payload)
    assert [(m.ns, m.id, m.type, m.pose.position.x) for m in decoded.markers] == \
        [(m.ns, m.id, m.type, m.pose.position.x) for m in markers.markers]
    assert decoded.markers[0].header.frame_id == "map"
    # a latched topic's last message reaches a client that subscribes after it was sent
    assert client.decode(SCENARIO.name, client.payloads[SCENARIO.name][0]).data == \
        "published once, before anyone watched"


def test_a_client_offering_neither_name_is_refused(ros_context):
    with served_view(ros_context) as (_, url):
        for offered in (["foxglove.websocket.v2"], None):
            with pytest.raises(InvalidStatus) as refused:
                connect(url, subprotocols=offered, open_timeout=WAIT_SEC)
            assert refused.value.response.status_code == 400


def test_a_watched_lockstep_hunt_reproduces_the_core_trace(ros_context, tmp_path):
    config, seed, trace = default_scenario_path(), 5, tmp_path / "trace.jsonl"
    graph = build_graph(ros_context, str(config), seed, {"trace_path": str(trace)})
    published = {p.topic_name for node in graph.nodes for p in node.publishers}
    lobby = SingleThreadedExecutor(context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        with served_view(ros_context) as (view, url), \
                running(ProtocolClient(url, lambda topic: True)) as client:
            # the client watches every topic of the graph before the hunt starts
            lobby.add_node(view)
            assert spin_until(lobby, lambda: published <= set(view.subscriptions_by_topic),
                              WAIT_SEC), f"the view took {set(view.subscriptions_by_topic)}"
            lobby.remove_node(view)
            graph.add_to(executor)
            executor.add_node(view)
            assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC), \
                "the hunt did not end"
            spin_until(executor, lambda: not client.is_alive(), 0.5)  # the last frames
            executor.remove_node(view)
    finally:
        lobby.shutdown(timeout_sec=5.0)
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    assert client.error is None, client.error
    assert read_jsonl(trace) == run(load_scenario(config), seed).trace
    # it watched: every topic it got decodes with its advertised schema alone
    assert len(client.payloads[MARKERS.name]) > 1
    for topic, payloads in client.payloads.items():
        assert client.decode(topic, payloads[-1]) is not None, topic


def test_the_view_refuses_a_port_it_cannot_serve_in_one_line():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        results = [subprocess.run([sys.executable, "-m", "wolfhunt_ros.tools.view", *args],
                                  capture_output=True, text=True, timeout=WAIT_SEC)
                   for args in (["--port", str(port)], ["--port", "70000"])]
    in_use, out_of_range = results
    assert in_use.returncode == 2 and out_of_range.returncode == 2
    assert in_use.stderr.count("\n") == 1, in_use.stderr
    assert f"cannot serve on 127.0.0.1:{port}" in in_use.stderr
    assert "in use" in in_use.stderr
    assert "--port must be in [0, 65535], got 70000" in out_of_range.stderr
    assert "Traceback" not in in_use.stderr + out_of_range.stderr


def test_demo_with_a_view_reproduces_the_core_and_stops_it(tmp_path):
    out = tmp_path / "run"
    with reserved_domain_id() as domain_id:
        result = subprocess.run(
            [str(DEMO), "--seed", "3", "--out", str(out), "--view", "--view-port", "0",
             "--no-record", "--no-plot", "--timeout", str(RUN_TIMEOUT_SEC)],
            env=demo_env(domain_id), capture_output=True, text=True,
            timeout=RUN_TIMEOUT_SEC + 60)
        leftovers = processes_mentioning(str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "run_demo: live view on ws://127.0.0.1:" in result.stdout
    # the layout of the run's team and prey, in the run folder, named in that line
    assert f"layout {out / 'layout.json'})" in result.stdout
    assert json.loads((out / "layout.json").read_text()) == \
        layout(load_scenario(out / "scenario.yaml"))
    assert read_jsonl(out / "trace.jsonl") == run(load_scenario(default_scenario_path()), 3).trace
    assert "wolfhunt-view: serving" in (out / "logs" / "view.log").read_text()
    assert leftovers == []


def test_demo_refuses_a_view_port_in_use_in_one_line(tmp_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code = launcher.main(["--view", "--view-port", str(port), "--out",
                              str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1, err
    assert err.startswith(f"run_demo: error: --view-port: cannot serve on 127.0.0.1:{port}")
    assert not (Path(tmp_path) / "run").exists()  # nothing written: a rerun may use it
