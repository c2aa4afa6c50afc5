"""Node parameters: out-of-range values are refused with a reason, at start and at run time."""

from __future__ import annotations

import dataclasses

import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

from ros_testing import two_prey_config
from wolfhunt_ros.core.schema import Bound, Param
from wolfhunt_ros.graph.params import ParameterError, descriptor
from wolfhunt_ros.nodes.coordinator import CoordinatorNode
from wolfhunt_ros.nodes.hunter import HunterNode
from wolfhunt_ros.nodes.world import WorldNode


def test_run_time_change_out_of_range_is_refused_and_the_old_value_kept(ros_context):
    world = WorldNode(context=ros_context)
    try:
        result = world.set_parameters([Parameter("hunter_timeout", value=-1.0)])[0]
        assert not result.successful
        assert "hunter_timeout" in result.reason and "range" in result.reason
        assert world.get_parameter("hunter_timeout").value == 5.0
        assert world.set_parameters([Parameter("hunter_timeout", value=2.5)])[0].successful
        assert world.get_parameter("hunter_timeout").value == 2.5
        read_only = world.set_parameters([Parameter("mode", value="lockstep")])[0]
        assert not read_only.successful
    finally:
        world.destroy_node()


def test_an_accepted_change_reaches_the_typed_parameters_and_the_pacer(ros_context):
    world = WorldNode(context=ros_context)  # real time, every node's default mode
    try:
        assert world.params.mode == "realtime" and world.pacer.command_timeout == 0.25
        assert world.set_parameters([Parameter("command_timeout", value=0.5)])[0].successful
        assert world.params.command_timeout == 0.5 and world.pacer.command_timeout == 0.5
        assert not world.set_parameters([Parameter("command_timeout", value=0.0)])[0].successful
        assert world.params.command_timeout == 0.5  # a refused value changes nothing
        with pytest.raises(dataclasses.FrozenInstanceError):
            world.params.command_timeout = 1.0  # type: ignore[misc]
    finally:
        world.destroy_node()


@pytest.mark.parametrize(("name", "bad", "kept"), [
    ("pose_timeout", 0.0, 1.0), ("roles_timeout", -2.0, 2.0), ("pose_timeout", "soon", 1.0)])
def test_a_hunter_refuses_bad_run_time_values_and_keeps_its_own(ros_context, name, bad, kept):
    hunter = HunterNode(context=ros_context, namespace="robot_1")
    try:
        result = hunter.set_parameters([Parameter(name, value=bad)])[0]
        assert not result.successful
        assert name in result.reason or "type" in result.reason
        assert hunter.get_parameter(name).value == kept
    finally:
        hunter.destroy_node()


@pytest.mark.parametrize(("node", "params", "words"), [
    (WorldNode, [Parameter("mode", value="fast")], "mode must be one of lockstep, realtime"),
    (WorldNode, [Parameter("seed", value=-5)], "seed: .*out of range"),
    (WorldNode, [Parameter("hunter_timeout", value="soon")], "hunter_timeout"),
    (HunterNode, [Parameter("robot", value="robot_9")], "'robot_9' is not a robot"),
    (HunterNode, [Parameter("mode", value="lockstep")], "pose_type: lockstep needs stamped"),
    (HunterNode, [Parameter("robot_pose_topic", value="/tb3/odom")],
     "robot_pose_topic: '/tb3/odom' has no {robot}"),
    (HunterNode, [Parameter("target_pose_topic", value="/prey pose")],
     "the pose topic of target, '/prey pose', is not valid"),
    (CoordinatorNode, [Parameter("pose_type", value="laser")],
     "pose_type must be one of pose, pose_stamped, odometry"),
])
def test_bad_start_up_value_is_refused_with_a_reason(ros_context, node, params, words):
    namespace = {"namespace": "robot_1"} if node is HunterNode and params[0].name != "robot" \
        else {}
    with pytest.raises(ParameterError, match=words):
        node(context=ros_context, parameter_overrides=params, **namespace)


@pytest.mark.parametrize(("node", "params", "words"), [
    (CoordinatorNode, [Parameter("target_pose_topic", value="/prey/odom")],
     r"^target_pose_topic: '/prey/odom' has no \{prey\} for the prey's name, and the config "
     r"has 2 prey; e.g. /\{prey\}/pose$"),
    (WorldNode, [Parameter("prey", value="teleop")],
     "^prey: teleop drives one prey, and the config has 2; allowed: scenario$"),
])
def test_a_config_of_several_prey_needs_a_topic_per_prey(ros_context, tmp_path, node, params,
                                                         words):
    config = two_prey_config(tmp_path / "two.yaml", 0)
    with pytest.raises(ParameterError, match=words):
        node(context=ros_context, parameter_overrides=[
            Parameter("config", value=str(config)), *params])
    # one prey: a topic of its own, without {prey}, is its topic
    coordinator = CoordinatorNode(context=ros_context, parameter_overrides=[
        Parameter("target_pose_topic", value="/prey/odom")])
    try:
        assert coordinator.count_subscribers("/prey/odom") == 1
    finally:
        coordinator.destroy_node()


def test_a_descriptor_carries_the_params_range_and_type():
    integer = descriptor(Param(500, "trail", bound=Bound(1, 100_000), name="trail_length"))
    assert integer.type == ParameterType.PARAMETER_INTEGER
    assert (integer.integer_range[0].from_value, integer.integer_range[0].to_value) == (
        1, 100_000)
    real = descriptor(Param(0.5, "period", bound=Bound(0.01, 60.0), name="resend_period",
                            read_only=False))
    assert real.type == ParameterType.PARAMETER_DOUBLE and not real.read_only
    assert (real.floating_point_range[0].from_value,
            real.floating_point_range[0].to_value) == (0.01, 60.0)
    choice = descriptor(Param("a", "letter", choices=("a", "b"), name="letter"))
    assert choice.description == "letter One of: a, b." and choice.read_only


def test_a_ros_range_cannot_be_open():
    with pytest.raises(ValueError, match="a ROS range is closed"):
        descriptor(Param(0.5, "gain", bound=Bound(0.0, None, low_open=True), name="gain"))
