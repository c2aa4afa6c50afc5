"""The node graph in one process: it hunts, and reproduces the core's trace exactly."""

from __future__ import annotations

import dataclasses
import threading

import pytest
import yaml
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ros_testing import spin_until, two_prey_config
from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    scenario_to_dict,
    with_drive,
    with_hunt_overrides,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.graph.support import NodeExecutor
from wolfhunt_ros.nodes.inprocess import build_graph

#: Bounded waits, generous for a loaded 2-core machine; a slow machine only waits longer.
HUNT_TIMEOUT_SEC = 300.0
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def hunt(context, config, seed, tmp_path, robots=None, **world_params):
    trace, summary = tmp_path / "trace.jsonl", tmp_path / "summary.json"
    graph = build_graph(context, str(config), seed,
                        {"trace_path": str(trace), "summary_path": str(summary),
                         **world_params}, robots=robots)
    executor = SingleThreadedExecutor(context=context)
    try:
        graph.add_to(executor)
        done = spin_until(executor, lambda: graph.world.finished, HUNT_TIMEOUT_SEC)
        assert done, f"the hunt did not end within {HUNT_TIMEOUT_SEC} s"
        world = graph.world
        pacer = world.pacer
        counts = {"steps": world.hunt.world.step, "pacer": type(pacer).__name__,
                  "late": getattr(pacer, "late", 0),
                  "answers": getattr(pacer, "expected_commands", 0)}
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    return read_jsonl(trace), yaml.safe_load(summary.read_text()), counts


def test_paper_scenario_ends_in_capture(ros_context, tmp_path):
    trace, summary, _ = hunt(ros_context, default_scenario_path(), 0, tmp_path)
    assert summary["captured"] and summary["complete"]
    assert summary["collisions"] == 0
    assert len(trace) == summary["iterations"] + 1


def three_robot_config(tmp_path):
    data = scenario_to_dict(load_scenario(default_scenario_path()))
    data["robots"] = data["robots"][:3]
    data["wsa"]["antagonism"] = 1.5
    path = tmp_path / "three.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("robots", [4, 3])
@pytest.mark.parametrize("seed", [1, 7])
def test_lockstep_trace_equals_the_core_trace(ros_context, tmp_path, robots, seed):
    config = default_scenario_path() if robots == 4 else three_robot_config(tmp_path)
    trace, summary, counts = hunt(ros_context, config, seed, tmp_path)
    expected = run(dataclasses.replace(load_scenario(config)), seed)
    assert trace == expected.trace  # floats compared exactly, to the last bit
    assert summary == expected.summary
    assert counts["pacer"] == "LockstepPacer"  # late commands are a real-time count


def encircle_config(tmp_path, prey=None, speed_ratio=None, max_iterations=None):
    """The paper's scene under the encircle strategy, with the prey model given."""
    scenario = with_hunt_overrides(load_scenario(default_scenario_path()), "encircle", prey,
                                   speed_ratio)
    data = scenario_to_dict(scenario)
    if max_iterations is not None:
        data["max_iterations"] = max_iterations
    path = tmp_path / "encircle.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(("prey", "seed"), [(None, 1), ("evasive", 3)],
                         ids=["random-prey", "evasive-prey"])
def test_lockstep_trace_equals_the_core_trace_under_encircle(ros_context, tmp_path, prey,
                                                              seed):
    # The evasive prey at 0.8 x v_max escapes: 80 iterations of flight are enough.
    config = encircle_config(tmp_path, prey, 0.8 if prey else None,
                             80 if prey else None)
    trace, summary, _ = hunt(ros_context, config, seed, tmp_path)
    expected = run(load_scenario(config), seed)
    assert trace == expected.trace  # the ring went through the messages bit for bit
    assert summary == expected.summary
    assert {r["behaviour"] for line in trace for r in line["robots"].values()} \
        == {"encircling"}


def test_realtime_runs_at_the_control_rate_and_a_silent_robot_stops(ros_context, tmp_path):
    # Hunters for three of the four robots; robot_4 never gets a command and must not move.
    trace, summary, counts = hunt(ros_context, default_scenario_path(), 0, tmp_path,
                                  robots=["robot_1", "robot_2", "robot_3"], mode="realtime",
                                  max_iterations=3, start_timeout=1.0)
    assert summary["complete"] and summary["iterations"] <= 3
    assert len(trace) == summary["iterations"] + 1
    assert summary["path_length"]["robot_4"] == 0.0
    assert all(summary["path_length"][f"robot_{i}"] > 0.0 for i in (1, 2, 3))
    # Every tick expects an answer from each of the four robots; robot_4's never comes.
    assert counts["answers"] == 4 * counts["steps"] > 0
    assert counts["steps"] <= counts["late"] <= counts["answers"]
    # Only robot_4 missed the hunt: the others commanded in every iteration (no outage at
    # iteration 0 either, where their first commands come after the first decision).
    assert [(o["node"], o["from_iteration"], o["to_iteration"]) for o in summary["outages"]] \
        == [("robot_4", 0, None)]


