"""``wolfhunt-echo``: a topic's messages printed as ``ros2 topic echo`` prints them."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import yaml
from geometry_msgs.msg import Pose

from ros_testing import spin_until
from wolfhunt_msgs.msg import HunterDecision
from wolfhunt_ros.graph.support import STREAM_QOS
from wolfhunt_ros.tools.echo import DISCOVERY_GRACE_SEC, message_to_yaml

WAIT_SEC = 120.0


def echo(ros_context, *args: str) -> subprocess.Popen:
    env = {**os.environ, "ROS_DOMAIN_ID": str(ros_context.get_domain_id())}
    return subprocess.Popen([sys.executable, "-m", "wolfhunt_ros.tools.echo", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def echo_output(ros_executor, proc: subprocess.Popen) -> tuple[str, str]:
    """Spin the test's publishers until the echo ends (bounded); its stdout and stderr."""
    try:
        assert spin_until(ros_executor, lambda: proc.poll() is not None, WAIT_SEC + 30), \
            "wolfhunt-echo did not exit"
        return proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()


def test_echo_once_prints_a_published_pose(ros_context, ros_node, ros_executor):
    node = ros_node("pose_source")
    pub = node.create_publisher(Pose, "/test/pose", STREAM_QOS)
    pose = Pose()
    pose.position.x, pose.position.y, pose.orientation.w = 1.5, -2.25, 1.0
    node.create_timer(0.05, lambda: pub.publish(pose))
    ros_executor.add_node(node)
    started = time.monotonic()
    proc = echo(ros_context, "/test/pose", "--once", "--timeout", str(WAIT_SEC))
    out, err = echo_output(ros_executor, proc)
    assert proc.returncode == 0, err
    if time.monotonic() - started < DISCOVERY_GRACE_SEC:  # it cannot have waited that long
        assert "no publisher" not in err
    body, separator, rest = out.partition("---\n")
    assert separator and rest == ""
    assert yaml.safe_load(body) == {
        "position": {"x": 1.5, "y": -2.25, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}


def test_echo_refuses_a_type_no_publisher_of_the_topic_has(ros_context, ros_node,
                                                           ros_executor):
    # A subscription of another type would never get a message: say so instead.
    node = ros_node("pose_source")
    node.create_publisher(Pose, "/test/pose", STREAM_QOS)
    ros_executor.add_node(node)
    proc = echo(ros_context, "/test/pose", "nav_msgs/msg/Odometry", "--once", "--timeout",
                str(WAIT_SEC))
    _, err = echo_output(ros_executor, proc)
    assert proc.returncode == 2
    assert err == ("wolfhunt-echo: error: type: /test/pose is published as "
                   "geometry_msgs/msg/Pose, not nav_msgs/msg/Odometry; allowed: that type, or "
                   "none (looked up)\n")


def test_echo_gives_up_after_its_timeout_on_a_silent_topic(ros_context):
    proc = echo(ros_context, "/nobody/publishes/this", "--once", "--timeout", "0.5")
    out, err = proc.communicate(timeout=WAIT_SEC)
    assert proc.returncode == 1
    assert out == ""
    assert "0 of 1 messages on /nobody/publishes/this within 0.5 s" in err
    assert "no publisher" not in err  # not before its grace for discovery


def test_echo_says_when_no_publisher_was_found_in_its_grace(ros_context):
    timeout = DISCOVERY_GRACE_SEC + 1.0
    proc = echo(ros_context, "/nobody/publishes/this", "--once", "--timeout", f"{timeout:g}")
    _, err = proc.communicate(timeout=WAIT_SEC)
    assert proc.returncode == 1
    assert (f"no publisher on /nobody/publishes/this after {DISCOVERY_GRACE_SEC:g} s; "
            "waiting for one") in err


def test_echo_refuses_an_unknown_type(ros_context):
    proc = echo(ros_context, "/test/pose", "geometry_msgs/msg/Nope", "--once")
    _, err = proc.communicate(timeout=WAIT_SEC)
    assert proc.returncode == 2
    assert "geometry_msgs/msg/Nope" in err and "Traceback" not in err


def test_message_yaml_keeps_the_field_order_and_nests_messages():
    msg = HunterDecision(robot="robot_1", iteration=7, role=2, behaviour=1)
    msg.header.stamp.sec = 3
    msg.virtual_target.y = 3.0
    text = message_to_yaml(msg)
    data = yaml.safe_load(text)
    assert list(data) == ["header", "robot", "iteration", "role", "behaviour",
                          "virtual_target", "prey"]
    assert data["virtual_target"] == {"x": 0.0, "y": 3.0, "z": 0.0}
    assert data["header"] == {"stamp": {"sec": 3, "nanosec": 0}, "frame_id": ""}
    assert "robot: robot_1\niteration: 7\n" in text
