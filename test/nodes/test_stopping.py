"""How a node process stops: a signal in the middle of a callback (issue 33, point 5).

A node of ``graph.support.run_node`` sends itself SIGINT, then SIGTERM, from inside a
callback that goes on publishing. rclpy's own signal handlers would shut the context down
from another thread at that moment: the callback's next publish failed with "publisher's
context is invalid" and a traceback, and the exception kept the executor, and the node in
it, alive until the interpreter's last garbage collection, where the DDS participant's
teardown could hang. The process must end with 0, no traceback, and no node left for the
garbage collector when ``run_node`` returns. Each run is bounded in time.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from ros_testing import reserved_domain_id
from wolfhunt_ros.launch.demo import DEFAULT_ENV

WAIT_SEC = 120
#: A node that signals its own process from a callback, then publishes on; the script
#: prints the nodes still tracked by the garbage collector once ``run_node`` returned.
SCRIPT = """
import gc, os, signal, sys
from rclpy.node import Node
from std_msgs.msg import String
from wolfhunt_ros.graph.support import run_node

class Busy(Node):
    def __init__(self):
        super().__init__("busy")
        self.pub = self.create_publisher(String, "busy", 10)
        self.create_timer(0.01, self.tick)
        self.ticks = 0

    def tick(self):
        self.ticks += 1
        if self.ticks == 3:
            os.kill(os.getpid(), signal.{signal})
        for _ in range(200):
            self.pub.publish(String(data="x"))

code = run_node(Busy, [], "busy")
print("left:", [type(o).__name__ for o in gc.get_objects() if isinstance(o, Node)],
      flush=True)
sys.exit(code)
"""


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_a_signal_mid_callback_ends_the_node_cleanly(tmp_path, name):
    with reserved_domain_id() as domain:
        env = {**DEFAULT_ENV, **os.environ, "ROS_DOMAIN_ID": str(domain),
               "ROS_LOG_DIR": str(tmp_path)}
        done = subprocess.run([sys.executable, "-c", SCRIPT.replace("{signal}", name)],
                              env=env, capture_output=True, text=True, timeout=WAIT_SEC)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr and "context is invalid" not in done.stderr, \
        done.stderr
    assert "left: []" in done.stdout, done.stdout


def test_a_second_sigterm_ends_the_process_at_once(tmp_path):
    """The first signal asks the node to stop; a second SIGTERM ends the process."""
    script = SCRIPT.replace("{signal}", "SIGTERM").replace(
        "        for _ in range(200):",
        "        if self.ticks == 3:\n"
        "            os.kill(os.getpid(), signal.SIGTERM)\n"
        "        for _ in range(200):")
    with reserved_domain_id() as domain:
        env = {**DEFAULT_ENV, **os.environ, "ROS_DOMAIN_ID": str(domain),
               "ROS_LOG_DIR": str(tmp_path)}
        done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                              text=True, timeout=WAIT_SEC)
    assert done.returncode == -signal.SIGTERM, (done.returncode, done.stderr)
