"""The graph's endpoints are the topics as declared (:mod:`wolfhunt_ros.graph.topics`).

The README's topic table is generated from the declarations; this checks, on a running
lockstep graph, that every declared topic is offered with the declared type and QoS, so the
table is what the nodes do. Discovery reports each endpoint's type, reliability and
durability but not its history depth, so the depth is read from the nodes' own endpoints.
"""

from __future__ import annotations

from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from ros_testing import spin_until
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.graph.topics import GRAPH_TOPICS, RECORDER_READY, TARGET_CMD_VEL, GraphTopic
from wolfhunt_ros.nodes.inprocess import build_graph

#: Bounded wait for discovery, generous for a loaded 2-core machine.
DISCOVERY_TIMEOUT_SEC = 60.0
#: Topics whose publisher is outside our graph (a teleop tool, the recorder): the world's
#: subscription is checked instead.
SUBSCRIBED_ONLY = (TARGET_CMD_VEL, RECORDER_READY)


def names_of(topic: GraphTopic, robots: tuple[str, ...]) -> list[str]:
    if "{robot}" in topic.name:
        return [topic.of(r) for r in robots]
    return [topic.of_prey(0)] if "{prey}" in topic.name else [topic.name]


def test_every_declared_topic_has_its_declared_type_and_qos(ros_context, ros_node, tmp_path):
    robots = load_scenario(default_scenario_path()).robot_names
    # prey:=teleop and wait_for_recorder make the world subscribe to the two topics whose
    # publishers are not ours (the hunt then waits for a recorder: its endpoints all exist).
    graph = build_graph(ros_context, str(default_scenario_path()), 0,
                        {"prey": "teleop", "wait_for_recorder": str(tmp_path / "bag"),
                         "start_timeout": 3600.0})
    probe = ros_node("topics_probe")
    executor = SingleThreadedExecutor(context=ros_context)
    expected = {name: t for t in GRAPH_TOPICS for name in names_of(t, robots)}

    def endpoints(name: str):
        t = expected[name]
        if t in SUBSCRIBED_ONLY:
            return probe.get_subscriptions_info_by_topic(name)
        return probe.get_publishers_info_by_topic(name)

    try:
        graph.add_to(executor)
        executor.add_node(probe)
        assert spin_until(executor, lambda: all(endpoints(n) for n in expected),
                          DISCOVERY_TIMEOUT_SEC), \
            f"not discovered: {[n for n in expected if not endpoints(n)]}"
        for name, t in expected.items():
            infos = endpoints(name)
            assert {i.topic_type for i in infos} == {t.msg_type}, name
            reliability = (ReliabilityPolicy.RELIABLE if t.qos.reliable
                           else ReliabilityPolicy.BEST_EFFORT)
            durability = (DurabilityPolicy.TRANSIENT_LOCAL if t.qos.transient_local
                          else DurabilityPolicy.VOLATILE)
            assert {i.qos_profile.reliability for i in infos} == {reliability}, name
            assert {i.qos_profile.durability for i in infos} == {durability}, name
            ours = [e.qos_profile.depth for node in graph.nodes
                    for e in (node.subscriptions if t in SUBSCRIBED_ONLY else node.publishers)
                    if e.topic_name == name]
            assert ours and set(ours) == {t.qos.depth_for(1)}, name
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
