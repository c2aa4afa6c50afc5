"""The nodes' ROS parameters: declared once, read as a typed, frozen object.

A node's parameters are the fields of a frozen dataclass, each declared with
:func:`~wolfhunt_ros.core.schema.param` (default, meaning, range or choices, whether it may
change at run time): the same schema as the scenario's, from which the ROS descriptors and
the docs' tables are made. :class:`NodeParameters` declares them on a node, refuses a bad
start-up value with :class:`ParameterError` and a bad ``set_parameters`` with its reason,
and holds the node's current values as one object (:attr:`NodeParameters.value`), replaced
on each accepted change: the one path by which a run-time change reaches the node.

Every node shares :class:`CommonParams`; the hunters and the coordinator also
:class:`BrainParams`; the world has :class:`WorldParams`, the coordinator
:class:`CoordinatorParams`, a hunter :class:`HunterParams`.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..core.config import load_with_overrides
from ..core.scenario import MAX_ITERATIONS_BOUND, SEED_BOUND, Scenario
from ..core.schema import Bound, Param, param, params_of
from .convert import POSE_TYPES
from .topics import PREY_POSE, ROBOT_POSE

#: The timing modes of a graph: every node of one graph must run in the same.
MODES = ("lockstep", "realtime")
#: The one default of every node's ``mode``: real time, the mode that works against any
#: world (a bare ``world``, ``coordinator`` and ``hunter`` run together in it).
DEFAULT_MODE = "realtime"


class ParameterError(ValueError):
    """A node was started with a parameter value it refuses."""


@dataclass(frozen=True)
class CommonParams:
    """Every node's parameters: the scenario and the overrides of its seed and length."""

    config: str = param("", description="Scenario YAML (empty: the paper's scenario, "
                        "config/paper.yaml). Every process of a graph must use the same file.")
    seed: int = param(-1, description="Random seed; -1 takes the seed of the config file.",
                      bound=Bound(-1, SEED_BOUND.high))
    max_iterations: int = param(0, description="Iteration limit (and max_iteration of eq. "
                                "7); 0 takes the config file's.",
                                bound=Bound(0, MAX_ITERATIONS_BOUND.high))
    mode: str = param(DEFAULT_MODE, description="Timing: lockstep or realtime; every node of "
                      "a graph must use the same.", choices=MODES)

    @property
    def lockstep(self) -> bool:
        """Whether the node runs in lockstep (its ``mode``)."""
        return self.mode == "lockstep"

    def scenario(self) -> Scenario:
        """The scenario that ``config``, ``seed`` and ``max_iterations`` name."""
        return load_with_overrides(self.config, seed=self.seed if self.seed >= 0 else None,
                                   max_iterations=self.max_iterations or None, name_of=str)


