#!/usr/bin/env python3
"""A stand-in world for wolfhunt's hunters, written only against the README's topic contract.

It imports nothing of wolfhunt: plain rclpy, geometry_msgs, nav_msgs and the scenario
file's YAML (docs/parameters.md documents its format). Like any other world a user might
have (another simulator, real robots), it publishes every robot's pose on ``/<robot>/pose``
and the prey's on ``/target/pose`` (``geometry_msgs/Pose``, map frame; ``--pose-type
pose_stamped`` or ``odometry`` publishes ``geometry_msgs/PoseStamped`` or
``nav_msgs/Odometry`` instead, ``--robot-topic /{robot}/odom`` and ``--prey-topic
/prey/odom`` other names), and moves each robot by the ``geometry_msgs/Twist`` on
``/<robot>/cmd_vel`` (holonomic: ``linear.x``, ``linear.y`` in the map frame). Its own
physics, its own prey and its own judge:

* robots: ``q += v dt`` at ``--rate`` Hz, kept inside the walls; a command older than
  0.5 s counts as zero;
* the prey: a random walk, one step of up to 1 unit per axis every second, reflected at
  the walls and drawn again if it lands in an obstacle;
* capture: at least 3 robots within 2 units of the prey, the prey strictly inside their
  convex hull (the largest angular gap between them, seen from the prey, below π);
* contacts: a robot body (radius 0.2) entering an obstacle or another body.

It ends at capture or after ``--max-seconds`` (publishing its final poses for one more
second, as a world that stays up would), prints one JSON line
(``{"captured": ..., "seconds": ..., "iterations": ..., "collisions": ...}``) and, with
``--result FILE``, writes it there too. Exit code 0 (captured or not), 2 on bad input.

    python examples/standin_world.py --config config/paper.yaml --seed 3
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
import time
from pathlib import Path

import rclpy
import yaml
from geometry_msgs.msg import Pose, PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.exceptions import InvalidTopicNameException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.validate_full_topic_name import validate_full_topic_name

RADIUS = 0.2
CAPTURE_RADIUS = 2.0
CAPTURE_HUNTERS = 3
COMMAND_TIMEOUT = 0.5
#: After the end it still publishes the final poses this long, as a world that stays up
#: would: the last poses of a best-effort stream may be lost, the world's final state not.
LINGER_SEC = 1.0
POSE_TYPES = {"pose": Pose, "pose_stamped": PoseStamped, "odometry": Odometry}


def read_scene(path: str) -> dict:
    """What the world needs of the scenario file: its walls, obstacles, robots and prey.

    :raises ValueError: the file cannot be read, or a field is missing or of a wrong kind.
    """
    try:
        scene = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot be read ({exc})") from None
    field = "workspace"
    try:
        ws = scene["workspace"]
        bounds = tuple(float(ws[k]) for k in ("x_min", "x_max", "y_min", "y_max"))
        field = "obstacles"
        obstacles = [(float(o["center"][0]), float(o["center"][1]), float(o["radius"]))
                     for o in scene["obstacles"]]
        field = "robots"
        robots = {str(r["name"]): [float(r["start"][0]), float(r["start"][1])]
                  for r in scene["robots"]}
        field = "target.start"
        prey = [float(scene["target"]["start"][0]), float(scene["target"]["start"][1])]
    except (KeyError, TypeError, IndexError, ValueError) as exc:
        raise ValueError(f"{field}: missing or not as docs/parameters.md says "
                         f"({type(exc).__name__}: {exc})") from None
    return {"bounds": bounds, "obstacles": obstacles, "robots": robots, "prey": prey}


class StandInWorld(Node):
    """Robots that obey cmd_vel, a randomly walking prey, and a judge of the capture."""

    def __init__(self, scene: dict, seed: int, rate: float, max_seconds: float,
                 pose_type: str = "pose", robot_topic: str = "/{robot}/pose",
                 prey_topic: str = "/target/pose") -> None:
        super().__init__("standin_world")
        self.bounds = scene["bounds"]
        self.obstacles = scene["obstacles"]
        self.names = list(scene["robots"])
        self.positions = {name: list(start) for name, start in scene["robots"].items()}
        self.prey = list(scene["prey"])
        self.commands: dict[str, tuple[float, float, float]] = {}
        self.random = random.Random(seed)
        self.dt = 1.0 / rate
        self.max_seconds = max_seconds
        self.started = time.monotonic()
        self.last_prey_step = self.started
        self.contacts: set[tuple[str, str]] = set()
        self.collisions = 0
        self.result: dict | None = None
        self.ended_at = math.inf
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.pose_type = pose_type
        kind = POSE_TYPES[pose_type]
        self.pose_pubs = {n: self.create_publisher(kind, robot_topic.replace("{robot}", n), qos)
                          for n in self.names}
        self.prey_pub = self.create_publisher(kind, prey_topic, qos)
        for name in self.names:
            self.create_subscription(Twist, f"/{name}/cmd_vel",
                                     lambda msg, n=name: self.on_cmd_vel(n, msg), qos)
        self.create_timer(self.dt, self.tick)

    def on_cmd_vel(self, name: str, msg: Twist) -> None:
        """Keep the newest command of robot ``name``."""
        self.commands[name] = (msg.linear.x, msg.linear.y, time.monotonic())

    def tick(self) -> None:
        """One physics step: move the robots (and the prey each second), judge, publish.

        Once the run has ended it only publishes the final poses again, for ``LINGER_SEC``.
        """
        if self.result is not None:
            self.publish()
            return
        now = time.monotonic()
        x_min, x_max, y_min, y_max = self.bounds
        for name, q in self.positions.items():
            vx, vy, at = self.commands.get(name, (0.0, 0.0, -math.inf))
            if now - at > COMMAND_TIMEOUT or not (math.isfinite(vx) and math.isfinite(vy)):
                vx = vy = 0.0
            q[0] = min(max(q[0] + vx * self.dt, x_min + RADIUS), x_max - RADIUS)
            q[1] = min(max(q[1] + vy * self.dt, y_min + RADIUS), y_max - RADIUS)
        if now - self.last_prey_step >= 1.0:
            self.last_prey_step = now
            self.walk_prey()
        self.count_contacts()
        self.publish()
        seconds = now - self.started
        if self.captured() or seconds > self.max_seconds:
            self.result = {"captured": self.captured(), "seconds": round(seconds, 3),
                           "iterations": math.floor(seconds), "collisions": self.collisions}
            self.ended_at = now

    def publish(self) -> None:
        """Every robot's pose and the prey's, as they are now."""
        for name, q in self.positions.items():
            self.pose_pubs[name].publish(self.message(q, name))
        self.prey_pub.publish(self.message(self.prey, "prey"))

    def message(self, q: list[float], name: str) -> Pose | PoseStamped | Odometry:
        """The pose at ``q`` as ``--pose-type`` says (stamped now, in frame ``map``)."""
        if self.pose_type == "pose":
            return pose(q)
        stamp = self.get_clock().now().to_msg()
        if self.pose_type == "pose_stamped":
            msg = PoseStamped(pose=pose(q))
        else:
            msg = Odometry(child_frame_id=name)
            msg.pose.pose = pose(q)
        msg.header.stamp, msg.header.frame_id = stamp, "map"
        return msg

    def free(self, point: list[float], clearance: float) -> bool:
        """Whether ``point`` is farther than ``clearance`` from every obstacle's surface."""
        return all(math.dist(point, (ox, oy)) > r + clearance for ox, oy, r in self.obstacles)

    def walk_prey(self) -> None:
        """One random-walk step of the prey."""
        x_min, x_max, y_min, y_max = self.bounds
        for _ in range(16):
            candidate = [reflect(self.prey[0] + self.random.uniform(-1, 1), x_min, x_max),
                         reflect(self.prey[1] + self.random.uniform(-1, 1), y_min, y_max)]
            if self.free(candidate, 0.0):
                self.prey = candidate
                return

    def count_contacts(self) -> None:
        """Count each new contact of a body with an obstacle or another body."""
        touching = set()
        for name, q in self.positions.items():
            if not self.free(q, RADIUS):
                touching.add((name, "obstacle"))
        for i, a in enumerate(self.names):
            for b in self.names[i + 1:]:
                if math.dist(self.positions[a], self.positions[b]) < 2 * RADIUS:
                    touching.add((a, b))
        self.collisions += len(touching - self.contacts)
        self.contacts = touching

    def captured(self) -> bool:
        """At least 3 robots near the prey, and the prey strictly inside their hull."""
        near = [q for q in self.positions.values()
                if math.dist(q, self.prey) <= CAPTURE_RADIUS]
        if len(near) < CAPTURE_HUNTERS:
            return False
        angles = sorted(math.atan2(q[1] - self.prey[1], q[0] - self.prey[0]) for q in near)
        gaps = [b - a for a, b in zip(angles, angles[1:], strict=False)]
        gaps.append(angles[0] + 2 * math.pi - angles[-1])
        return max(gaps) < math.pi