def test_realtime_ticks_are_taken_by_the_executor_not_by_the_ticks_thread(ros_context,
                                                                          tmp_path):
    # The world's thread only says when a tick is due; the executor that takes the
    # commands takes the tick, after the messages that came before it (the next test).
    graph = build_graph(ros_context, str(default_scenario_path()), 0,
                        {"mode": "realtime", "max_iterations": 2, "start_timeout": 1.0})
    executor = NodeExecutor(context=ros_context)
    ticks = []
    advance = graph.world._advance

    def recorded() -> None:
        ticks.append(threading.current_thread())
        advance()

    graph.world._advance = recorded
    try:
        graph.add_to(executor)
        assert spin_until(executor, lambda: graph.world.finished, HUNT_TIMEOUT_SEC)
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
    assert len(ticks) == graph.world.hunt.world.step + 1 > 1  # every step, and the end
    assert set(ticks) == {threading.current_thread()}


def test_the_events_executor_takes_a_task_after_the_messages_that_came_before_it(
        ros_context, ros_node):
    node = ros_node("fifo")
    executor = NodeExecutor(context=ros_context)
    executor.add_node(node)
    taken = []
    publisher = node.create_publisher(String, "/fifo", RELIABLE)
    node.create_subscription(String, "/fifo", lambda m: taken.append(m.data), RELIABLE)
    try:
        # the executor takes the subscription's messages once it has taken one
        publisher.publish(String(data="first"))
        assert spin_until(executor, lambda: taken == ["first"], 30.0)
        taken.clear()
        for k in range(3):
            publisher.publish(String(data=f"before {k}"))
        # in the node's reader (acknowledged), not yet taken: the executor is not spun
        assert publisher.wait_for_all_acked(Duration(seconds=30))
        executor.create_task(lambda: taken.append("task"))
        publisher.publish(String(data="after"))
        assert spin_until(executor, lambda: len(taken) == 5, 30.0)
    finally:
        executor.shutdown(timeout_sec=5.0)
    assert taken == ["before 0", "before 1", "before 2", "task", "after"]


@pytest.mark.parametrize(("strategy", "scene"), [("paper", 0), ("encircle", 1)])
def test_a_two_prey_lockstep_trace_equals_the_core_trace(ros_context, tmp_path, strategy,
                                                          scene):
    # Scene 0 under paper catches the first prey first, scene 1 under encircle the second.
    config = two_prey_config(tmp_path / "two.yaml", scene, strategy)
    trace, summary, _ = hunt(ros_context, config, scene, tmp_path)
    expected = run(load_scenario(config), scene)
    assert trace == expected.trace  # packs, roles and rings went through the messages
    assert summary == expected.summary
    assert summary["captured"] and len(summary["prey"]) == 2
    # the hunters were allocated anew after the first capture: all on the second prey
    assert len({tuple(r["prey"] for r in line["robots"].values()) for line in trace}) > 1


def diff_drive_config(tmp_path, strategy="paper"):
    """The paper's scene with diff-drive robots (headings toward the prey by default)."""
    scenario = with_drive(with_hunt_overrides(load_scenario(default_scenario_path()), strategy,
                                              None, None), "diff_drive")
    path = tmp_path / f"diff-{strategy}.yaml"
    path.write_text(yaml.safe_dump(scenario_to_dict(scenario)))
    return path


@pytest.mark.parametrize("strategy", ["paper", "encircle", "hull"])
def test_lockstep_diff_drive_robots_reproduce_the_core_trace(ros_context, tmp_path, strategy):
    config = diff_drive_config(tmp_path, strategy)
    trace, summary, _ = hunt(ros_context, config, 2, tmp_path)
    expected = run(load_scenario(config), 2)
    # poses and headings went through quaternions, commands through (linear.x, angular.z)
    assert trace == expected.trace
    assert summary == expected.summary
    assert all("heading" in r for r in trace[-1]["robots"].values())


def test_real_time_diff_drive_robots_turn_and_move(ros_context, tmp_path):
    trace, summary, _ = hunt(ros_context, diff_drive_config(tmp_path), 0, tmp_path,
                             mode="realtime", max_iterations=3)
    assert summary["complete"] and summary["collisions"] == 0
    assert all(length > 0.0 for length in summary["path_length"].values())
    first, last = trace[0]["robots"], trace[-1]["robots"]
    assert any(first[n]["heading"] != last[n]["heading"] for n in first)


