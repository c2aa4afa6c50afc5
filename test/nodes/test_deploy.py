"""docs/security.md's deployment recipes, measured: who can command a robot under each.

A team of two hosts (the world and the coordinator on ``w``, the four hunters on ``a``)
and an intruder on a third host ``x`` of the same bridge, each a network namespace of the
test's own (``netns``). The team discovers its peers as docs/graph.md says for several
machines: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and the team's hosts in
``ROS_STATIC_PEERS``. The intruder sends ``/robot_1/cmd_vel`` commands that the world
refuses (not finite) ten times a second during a short real-time hunt; it reached the
robot when the world's summary names it and counts the refused commands. A Fast DDS
interface allowlist is measured with the whole team on one host.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import netns
import pytest
import yaml

from ros_testing import ISOLATION_ENV, reserved_domain_id
from wolfhunt_ros.core.config import default_scenario_path, load_scenario, scenario_to_dict

WAIT_SEC = 90.0
ITERATIONS = 8  # a real-time hunt of about 8 s (capture radius 1 cm: it runs them all)
TEAM = {"w": ("world", "coordinator"), "a": ("robot_1", "robot_2", "robot_3", "robot_4")}
INTRUDER = """
import math, rclpy, time
from geometry_msgs.msg import Twist
rclpy.init()
node = rclpy.create_node("intruder")
pub = node.create_publisher(Twist, "/robot_1/cmd_vel", 10)
twist = Twist()
twist.linear.x = math.nan
while rclpy.ok():
    pub.publish(twist)
    time.sleep(0.1)
"""


@pytest.fixture
def hosts() -> Iterator[dict[str, tuple[str, str]]]:
    reason = netns.unavailable()
    if reason is not None:
        pytest.skip(reason)
    with netns.hosts(["w", "a", "x"]) as made:
        yield made


def start(namespace: str, args: list[str], env: dict[str, str],
          log: Path) -> subprocess.Popen[bytes]:
    with log.open("wb") as out:
        return subprocess.Popen(["ip", "netns", "exec", namespace, sys.executable, *args],
                                env=env, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)


def hunt_with_intruder(hosts, tmp_path: Path, intruder_env: dict[str, str],
                       team: dict[str, tuple[str, ...]] = TEAM,
                       team_env: dict[str, str] | None = None) -> dict:
    """The team's hunt with the intruder running in ``x``; the world's summary.

    ``team``: host -> its nodes; ``team_env``: the team's discovery settings (default: the
    tests' own, and the team's hosts as static peers).
    """
    data = scenario_to_dict(load_scenario(default_scenario_path()))
    data["capture"]["radius"] = 0.01
    data["max_iterations"] = ITERATIONS
    config = tmp_path / "hunt.yaml"
    config.write_text(yaml.safe_dump(data))
    summary = tmp_path / "summary.json"
    common = ["--ros-args", "-p", f"config:={config}"]
    arguments = {
        "world": ["world", [*common, "-p", f"summary_path:={summary}"]],
        "coordinator": ["coordinator", common],
        **{robot: ["hunter", [*common, "-r", f"__ns:=/{robot}"]] for robot in TEAM["a"]}}
    peers = ";".join(hosts[h][1] for h in team)
    procs: list[subprocess.Popen[bytes]] = []
    with reserved_domain_id() as domain_id:
        base = {**os.environ, "ROS_DOMAIN_ID": str(domain_id),
                "ROS_LOG_DIR": str(tmp_path / "ros")}
        team_env = {**base, **(team_env if team_env is not None else
                               {**ISOLATION_ENV, "ROS_STATIC_PEERS": peers})}
        try:
            procs.append(start(hosts["x"][0], ["-c", INTRUDER], {**base, **intruder_env},
                               tmp_path / "intruder.log"))
            world = None
            for host, nodes in team.items():
                for node in nodes:
                    module, args = arguments[node]
                    proc = start(hosts[host][0], ["-m", f"wolfhunt_ros.nodes.{module}", *args],
                                 team_env, tmp_path / f"{node}.log")
                    procs.append(proc)
                    world = proc if node == "world" else world
            assert world is not None
            deadline = time.monotonic() + WAIT_SEC
            while time.monotonic() < deadline and world.poll() is None:
                time.sleep(0.1)
            log = (tmp_path / "world.log").read_text()
            assert world.poll() == 0, log
            assert "hunt started: 4 of 4 hunters present" in log, log  # the team met
        finally:
            for p in procs:
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
    return yaml.safe_load(summary.read_text())


def reached(summary: dict) -> tuple[bool, bool]:
    """Whether the world named the intruder, and whether it refused its commands."""
    named = any(f["node"] == "intruder" for f in summary["foreign_publishers"])
    refused = any(r["node"] == "/world" and r["topic"] == "/robot_1/cmd_vel"
                  for r in summary["rejected"])
    return named, refused


def test_an_intruder_that_knows_the_static_peers_reaches_a_robot(hosts, tmp_path):
    # The recipe limits discovery, not traffic: an intruder that lists the team's hosts
    # among its own static peers is discovered by them, and its commands arrive.
    peers = ";".join(hosts[h][1] for h in TEAM)
    summary = hunt_with_intruder(hosts, tmp_path, {**ISOLATION_ENV, "ROS_STATIC_PEERS": peers})
    assert reached(summary) == (True, True)


def test_an_intruder_on_the_default_discovery_does_not_reach_the_team(hosts, tmp_path):
    # On the same bridge and domain, but with ROS 2's default discovery (multicast on the
    # subnet, no static peers): the team, which discovers only localhost and its peers,
    # never meets it.
    env = {k: v for k, v in ISOLATION_ENV.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    summary = hunt_with_intruder(hosts, tmp_path, {**env, "ROS_AUTOMATIC_DISCOVERY_RANGE":
                                                   "SUBNET"})
    assert reached(summary) == (False, False)


#: The recipe's profile: the project's (config/fastdds.xml) with UDP bound to one interface.
ALLOWLIST = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>team_only</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>{address}</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="wolfhunt_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>team_only</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
"""


@pytest.mark.parametrize("bound", [False, True])
def test_an_interface_allowlist_keeps_out_an_intruder_that_knows_the_address(hosts, tmp_path,
                                                                            bound):
    # The whole team on host w; the intruder knows w's address. Unbound, the team listens
    # on every interface of w and the intruder reaches it; bound to the loopback (the
    # team's one network here) by a Fast DDS allowlist, it does not.
    team = {"w": (*TEAM["w"], *TEAM["a"])}
    env = {k: v for k, v in ISOLATION_ENV.items() if k != "FASTDDS_BUILTIN_TRANSPORTS"}
    if bound:
        profile = tmp_path / "allowlist.xml"
        profile.write_text(ALLOWLIST.format(address="127.0.0.1"))
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(profile)
    summary = hunt_with_intruder(hosts, tmp_path, {**ISOLATION_ENV, "ROS_STATIC_PEERS":
                                                   hosts["w"][1]}, team, env)
    assert reached(summary) == ((False, False) if bound else (True, True))
