"""The graph's topic names (no rclpy: the bag tools read them too)."""

from __future__ import annotations

STATE_TOPIC = "/wolfhunt/state"
ROLES_TOPIC = "/wolfhunt/roles"
STATUS_TOPIC = "/wolfhunt/status"
MARKERS_TOPIC = "/wolfhunt/markers"
SCENARIO_TOPIC = "/wolfhunt/scenario"
RECORDER_READY_TOPIC = "/wolfhunt/recorder/ready"
TARGET_POSE_TOPIC = "/target/pose"
TARGET_CMD_TOPIC = "/target/cmd_vel"
CLOCK_TOPIC = "/clock"


def robot_topic(robot: str, leaf: str) -> str:
    """``/<robot>/<leaf>``, e.g. ``/robot_1/pose``."""
    return f"/{robot}/{leaf}"


def graph_topics(robots: tuple[str, ...] | list[str]) -> list[str]:
    """Every topic a hunt's graph publishes on, for the robots ``robots``."""
    per_robot = [robot_topic(r, leaf) for r in robots for leaf in ("pose", "command", "cmd_vel")]
    return [STATE_TOPIC, ROLES_TOPIC, STATUS_TOPIC, MARKERS_TOPIC, SCENARIO_TOPIC,
            TARGET_POSE_TOPIC, CLOCK_TOPIC, *per_robot]
