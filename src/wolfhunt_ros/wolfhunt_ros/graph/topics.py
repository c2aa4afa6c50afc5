"""The graph's topics, each declared once: name, type, QoS and who uses it (no rclpy here).

The nodes create their publishers and subscriptions from these declarations
(:func:`wolfhunt_ros.graph.support.topic_qos` builds the rclpy profile), the bag tools read the
names, and :func:`wolfhunt_ros.tools.doc_tables.topic_table` writes the README's topic table from
them, so the three cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.prey import prey_name


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile as data: graph.support builds the rclpy ``QoSProfile`` from it.

    History is always keep last ``depth``; ``per_prey`` makes the depth the number of prey.
    """

    reliable: bool
    transient_local: bool
    depth: int = 1
    per_prey: bool = False

    def depth_for(self, prey_count: int) -> int:
        """The keep-last depth in a hunt of ``prey_count`` prey."""
        return prey_count if self.per_prey else self.depth

    def describe(self) -> str:
        """E.g. ``reliable, volatile, keep last 100``."""
        depth = "K" if self.per_prey else self.depth
        return (f"{'reliable' if self.reliable else 'best effort'}, "
                f"{'transient local' if self.transient_local else 'volatile'}, "
                f"keep last {depth}")


#: Every message of a lockstep run matters (the bag must hold them all): reliable, with a
#: queue longer than the handful of messages in flight in one step.
STREAM = QosSpec(reliable=True, transient_local=False, depth=100)
#: The hunters' decisions: every one matters, and a subscriber that matches a (restarted)
#: hunter late, a recorder say, still gets the ones it published before the match.
DECISIONS = QosSpec(reliable=True, transient_local=True, depth=100)
#: Latched state: a late joiner gets the last message.
LATCHED = QosSpec(reliable=True, transient_local=True, depth=1)
#: The roles: latched, one assignment per pack (one per prey at most), so that a late
#: joiner gets all of the newest iteration's.
ROLES_LATCHED = QosSpec(reliable=True, transient_local=True, per_prey=True)
#: Velocity commands: only the newest matters.
COMMANDS = QosSpec(reliable=True, transient_local=False, depth=10)
#: Poses in real time, from whatever publishes them: best effort accepts reliable and
#: best-effort publishers alike (robots' odometry is often best effort), newest only; and
#: /clock, as ROS's own ClockQoS.
SENSOR = QosSpec(reliable=False, transient_local=False, depth=1)


@dataclass(frozen=True)
class GraphTopic:
    """One topic of the graph: its name (``{robot}``, ``{prey}`` patterns), type and QoS.

    ``publisher`` and ``subscribers`` say who uses it, for the README's topic table; the
    notes add to its type and QoS columns, ``examples`` to its name column.
    """

    name: str
    msg_type: str  # pkg/msg/Name
    qos: QosSpec
    publisher: str
    subscribers: str
    type_note: str = ""
    qos_note: str = ""
    examples: str = ""

    @property
    def leaf(self) -> str:
        """The name relative to a robot's namespace (``pose`` of ``/{robot}/pose``)."""
        return self.name.rsplit("/", 1)[1]

    def of(self, robot: str) -> str:
        """This per-robot topic of ``robot``, e.g. ``/robot_1/pose``."""
        return self.name.format(robot=robot)

    def of_prey(self, prey: int) -> str:
        """This per-prey topic of prey index ``prey``, e.g. ``/target/pose``."""
        return self.name.format(prey=prey_name(prey))


_HEADING = "orientation: the heading's yaw quaternion; identity for holonomic robots"
_TWIST = ("holonomic: `linear.x`, `linear.y` in the map frame; diff_drive: `linear.x` "
          "along the heading and `angular.z`, `linear.y` 0")
_WORLD = "world (only while it has subscribers)"
#: The subscriptions of the control topics keep more than the publishers (support.reader_qos).
_DEEP = "the nodes' subscriptions keep at least the last 100 (docs/security.md)"

#: Every robot's pose, ``{robot}`` standing for its name (the default of the hunters' and
#: coordinator's ``robot_pose_topic``).
ROBOT_POSE = GraphTopic(
    "/{robot}/pose", "geometry_msgs/msg/Pose", STREAM, _WORLD,
    "hunters and coordinator in real time (their default `pose_type:=pose`), users",
    type_note=_HEADING)
#: Every prey's pose, ``{prey}`` standing for its name (``target``, ``target_2``, ...; the
#: default of the hunters' and coordinator's ``target_pose_topic``).
PREY_POSE = GraphTopic(
    "/{prey}/pose", "geometry_msgs/msg/Pose", STREAM, _WORLD,
    "hunters and coordinator in real time, users",
    examples="`/target/pose`, `/target_2/pose`, ...")
#: The world's stamped pose of each robot, the one lockstep computes from.
ROBOT_ODOM = GraphTopic(
    "/{robot}/odom", "nav_msgs/msg/Odometry", STREAM, _WORLD,
    "hunters and coordinator in lockstep, users",
    type_note="stamp: the step's sim time; pose in `map`, orientation as on `pose`; twist: "
              "the command of the last step, child frame `<robot>/base_link`")
PREY_ODOM = GraphTopic(
    "/{prey}/odom", "nav_msgs/msg/Odometry", STREAM, _WORLD,
    "hunters and coordinator in lockstep", type_note="twist zero",
    examples="`/target/odom`, ...")