@dataclass(frozen=True)
class BrainParams(CommonParams):
    """The parameters of the hunters and the coordinator: how they pace, where the poses are."""

    mode: str = param(DEFAULT_MODE, description="Timing: realtime (decide on its own clock "
                      "from the newest poses; any world that publishes the poses and obeys "
                      "cmd_vel) or lockstep (answer each step of the world's /wolfhunt/step "
                      "barrier; needs stamped poses). Every node of a graph must use the same "
                      "mode.", choices=MODES)
    pose_type: str = param("pose", description="Message type of the pose topics: pose "
                           "(geometry_msgs/Pose), pose_stamped (geometry_msgs/PoseStamped) or "
                           "odometry (nav_msgs/Odometry); lockstep needs a stamped one.",
                           choices=tuple(POSE_TYPES))
    robot_pose_topic: str = param(ROBOT_POSE.name, description="Pose topic of every robot "
                                  "of the config, {robot} standing for its name (a hunter "
                                  "reads its own robot's on its relative topic pose instead).")
    target_pose_topic: str = param(PREY_POSE.name, description="Pose topic of every prey, "
                                   "{prey} standing for its name (target, target_2, ... in the "
                                   "order of the config's target.start); a topic without {prey} "
                                   "serves a config of one prey only.")
    pose_timeout: float = param(1.0, description="Realtime: seconds without a pose after "
                                "which it is stale: a hunter commands a stop (a zero Twist on "
                                "cmd_vel) when its own is; the coordinator leaves a robot "
                                "whose pose is stale out of the roles.",
                                bound=Bound(0.01, 3600.0), read_only=False)
    @property
    def pose_class(self) -> type:
        """The message class of the pose topics (``pose_type``)."""
        return POSE_TYPES[self.pose_type]

    def check(self, prey_count: int) -> None:
        """Refuse what the fields allow one by one but not together.

        :raises ParameterError: lockstep with unstamped poses, a robot topic pattern
            without ``{robot}``, or a prey topic without ``{prey}`` for several prey.
        """
        if self.lockstep and self.pose_type == "pose":
            raise ParameterError("pose_type: lockstep needs stamped poses (pose_stamped or "
                                 "odometry) to tell the steps apart, got 'pose'")
        if "{robot}" not in self.robot_pose_topic:
            raise ParameterError(f"robot_pose_topic: {self.robot_pose_topic!r} has no "
                                 "{robot} for the robot's name, e.g. /{robot}/pose")
        if prey_count > 1 and "{prey}" not in self.target_pose_topic:
            raise ParameterError(f"target_pose_topic: {self.target_pose_topic!r} has no "
                                 f"{{prey}} for the prey's name, and the config has "
                                 f"{prey_count} prey; e.g. /{{prey}}/pose")


@dataclass(frozen=True)
class WorldParams(CommonParams):
    """The world's parameters: its timing, its prey, where its results go."""

    mode: str = param(DEFAULT_MODE, description="Timing: lockstep (wait for every hunter each "
                      "step) or realtime (fixed control rate).", choices=MODES)
    prey: str = param("scenario", description="The prey's motion: the scenario's "
                      "prey.motion (the paper's random walk, evasive, or maxmin, voronoi or gap "
                      "at the control rate), or teleop (it obeys a Twist on /target/cmd_vel; a "
                      "config of one prey only).", choices=("scenario", "teleop"))
    summary_path: str = param("", description="Where to write the run's summary (JSON); "
                              "empty: nowhere.")
    trace_path: str = param("", description="Where to write the run's trace (JSON Lines, a "
                            "line per iteration as it happens, in <path>.partial until the run "
                            "ends); empty: nowhere.")
    start_timeout: float = param(30.0, description="Seconds to wait for every hunter and the "
                                 "coordinator to appear before the first step; then the hunt "
                                 "starts with those present.", bound=Bound(0.0, 3600.0))
    hunter_timeout: float = param(5.0, description="Lockstep: seconds without an answer to a "
                                  "step after which a hunter is marked inactive and its robot "
                                  "stops.", bound=Bound(0.01, 3600.0), read_only=False)
    resend_period: float = param(0.5, description="Lockstep: seconds between re-sends of a "
                                 "step that is still missing answers.",
                                 bound=Bound(0.01, 60.0), read_only=False)
    command_timeout: float = param(0.25, description="Realtime: age in seconds after which a "
                                   "cmd_vel is stale and the robot (or a teleoperated prey) "
                                   "stops.", bound=Bound(0.001, 60.0), read_only=False)
    trail_length: int = param(500, description="Positions kept in each marker trail.",
                              bound=Bound(1, 100_000))
    wait_for_recorder: str = param("", description="Bag folder of a recorder to wait for "
                                   "before the first step: the hunt starts once a recorder "
                                   "announces this folder on /wolfhunt/recorder/ready, i.e. "
                                   "that it hears every topic, and each of the world's "
                                   "publishers has matched the recorder's reader (empty: no "
                                   "wait; the start_timeout still applies).")


