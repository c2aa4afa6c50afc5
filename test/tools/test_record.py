"""``wolfhunt-record``: what a bag holds, and how a recorder's end leaves it.

A lockstep hunt's bag holds every message, as an independent reader sees it; a stopped
recorder closes its bag, a killed one leaves it marked incomplete.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import rclpy.executors
from geometry_msgs.msg import Pose
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.duration import Duration
from rclpy.parameter import Parameter
from rclpy.timer import Timer
from std_msgs.msg import String

from ros_testing import spin_until
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.graph.support import LATCHED_QOS, STREAM_QOS, StopSignal
from wolfhunt_ros.graph.topics import RECORDER_READY, SCENARIO, graph_topics
from wolfhunt_ros.nodes.inprocess import build_graph
from wolfhunt_ros.nodes.world import WorldNode
from wolfhunt_ros.tools.bagfile import (
    BagIncompleteError,
    BagWriter,
    bag_counts,
    open_bag,
    opened_bag,
    read_bag,
)
from wolfhunt_ros.tools.bagtrace import bag_scenario, trace_from_bag
from wolfhunt_ros.tools.record import RecorderNode, _record

#: Bounded waits, generous for a loaded 2-core machine.
WAIT_SEC = 120.0
PUBLISHED = 50


def count_publications(nodes) -> Counter:
    """Count every message ``nodes`` publish, per topic, by wrapping their publishers."""
    counts: Counter = Counter()
    for node in nodes:
        for publisher in node.publishers:
            def counted(msg, publish=publisher.publish, topic=publisher.topic_name):
                counts[topic] += 1
                publish(msg)
            publisher.publish = counted
    return counts


def independent_read(bag: Path) -> Counter:
    """Messages per topic as the ``mcap`` library decodes them (every one is decoded)."""
    counts: Counter = Counter()
    with open(bag / f"{bag.name}.mcap", "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages():
            assert decoded is not None
            counts[channel.topic] += 1
    return counts


def test_a_lockstep_bag_holds_every_message_and_reproduces_the_trace(ros_context, ros_executor,
                                                                    tmp_path):
    config = str(default_scenario_path())
    scenario = load_scenario(config)
    topics = graph_topics(scenario.robot_names, 1)
    bag = BagWriter(tmp_path / "bag")
    recorder = RecorderNode(bag, topics, topics, context=ros_context)
    graph = build_graph(ros_context, config, seed=5,
                        world_params={"wait_for_recorder": str(tmp_path / "bag"),
                                      "trace_path": str(tmp_path / "trace.jsonl")})
    published = count_publications(graph.nodes)
    published[SCENARIO.name] += 1  # latched, published in the world's constructor
    executor = ros_executor
    graph.add_to(executor)
    executor.add_node(recorder)
    try:
        assert spin_until(executor, lambda: graph.world.finished, WAIT_SEC), \
            "the hunt did not end"
        recorded = {t: published[t] for t in topics}
        assert spin_until(executor, lambda: bag.counts == recorded, WAIT_SEC), \
            f"the bag holds {bag.counts}, the graph published {recorded}"
    finally:
        bag.close()
        graph.destroy()
        recorder.destroy_node()
    assert recorder.ready
    assert all(published[t] > 0 for t in topics)
    assert bag_counts(tmp_path / "bag") == recorded
    assert independent_read(tmp_path / "bag") == recorded
    assert trace_from_bag(tmp_path / "bag") == read_jsonl(tmp_path / "trace.jsonl")
    with opened_bag(tmp_path / "bag") as reader:
        assert bag_scenario(reader) == graph.world.scenario


def recorder_command(bag: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "wolfhunt_ros.tools.record", "-o", str(bag), *args]


def start_recorder(ros_context, bag: Path, topic: str) -> subprocess.Popen:
    env = {**os.environ, "ROS_DOMAIN_ID": str(ros_context.get_domain_id())}
    return subprocess.Popen(recorder_command(bag, topic, "--require", topic), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def publish_after_ready(ros_node, ros_executor, recorder: subprocess.Popen, bag: Path):
    """Publish PUBLISHED poses once the recorder is ready; return when all are acknowledged."""
    node = ros_node("pose_source")
    pub = node.create_publisher(Pose, "/test/pose", STREAM_QOS)
    ready = []
    node.create_subscription(String, RECORDER_READY.name, lambda m: ready.append(m.data),
                             LATCHED_QOS)
    ros_executor.add_node(node)
    assert spin_until(ros_executor, lambda: str(bag) in ready or recorder.poll() is not None,
                      WAIT_SEC), "the recorder never became ready"
    assert recorder.poll() is None, recorder.communicate()[0]
    # the recorder has matched this publisher; now this publisher must match the recorder
    assert spin_until(ros_executor, lambda: pub.get_subscription_count() > 0, WAIT_SEC)
    for i in range(PUBLISHED):
        pose = Pose()
        pose.position.x = float(i)
        pub.publish(pose)
    assert pub.wait_for_all_acked(Duration(seconds=WAIT_SEC)), "the recorder did not ack"


def record_then_signal(ros_context, ros_node, ros_executor, bag: Path, sig) -> str:
    """Record PUBLISHED poses, then send the recorder ``sig``; return what it printed."""
    recorder = start_recorder(ros_context, bag, "/test/pose")
    try:
        publish_after_ready(ros_node, ros_executor, recorder, bag)
        recorder.send_signal(sig)
        output, _ = recorder.communicate(timeout=WAIT_SEC)
    finally:
        if recorder.poll() is None:
            recorder.kill()
    assert recorder.returncode == (0 if sig == signal.SIGTERM else -sig), output
    return output


def test_a_stopped_recorder_closes_its_bag_with_every_message(ros_context, ros_node,
                                                              ros_executor, tmp_path):
    bag = tmp_path / "bag"
    output = record_then_signal(ros_context, ros_node, ros_executor, bag, signal.SIGTERM)
    assert f"{PUBLISHED} messages on 1 topic, bag closed" in output
    xs = [m.msg.position.x for m in read_bag(bag)]
    assert xs == [float(i) for i in range(PUBLISHED)]


def test_a_killed_recorder_leaves_a_bag_reported_as_incomplete(ros_context, ros_node,
                                                               ros_executor, tmp_path):
    bag = tmp_path / "bag"
    record_then_signal(ros_context, ros_node, ros_executor, bag, signal.SIGKILL)
    try:
        open_bag(bag)
    except BagIncompleteError as exc:
        assert "incomplete" in str(exc) and "metadata.yaml" in str(exc)
    else:
        raise AssertionError("a killed recorder's bag was read as complete")
    plot = subprocess.run([sys.executable, "-m", "wolfhunt_ros.tools.plot", str(bag)],
                          capture_output=True, text=True, timeout=WAIT_SEC)
    assert plot.returncode == 1
    assert "incomplete" in plot.stderr and "Traceback" not in plot.stderr


def test_a_recorder_ready_before_its_topics_appear_says_how_many_it_waits_for(
        ros_context, ros_node, ros_executor, tmp_path):
    bag = tmp_path / "bag"
    env = {**os.environ, "ROS_DOMAIN_ID": str(ros_context.get_domain_id())}
    recorder = subprocess.Popen(recorder_command(bag, "/nobody/pose", "/nobody/cmd_vel"),
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
    try:
        node = ros_node("ready_listener")
        ready: list[str] = []
        node.create_subscription(String, RECORDER_READY.name, lambda m: ready.append(m.data),
                                 LATCHED_QOS)
        ros_executor.add_node(node)
        assert spin_until(ros_executor, lambda: str(bag) in ready or recorder.poll() is not None,
                          WAIT_SEC), "the recorder never became ready"
        recorder.send_signal(signal.SIGTERM)
        output, _ = recorder.communicate(timeout=WAIT_SEC)
    finally:
        if recorder.poll() is None:
            recorder.kill()
    assert (f"ready: recording 0 topics of the 2 asked for (the others once they are "
            f"published) to {bag}") in output, output


def test_the_recorder_refuses_an_existing_output_folder(tmp_path):
    result = subprocess.run(recorder_command(tmp_path, "-a"), capture_output=True, text=True,
                            timeout=WAIT_SEC)
    assert result.returncode == 2
    assert "exists already" in result.stderr and "Traceback" not in result.stderr


def test_the_recorder_refuses_an_output_folder_under_a_file(tmp_path):
    (tmp_path / "afile").write_text("")
    result = subprocess.run(recorder_command(tmp_path / "afile" / "bag", "-a"),
                            capture_output=True, text=True, timeout=WAIT_SEC)
    assert result.returncode == 2
    assert result.stderr == (f"wolfhunt-record: error: output {tmp_path / 'afile' / 'bag'}: "
                             f"{tmp_path / 'afile'} is a file, not a folder\n")


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "soon"])
def test_a_discovery_period_that_is_not_a_period_is_refused_before_any_bag(tmp_path, value):
    # inf reached rclpy's create_timer: an OverflowError traceback, and a half-made bag.
    bag = tmp_path / "bag"
    result = subprocess.run(recorder_command(bag, "-a", "--discovery-period", value),
                            capture_output=True, text=True, timeout=WAIT_SEC)
    assert result.returncode == 2
    assert (f"--discovery-period: {value!r} is not a period; allowed: a finite number of "
            "seconds > 0") in result.stderr and "Traceback" not in result.stderr
    assert not bag.exists()


def test_the_world_waits_for_its_own_recorder_only(ros_context, ros_node, ros_executor):
    world = WorldNode(context=ros_context,
                      parameter_overrides=[Parameter("wait_for_recorder", value="/runs/a/bag")])
    announcer = ros_node("another_recorder")
    pub = announcer.create_publisher(String, RECORDER_READY.name, LATCHED_QOS)
    ros_executor.add_node(world)
    ros_executor.add_node(announcer)
    try:
        pub.publish(String(data="/elsewhere/bag"))
        assert pub.wait_for_all_acked(Duration(seconds=WAIT_SEC))
        spin_until(ros_executor, lambda: world.recorder_ready, 1.0)  # its callback has run
        assert not world.recorder_ready
        pub.publish(String(data="/runs/a/bag"))
        assert spin_until(ros_executor, lambda: world.recorder_ready, WAIT_SEC)
    finally:
        world.destroy_node()


@pytest.mark.parametrize("publishers_gone", [False, True], ids=["publishers", "gone"])
def test_a_stopped_recorder_takes_its_whole_backlog(ros_context, ros_node, ros_executor,
                                                    tmp_path, monkeypatch, publishers_gone):
    # A recorder that fell behind: every message is queued at its subscriptions when it
    # is stopped, and it must take them all before it closes the bag. On a loaded machine
    # its waits outlast their timeout: a spin then takes one message per subscription and
    # ends on the timeout with the rest still queued. The timeout of each of its waits
    # (rclpy's timeout timer) is made 1 ns here, so that every wait does. With every
    # publisher gone (as in run_demo.sh, which stops the recorder last), it does not wait
    # for the quiet period.
    topics = [f"/backlog/topic_{k}" for k in range(10)]
    source = ros_node("backlog_source")
    publishers = [source.create_publisher(Pose, t, STREAM_QOS) for t in topics]
    bag = BagWriter(tmp_path / "bag")
    recorder = RecorderNode(bag, topics, topics, context=ros_context)
    ros_executor.add_node(source)
    ros_executor.add_node(recorder)
    try:
        assert spin_until(ros_executor, lambda: recorder.ready and all(
            p.get_subscription_count() > 0 for p in publishers), WAIT_SEC), "no match"
        ros_executor.remove_node(recorder)  # it takes nothing from here on
        for _ in range(STREAM_QOS.depth):
            for p in publishers:
                p.publish(Pose())
        assert all(p.wait_for_all_acked(Duration(seconds=WAIT_SEC)) for p in publishers)
        if publishers_gone:
            for p in publishers:
                source.destroy_publisher(p)
            assert spin_until(ros_executor, lambda: recorder.publishers_left() == 0,
                              WAIT_SEC), "the recorder still sees publishers"
        stop = StopSignal()
        stop.requested = True
        monkeypatch.setattr(rclpy.executors, "Timer", lambda callback, group, timeout, *a,
                            **k: Timer(callback, group, 1, *a, **k))
        _record(recorder, stop)
    finally:
        recorder.destroy_node()
        bag.close()
    assert bag_counts(tmp_path / "bag") == dict.fromkeys(topics, STREAM_QOS.depth)


def test_a_recorder_of_every_topic_counts_no_publisher_of_its_own(ros_context, ros_executor,
                                                                  tmp_path):
    # With -a it records its own /rosout: that publisher must not keep its drain waiting.
    bag = BagWriter(tmp_path / "bag")
    recorder = RecorderNode(bag, None, context=ros_context)
    ros_executor.add_node(recorder)
    # Its own publishers: rclpy's, and rcl's on /rosout.
    own = Counter([p.topic_name for p in recorder.publishers] + ["/rosout"])

    def alone() -> bool:  # the graph shows its own publishers on what it records, no other
        return "/rosout" in recorder.subscriptions_by_topic and all(
            recorder.count_publishers(topic) == own[topic]
            for topic in recorder.subscriptions_by_topic)

    try:
        # A participant of an earlier test that was killed can linger in the domain for
        # its lease (20 s): wait it out.
        assert spin_until(ros_executor, alone, WAIT_SEC), "others publish: " + ", ".join(
            f"{info.node_namespace}/{info.node_name} on {topic}"
            for topic in recorder.subscriptions_by_topic
            for info in recorder.get_publishers_info_by_topic(topic))
        assert recorder.publishers_left() == 0
    finally:
        recorder.destroy_node()
        bag.close()