STEP = GraphTopic(
    "/wolfhunt/step", "wolfhunt_msgs/msg/Step", STREAM,
    "world (after each step's poses; in real time with `lockstep` false and no active "
    "robots)", "hunters and coordinator in lockstep")
ROBOT_CMD_VEL = GraphTopic(
    "/{robot}/cmd_vel", "geometry_msgs/msg/Twist", COMMANDS, "hunter", "world",
    type_note=_TWIST, qos_note=_DEEP)
ROBOT_DECISION = GraphTopic(
    "/{robot}/decision", "wolfhunt_msgs/msg/HunterDecision", DECISIONS,
    "hunter (at each decision)", "world (the trace, the markers)",
    qos_note="a subscriber that matches a restarted hunter late still gets its decisions")
ROLES = GraphTopic(
    "/wolfhunt/roles", "wolfhunt_msgs/msg/RoleArray", ROLES_LATCHED, "coordinator",
    "hunters, world (the rings, for the markers)", type_note="one per pack and decision",
    qos_note=f"latched; K the number of prey, 1 with one prey; {_DEEP}")
#: A teleoperated prey's command (the first prey's; ``prey:=teleop`` hunts one prey).
TARGET_CMD_VEL = GraphTopic(
    "/target/cmd_vel", "geometry_msgs/msg/Twist", COMMANDS, "`wolfhunt-teleop` (any teleop)",
    "world (`prey:=teleop`)")
STATUS = GraphTopic(
    "/wolfhunt/status", "wolfhunt_msgs/msg/HuntStatus", LATCHED, "world",
    "hunters and coordinator (they end their run when it says the hunt is over and their "
    "own poses confirm it, or the world falls silent after it; in real time the "
    "coordinator also takes the prey still hunted from it), users",
    qos_note=f"latched; {_DEEP}")
MARKERS = GraphTopic(
    "/wolfhunt/markers", "visualization_msgs/msg/MarkerArray", STREAM, _WORLD,
    "(RViz, Foxglove)")
SCENARIO = GraphTopic(
    "/wolfhunt/scenario", "std_msgs/msg/String", LATCHED, "world",
    "(recorders, plots: the scenario as YAML)", qos_note="latched")
RECORDER_READY = GraphTopic(
    "/wolfhunt/recorder/ready", "std_msgs/msg/String", LATCHED, "recorder (its bag folder)",
    "world (`wait_for_recorder:=<bag folder>`)", qos_note="latched")
REJECTIONS = GraphTopic(
    "/wolfhunt/rejections", "std_msgs/msg/String", LATCHED,
    "every node that rejects a message (at most twice a second)",
    "world (the summary's `rejected`)",
    type_note="JSON: `node` (its full name), `rejected` (per topic, the messages rejected "
              "so far), `last` (per topic, the last problem)",
    qos_note=f"latched; {_DEEP}")
CLOCK = GraphTopic(
    "/clock", "rosgraph_msgs/msg/Clock", SENSOR, "world", "(nodes with `use_sim_time`)")

#: Every topic of the graph, in the README's order.
GRAPH_TOPICS = (ROBOT_POSE, PREY_POSE, ROBOT_ODOM, PREY_ODOM, STEP, ROBOT_CMD_VEL,
                ROBOT_DECISION, ROLES, TARGET_CMD_VEL, STATUS, MARKERS, SCENARIO,
                RECORDER_READY, REJECTIONS, CLOCK)


def graph_topics(robots: tuple[str, ...] | list[str], prey_count: int) -> list[str]:
    """Every topic a hunt's graph publishes on, for the robots ``robots`` and the prey."""
    per_robot = [t.of(r) for r in robots
                 for t in (ROBOT_POSE, ROBOT_ODOM, ROBOT_CMD_VEL, ROBOT_DECISION)]
    per_prey = [t.of_prey(k) for k in range(prey_count) for t in (PREY_POSE, PREY_ODOM)]
    return [STEP.name, ROLES.name, STATUS.name, MARKERS.name, SCENARIO.name,
            *per_prey, CLOCK.name, *per_robot]


def brain_params(lockstep: bool) -> dict[str, str]:
    """The parameters of the hunters and the coordinator in a graph of our world.

    Lockstep computes from the stamped odometry the world publishes; real time from the
    plain poses (the defaults, as against any other world).
    """
    if not lockstep:
        return {"mode": "realtime"}
    return {"mode": "lockstep", "pose_type": "odometry",
            "robot_pose_topic": ROBOT_ODOM.name, "target_pose_topic": PREY_ODOM.name}


def hunter_remaps(lockstep: bool) -> list[str]:
    """A hunter's remapping of its own pose topic (``pose:=odom`` in lockstep)."""
    return [f"{ROBOT_POSE.leaf}:={ROBOT_ODOM.leaf}"] if lockstep else []


def brain_args(lockstep: bool) -> list[str]:
    """:func:`brain_params` on a command line (after ``--ros-args``): ``-p name:=value`` each."""
    return [a for name, value in brain_params(lockstep).items()
            for a in ("-p", f"{name}:={value}")]


def hunter_remap_args(lockstep: bool) -> list[str]:
    """:func:`hunter_remaps` on a command line (after ``--ros-args``): ``-r from:=to`` each."""
    return [a for remap in hunter_remaps(lockstep) for a in ("-r", remap)]