def pose(q: list[float]) -> Pose:
    """A pose at ``q``."""
    msg = Pose()
    msg.position.x, msg.position.y = float(q[0]), float(q[1])
    return msg


def reflect(value: float, low: float, high: float) -> float:
    """``value`` mirrored into ``[low, high]`` at the bound it crossed."""
    if value < low:
        value = 2 * low - value
    elif value > high:
        value = 2 * high - value
    return min(max(value, low), high)


def option_problem(args: argparse.Namespace, robots: dict) -> str | None:
    """What is wrong with the options (a rate, a topic, the result file), else ``None``."""
    if not (0 < args.rate < math.inf and args.max_seconds > 0):
        return "--rate must be a finite number > 0, --max-seconds a number > 0"
    for option, topics in (("--robot-topic", [args.robot_topic.replace("{robot}", n)
                                              for n in robots]),
                           ("--prey-topic", [args.prey_topic])):
        for topic in topics:
            try:
                validate_full_topic_name(topic)
            except InvalidTopicNameException as exc:
                why = str(exc).splitlines()[0].removeprefix("Invalid topic name: ").rstrip(":")
                return f"{option}: {topic!r} is not a topic name ({why})"
    if args.result is not None and (Path(args.result).is_dir()
                                    or not Path(args.result).parent.is_dir()):
        return f"--result: {args.result!r} is not a file in an existing folder"
    return None


