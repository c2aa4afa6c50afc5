"""The world's pose topics: every robot's and every prey's ``Pose`` and ``Odometry``.

Each robot publishes on ``/<robot>/pose`` (``geometry_msgs/Pose``) and ``/<robot>/odom``
(``nav_msgs/Odometry``, stamped with the step's sim time, its twist the command of the last
step), each prey the same on its own (``/target``, ``/target_2``, ...). What they carry is
the step's :class:`~wolfhunt_ros.core.sensing.Observation`, what the team is given of the
state: in real time a lost pose is not sent; in lockstep, where every step waits for every
pose, the one its receivers keep is sent instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from geometry_msgs.msg import Pose
from nav_msgs.msg import Odometry
from rclpy.node import Node

from ..core.drive import TwistFields
from ..core.prey import prey_name
from ..core.sensing import Observation
from .convert import IDENTITY, odometry_to_cdr, pose_to_msg, sim_time_ns
from .support import topic_qos
from .topics import PREY_ODOM, PREY_POSE, ROBOT_ODOM, ROBOT_POSE

STILL: TwistFields = (0.0, 0.0, 0.0)
"""The prey's odometry twist (the world reports no prey velocity)."""


class PosePublishers:
    """The pose and odometry publishers of every robot (``names``) and prey."""

    def __init__(self, node: Node, names: Sequence[str], prey_count: int) -> None:
        self.names = tuple(names)
        self.frames = (*(f"{n}/base_link" for n in names),
                       *(f"{prey_name(k)}/base_link" for k in range(prey_count)))
        self.poses = [node.create_publisher(Pose, ROBOT_POSE.of(n), topic_qos(ROBOT_POSE))
                      for n in names] + [
            node.create_publisher(Pose, PREY_POSE.of_prey(k), topic_qos(PREY_POSE))
            for k in range(prey_count)]
        self.odoms = [node.create_publisher(Odometry, ROBOT_ODOM.of(n), topic_qos(ROBOT_ODOM))
                      for n in names] + [
            node.create_publisher(Odometry, PREY_ODOM.of_prey(k), topic_qos(PREY_ODOM))
            for k in range(prey_count)]

    @property
    def publishers(self) -> list[Any]:
        """Every publisher, poses then odometry."""
        return [*self.poses, *self.odoms]

    def publish(self, seen: Observation, twists: Sequence[TwistFields], step: int,
                control_period: float, lost_too: bool) -> None:
        """Publish the step's observation (``twists``: each robot's odometry twist).

        ``lost_too``: publish a lost pose as the receivers keep it (lockstep); otherwise a
        lost pose is not sent. Each topic is published only to subscribers: nobody may
        want the plain poses (or the odometry) at all.
        """
        orientations = seen.orientations
        n = len(self.names)
        stamp = sim_time_ns(step, control_period)
        points = [*seen.positions.tolist(), *seen.targets]
        for i, point in enumerate(points):
            if not (lost_too or seen.delivered[i]):
                continue
            orientation = (orientations[i] if orientations is not None and i < n
                           else IDENTITY)
            if self.poses[i].get_subscription_count():
                self.poses[i].publish(pose_to_msg(point, orientation))
            if self.odoms[i].get_subscription_count():
                self.odoms[i].publish(odometry_to_cdr(point, twists[i] if i < n else STILL,
                                                      stamp, self.frames[i], orientation))
