"""A team across machines: the world on one host, the hunters on two others.

Each host is a Linux network namespace of the test's own (root is needed, as in CI),
joined by veth links to a bridge in the world's host; nothing leaves the namespaces. DDS
discovery is configured as docs/graph.md says for several machines: no multicast beyond
the host (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) and the other hosts named in
``ROS_STATIC_PEERS``. The lockstep hunt across the hosts reproduces ``wolfhunt-sim``'s
trace bit for bit. The namespaces are removed even when the test fails.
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

from ros_testing import ISOLATION_ENV, exit_codes, reserved_domain_id
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.graph.topics import brain_args, hunter_remap_args

#: Bounded waits, generous for a loaded 2-core machine.
WAIT_SEC = 90.0
#: The hosts: name -> the nodes it runs.
HOSTS = {"w": ("world", "coordinator"), "a": ("robot_1", "robot_2"),
         "b": ("robot_3", "robot_4")}


@pytest.fixture
def hosts() -> Iterator[dict[str, tuple[str, str]]]:
    """Three namespaces on one bridge: host -> (namespace, address)."""
    reason = netns.unavailable()
    if reason is not None:
        pytest.skip(reason)
    with netns.hosts(list(HOSTS)) as made:
        yield made


def test_a_lockstep_team_across_three_hosts_reproduces_the_core(hosts, tmp_path):
    config = default_scenario_path()
    trace = tmp_path / "trace.jsonl"
    common = ["--ros-args", "-p", f"config:={config}"]
    brains = [*common, *brain_args(True)]
    remaps = hunter_remap_args(True)
    arguments = {
        "world": ("world", [*common, "-p", "mode:=lockstep", "-p", f"trace_path:={trace}"]),
        "coordinator": ("coordinator", brains),
        **{robot: ("hunter", [*brains, "-r", f"__ns:=/{robot}", *remaps])
           for robot in ("robot_1", "robot_2", "robot_3", "robot_4")},
    }
    peers = ";".join(address for _, address in hosts.values())
    procs: dict[str, subprocess.Popen[bytes]] = {}
    with reserved_domain_id() as domain_id:
        env = {**os.environ, **ISOLATION_ENV, "ROS_DOMAIN_ID": str(domain_id),
               "ROS_STATIC_PEERS": peers, "ROS_LOG_DIR": str(tmp_path / "ros"),
               "PYTHONFAULTHANDLER": "1"}  # a hung node's stacks (exit_codes)
        try:
            for host, nodes in HOSTS.items():
                for node in nodes:
                    module, args = arguments[node]
                    log = (tmp_path / f"{node}.log").open("wb")
                    procs[node] = subprocess.Popen(
                        ["ip", "netns", "exec", hosts[host][0], sys.executable, "-m",
                         f"wolfhunt_ros.nodes.{module}", *args],
                        env=env, stdout=log, stderr=subprocess.STDOUT,
                        stdin=subprocess.DEVNULL, start_new_session=True)
                    log.close()
            codes = exit_codes(procs, time.monotonic() + WAIT_SEC,
                               {node: tmp_path / f"{node}.log" for node in procs})
        finally:
            for p in procs.values():
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
    logs = {node: Path(tmp_path / f"{node}.log").read_text() for node in procs}
    assert codes == dict.fromkeys(procs, 0), logs
    assert "hunt started: 4 of 4 hunters present" in logs["world"], logs["world"]
    assert read_jsonl(trace) == run(load_scenario(config)).trace  # to the last bit