def main() -> int:
    """Run the world until capture or ``--max-seconds``; print the result."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="the scenario YAML")
    parser.add_argument("--seed", type=int, default=0, help="the prey's random seed")
    parser.add_argument("--rate", type=float, default=10.0, help="physics rate in Hz")
    parser.add_argument("--max-seconds", type=float, default=200.0)
    parser.add_argument("--result", help="also write the result line here")
    parser.add_argument("--pose-type", choices=sorted(POSE_TYPES), default="pose",
                        help="the message type of the poses (default pose)")
    parser.add_argument("--robot-topic", default="/{robot}/pose",
                        help="each robot's pose topic, {robot} its name (default /{robot}/pose)")
    parser.add_argument("--prey-topic", default="/target/pose",
                        help="the prey's pose topic (default /target/pose)")
    args = parser.parse_args()
    try:
        scene = read_scene(args.config)
    except ValueError as exc:
        print(f"standin_world: error: --config {args.config}: {exc}", file=sys.stderr)
        return 2
    problem = option_problem(args, scene["robots"])
    if problem:
        print(f"standin_world: error: {problem}", file=sys.stderr)
        return 2
    rclpy.init()
    node = StandInWorld(scene, args.seed, args.rate, args.max_seconds, args.pose_type,
                        args.robot_topic, args.prey_topic)
    try:
        while rclpy.ok() and time.monotonic() - node.ended_at < LINGER_SEC:
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        result = node.result
        node.destroy_node()
        rclpy.try_shutdown()
    if result is None:
        return 1
    line = json.dumps(result)
    print(line, flush=True)
    if args.result:
        Path(args.result).write_text(line + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