@pytest.mark.parametrize(("strategy", "prey"), [("voronoi", "maxmin"), ("encircle", "voronoi"),
                                                ("encircle", "maxmin"), ("paper", "gap"),
                                                ("hull", "gap"), ("hull", "evasive")])
def test_lockstep_fast_evaders_and_per_step_steering_reproduce_the_core(ros_context, tmp_path,
                                                                        strategy, prey):
    # The prey moves at every control step, the hunters re-target at every control step.
    scenario = with_hunt_overrides(load_scenario(default_scenario_path()), strategy, prey, 1.0)
    config = tmp_path / f"{strategy}-{prey}.yaml"
    data = scenario_to_dict(scenario)
    data["max_iterations"] = 30
    config.write_text(yaml.safe_dump(data))
    trace, summary, _ = hunt(ros_context, config, 5, tmp_path)
    expected = run(load_scenario(config), 5)
    assert trace == expected.trace
    assert summary == expected.summary


SENSING = {"pose_noise": 0.05, "pose_delay": 0.1, "pose_drop": 0.1}
"""Noisy, late and lost poses; diff-drive robots add ``yaw_noise`` (holonomic ones have none)."""


def reproduces_the_core(context, tmp_path, scenario, seed, **sections):
    """Hunt ``scenario`` with ``sections`` set (lockstep graph); it equals the core's run."""
    data = {**scenario_to_dict(scenario), **sections}
    config = tmp_path / "scenario.yaml"
    config.write_text(yaml.safe_dump(data))
    trace, summary, _ = hunt(context, config, seed, tmp_path)
    expected = run(load_scenario(config), seed)
    assert trace == expected.trace
    assert summary == expected.summary
    return load_scenario(config), trace


@pytest.mark.parametrize(("drive", "strategy"), [("holonomic", "paper"),
                                                 ("diff_drive", "encircle")])
def test_lockstep_graph_with_noisy_late_and_lost_poses_reproduces_the_core(ros_context,
                                                                            tmp_path, drive,
                                                                            strategy):
    # The world publishes what the team sees (eqs. S1-S4); the trace stays the truth's.
    scenario = with_drive(with_hunt_overrides(load_scenario(default_scenario_path()),
                                              strategy, None, None), drive)
    sensing = {**SENSING, "yaw_noise": 0.05} if drive == "diff_drive" else SENSING
    seen, trace = reproduces_the_core(ros_context, tmp_path, scenario, 3, max_iterations=30,
                                      sensing=sensing)
    ideal = run(dataclasses.replace(seen, sensing=type(scenario.sensing)()), 3)
    assert trace != ideal.trace  # the hunters saw something else than the truth


def test_real_time_graph_with_lost_poses_hunts_on(ros_context, tmp_path):
    data = scenario_to_dict(load_scenario(default_scenario_path()))
    data["sensing"] = {"pose_drop": 0.3, "pose_delay": 0.1}
    config = tmp_path / "lossy.yaml"
    config.write_text(yaml.safe_dump(data))
    trace, summary, _ = hunt(ros_context, config, 0, tmp_path, mode="realtime",
                             max_iterations=4)
    assert summary["complete"] and summary["collisions"] == 0
    assert all(length > 0.0 for length in summary["path_length"].values())


@pytest.mark.parametrize("drive", ["holonomic", "diff_drive"])
def test_a_lockstep_graph_on_mujoco_reproduces_the_core(ros_context, tmp_path, drive):
    # The world's rigid bodies behind the same topics: the hunters see only poses.
    reproduces_the_core(ros_context, tmp_path,
                        with_drive(load_scenario(default_scenario_path()), drive), 6,
                        max_iterations=20, world={"engine": "mujoco"})


@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_a_hunter_hears_only_the_poses_the_world_publishes_never_its_truth(ros_context,
                                                                            tmp_path, mode):
    # Under imperfect sensing the truth is in the world's trace and markers only: a hunter
    # subscribes to the published poses (odometry in lockstep), the roles, the status and,
    # in lockstep, the step barrier, and to nothing else.
    graph = build_graph(ros_context, str(default_scenario_path()), 0, {"mode": mode})
    try:
        scenario = load_scenario(default_scenario_path())
        pose = "odom" if mode == "lockstep" else "pose"
        allowed = {*(f"/{n}/{pose}" for n in scenario.robot_names), f"/target/{pose}",
                   "/wolfhunt/roles", "/wolfhunt/status",
                   *(("/wolfhunt/step",) if mode == "lockstep" else ())}
        for hunter in graph.hunters:
            heard = {name for name, _ in hunter.get_subscriber_names_and_types_by_node(
                hunter.get_name(), hunter.get_namespace())}
            assert heard == allowed, hunter.get_namespace()
    finally:
        graph.destroy()
