"""``graph.support``: what a node can tell of the graph from its own side."""

from __future__ import annotations

from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ros_testing import spin_until
from wolfhunt_ros.graph.support import LATCHED_QOS, unmatched_by_recorder
from wolfhunt_ros.graph.topics import RECORDER_READY

WAIT_SEC = 120.0
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def test_a_writer_has_matched_a_recorder_once_it_counts_every_reader_that_can_match(
        ros_node, ros_executor):
    world = ros_node("world")
    pose = world.create_publisher(String, "/test/pose", BEST_EFFORT)
    hunter = ros_node("hunter")
    hunter.create_subscription(String, "/test/pose", lambda msg: None, BEST_EFFORT)
    for node in (world, hunter):
        ros_executor.add_node(node)
    assert spin_until(ros_executor, lambda: pose.get_subscription_count() == 1, WAIT_SEC)
    assert unmatched_by_recorder(world, [pose]) == ["/test/pose"]  # 1 is the hunter's
    # A reader that can never match (reliable, of a best-effort writer) does not count.
    strict = ros_node("strict")
    strict.create_subscription(String, "/test/pose", lambda msg: None, RELIABLE)
    recorder = ros_node("watcher")  # a recorder by what it says, whatever its name
    recorder.create_publisher(String, RECORDER_READY.name, LATCHED_QOS)
    recorder.create_subscription(String, "/test/pose", lambda msg: None, BEST_EFFORT,
                                 raw=True)
    for node in (strict, recorder):
        ros_executor.add_node(node)
    assert spin_until(ros_executor, lambda: not unmatched_by_recorder(world, [pose]), WAIT_SEC)
    assert pose.get_subscription_count() == 2