@dataclass(frozen=True)
class CoordinatorParams(BrainParams):
    """The coordinator's parameters: the brains', and where it writes an end it judged."""

    end_path: str = param("", description="Realtime, against another world (run_demo.sh "
                          "--no-world): end the run when its own poses show every prey "
                          "caught (the paper's rule, with half the fitness tolerance to "
                          "spare; once the world is silent, in its last poses), its own count "
                          "of iterations reaches max_iterations, or the world's status says "
                          "so, and write that end to this file (JSON); empty: the hunt ends "
                          "when the world says so.")


@dataclass(frozen=True)
class HunterParams(BrainParams):
    """A hunter's parameters: the brains', its robot and its wait for the roles."""

    robot: str = param("", description="This robot's name in the config; empty: the node's "
                       "namespace.")
    roles_timeout: float = param(2.0, description="Lockstep: seconds a decision waits for "
                                 "the coordinator's roles of the iteration before it goes on "
                                 "with the last roles it has (or holds its position if it "
                                 "never had any).", bound=Bound(0.0, 3600.0), read_only=False)


def descriptor(spec: Param) -> ParameterDescriptor:
    """The ROS descriptor of a node's parameter ``spec``, announced to ROS tools.

    A number's range becomes the descriptor's (ROS ranges are closed: an open end is not
    allowed here), so that rclpy itself refuses a wrong type, NaN, infinity or a value out
    of range; :meth:`Param.problem` checks a string's choices.
    """
    allowed = f" One of: {', '.join(spec.choices)}." if spec.choices else ""
    result = ParameterDescriptor(name=spec.name, description=spec.description + allowed,
                                 read_only=spec.read_only)
    bound = spec.bound
    if bound is None or isinstance(spec.default, bool):
        return result
    if bound.low is None or bound.low_open or bound.high_open:
        raise ValueError(f"parameter {spec.name}: a ROS range is closed, with a low end; "
                         f"got {bound.describe()}")
    if spec.integer:
        result.type = ParameterType.PARAMETER_INTEGER
        result.integer_range = [IntegerRange(
            from_value=int(bound.low),
            to_value=int(bound.high if bound.high is not None else 2**62), step=0)]
    else:
        result.type = ParameterType.PARAMETER_DOUBLE
        result.floating_point_range = [FloatingPointRange(
            from_value=float(bound.low),
            to_value=float(bound.high if bound.high is not None else sys.float_info.max),
            step=0.0)]
    return result


P = TypeVar("P", bound=CommonParams)


class NodeParameters(Generic[P]):
    """A node's parameters of the dataclass ``schema``: declared, checked, kept current.

    On construction every field is declared with its descriptor and its start-up value
    checked (:class:`ParameterError`). A later ``set_parameters`` with a bad value is
    refused with the reason, and the node keeps its old value; an accepted one replaces
    :attr:`value` and then calls ``on_change`` with it.
    """

    def __init__(self, node: Node, schema: type[P],
                 on_change: Callable[[P], None] | None = None) -> None:
        self._specs = {spec.name: spec for spec in params_of(schema)}
        self._on_change = on_change
        values: dict[str, Any] = {}
        for spec in self._specs.values():
            try:
                value = node.declare_parameter(spec.name, spec.default, descriptor(spec)).value
            except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
                # rclpy's own check of the descriptor's type and range
                raise ParameterError(f"{spec.name}: {exc}") from None
            problem = spec.problem(value)
            if problem is not None:
                raise ParameterError(problem)
            values[spec.name] = value
        self.value: P = schema(**values)
        node.add_on_set_parameters_callback(self._check)
        node.add_post_set_parameters_callback(self._take)

    def _check(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            spec = self._specs.get(p.name)
            problem = spec.problem(p.value) if spec is not None else None
            if problem is not None:
                return SetParametersResult(successful=False, reason=problem)
        return SetParametersResult(successful=True)

    def _take(self, params: list[Parameter]) -> None:
        changed = {p.name: p.value for p in params if p.name in self._specs}
        if changed:
            self.value = dataclasses.replace(self.value, **changed)
            if self._on_change is not None:
                self._on_change(self.value)
