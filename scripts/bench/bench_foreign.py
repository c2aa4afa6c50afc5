#!/usr/bin/env python3
"""How soon the graph names a foreign publisher: an intruder on every watched topic.

Starts a real-time paper hunt through the launcher (separate processes, ``--no-record``;
a capture radius of 1 cm, so that it runs until it is stopped), and once it has started,
an intruder node in this process publishes one malformed message (refused by every node,
so the hunt goes on as it would) on each topic the world watches
(``wolfhunt_ros.graph.watch.expected_publishers``), 0.5 s apart. The world logs each
foreign publisher it finds (``foreign publisher: /intruder publishes on TOPIC``); the
latency of a topic is that line's stamp less the time the intruder's publisher was made
and published. Writes ``--out`` (JSON) and prints the figures; issue 29's target is every
one named within 1 s. ``--quick``: 3 topics (what the test suite runs). ``ROS_DOMAIN_ID``
picks the domain. Not a test: the latency is measured, never asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import rclpy
from geometry_msgs.msg import Pose, Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from soak import ENDLESS

from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, Step
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.graph.support import qos_profile
from wolfhunt_ros.graph.topics import COMMANDS, STREAM
from wolfhunt_ros.graph.watch import expected_publishers
from wolfhunt_ros.launch.demo import DEFAULT_ENV
from wolfhunt_ros.launch.report import LOG_LINE

WAIT_SEC = 120.0
GAP_SEC = 0.5
FOUND = re.compile(r"foreign publisher: /intruder publishes on (\S+),")


def malformed(topic: str) -> Any:
    """A message of ``topic``'s type that every node refuses."""
    nan = math.nan
    if topic.endswith("/cmd_vel"):
        twist = Twist()
        twist.linear.x = nan
        return twist
    if topic.endswith("/decision"):
        return HunterDecision(robot="robot_9")
    if topic.endswith("/pose"):
        pose = Pose()
        pose.position.x = nan
        return pose
    if topic.endswith("/odom"):
        odometry = Odometry()
        odometry.pose.pose.position.x = nan
        return odometry
    return {"/wolfhunt/roles": RoleArray(leader="robot_9"), "/wolfhunt/status":
            HuntStatus(state=9), "/wolfhunt/step": Step(lockstep=False),
            "/clock": Clock()}[topic]


def wait_for(path: Path, words: str, process: subprocess.Popen[bytes]) -> None:
    """Wait until ``path`` has a line with ``words`` (bounded), or fail."""
    deadline = time.monotonic() + WAIT_SEC
    while time.monotonic() < deadline:
        if path.is_file() and words in path.read_text(errors="replace"):
            return
        if process.poll() is not None:
            sys.exit(f"bench_foreign: the launcher exited {process.returncode} before {words!r}")
        time.sleep(0.1)
    sys.exit(f"bench_foreign: no {words!r} in {path} after {WAIT_SEC:g} s")


def intrude(topics: list[str], env: dict[str, str]) -> dict[str, float]:
    """Publish on each topic from the node ``intruder``; when each was published (epoch s)."""
    domain = int(env.get("ROS_DOMAIN_ID", "0"))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = Node("intruder", context=context)
    sent: dict[str, float] = {}
    try:
        for topic in topics:
            msg = malformed(topic)
            qos = qos_profile(COMMANDS if topic.endswith("/cmd_vel") else STREAM)
            publisher = node.create_publisher(type(msg), topic, qos)
            sent[topic] = time.time()
            publisher.publish(msg)
            time.sleep(GAP_SEC)
        time.sleep(2.0)  # time for the last one to be found
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
    return sent


def main() -> int:
    """Run the hunt and the intruder; print and write the latencies."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="3 topics (the test suite's)")
    parser.add_argument("--out", default="bench/foreign.json", help="the JSON to write "
                        "(default bench/foreign.json)")
    args = parser.parse_args()
    topics = sorted(expected_publishers(load_scenario(default_scenario_path())))
    if args.quick:
        topics = ["/robot_1/cmd_vel", "/wolfhunt/roles", "/wolfhunt/status"]
    os.environ.update({**DEFAULT_ENV, **os.environ})  # the intruder's, as the graph's
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        config = Path(tmp) / "endless.yaml"  # no capture: the hunt runs until it is stopped
        text = default_scenario_path().read_text().replace("max_iterations: 200\n", "")
        config.write_text(text + ENDLESS + "max_iterations: 100000\n")
        command = [sys.executable, "-m", "wolfhunt_ros.launch.demo", "--config", str(config),
                   "--realtime", "--out", str(out), "--no-record", "--no-plot", "--timeout",
                   f"{WAIT_SEC:g}"]
        log = Path(tmp) / "demo.log"
        with log.open("w") as sink:
            demo = subprocess.Popen(command, stdout=sink, stderr=subprocess.STDOUT, env=env)
            try:
                wait_for(out / "logs" / "world.log", "hunt started", demo)
                sent = intrude(topics, env)
            finally:
                demo.terminate()
                demo.wait(timeout=WAIT_SEC)
        found: dict[str, float] = {}
        for line in (out / "logs" / "world.log").read_text(errors="replace").splitlines():
            stamp, hit = LOG_LINE.match(line), FOUND.search(line)
            if stamp is not None and hit is not None:
                found.setdefault(hit.group(1), float(stamp.group(1)))
    latencies = {t: found[t] - sent[t] for t in topics if t in found}
    values = sorted(latencies.values())
    result = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
              "load_average": os.getloadavg(), "quick": args.quick, "topics": len(topics),
              "named": len(latencies), "missed": [t for t in topics if t not in found],
              "latency_sec": latencies,
              "median_sec": statistics.median(values) if values else None,
              "max_sec": values[-1] if values else None}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"bench_foreign: {result['named']} of {result['topics']} foreign publishers named by "
          "the world" + (f"; latency median {1e3 * result['median_sec']:.0f} ms, max "
                         f"{1e3 * result['max_sec']:.0f} ms" if values else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
