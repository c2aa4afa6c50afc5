"""A hunt's trace rebuilt from its bag: the world's trace lines from the recorded messages.

Each decision step of the bag (its stamped poses, the step barrier, the hunters' decisions
and the coordinator's roles) makes the trace line the world wrote for it; a lockstep run's
bag rebuilds its trace bit for bit (the demo checks that nothing was lost).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader

from ..core.config import ConfigError, scenario_from_text
from ..core.coordinator import reported_packs
from ..core.drive import drive_of, yaw
from ..core.packs import Packs, Reported
from ..core.prey import prey_name
from ..core.scenario import Scenario
from ..core.trace import TraceLine, trace_line
from ..core.wsa import Behaviour, Decision, Role
from ..graph.topics import (
    PREY_ODOM,
    ROBOT_DECISION,
    ROBOT_ODOM,
    SCENARIO,
    STATUS,
    STEP,
)
from .bagfile import BagError, NoHuntError, bag_messages, opened_bag


def _xy(point: Any) -> tuple[float, float]:
    return (float(point.x), float(point.y))


def _stamp_ns(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _caught(path: str | Path, reader: AnyReader, prey_count: int) -> list[int | None]:
    """The iteration each prey was caught at (``None``: not), from the bag's last status."""
    statuses = [m.msg for m in bag_messages(reader, [STATUS.name])]
    if not statuses:
        raise BagError(f"{path} holds no hunt status on {STATUS.name}: the prey's captures "
                       "are unknown")
    caught = [None if c < 0 else int(c) for c in statuses[-1].prey_capture_iteration]
    if len(caught) != prey_count:
        raise BagError(f"{path}: the last status on {STATUS.name} has {len(caught)} prey, "
                       f"the scenario {prey_count}")
    return caught


def trace_from_bag(path: str | Path) -> list[TraceLine]:
    """The hunt's trace (as the world writes it) rebuilt from a run's bag.

    Each decision step of ``/wolfhunt/step``, with every robot's and every prey's odometry
    stamped with it, gives one trace line. Its decisions (``/<robot>/decision``, each with
    the robot's prey) are, in lockstep, those of the step's active robots for its
    iteration; in real time each robot's newest decision received before the step. A robot
    without one (inactive) holds its position in its last role and pack, as the world
    records it. The robots and prey are the scenario's, from ``/wolfhunt/scenario``; with
    several prey, the iteration each was caught at comes from the last ``/wolfhunt/status``.
    The poses are those the world published: with the scenario's ``sensing`` on, the noisy,
    late or kept poses the team was sent, not the truth the world's own trace holds.
    """
    with opened_bag(path) as reader:
        return trace_in(reader)


def bag_scenario(reader: AnyReader) -> Scenario:
    """The scenario an open bag's run was given (its first message on the scenario topic)."""
    path = Path(str(reader.paths[0]))
    scenarios = [m.msg.data for m in bag_messages(reader, [SCENARIO.name])]
    if not scenarios:
        raise NoHuntError(f"{path} holds no scenario on {SCENARIO.name}: it is no recording "
                          "of a wolfhunt world's hunt (a --no-world run's world is another's); "
                          "allowed: a bag recorded while the world ran (run_demo.sh's, "
                          "wolfhunt-record -a)")
    try:
        return scenario_from_text(scenarios[0], f"{path}: {SCENARIO.name}")
    except ConfigError as exc:
        raise BagError(str(exc)) from None


def trace_in(reader: AnyReader, scenario: Scenario | None = None) -> list[TraceLine]:
    """:func:`trace_from_bag` of an open bag (``scenario``: its :func:`bag_scenario`, if read)."""
    path = Path(str(reader.paths[0]))
    if scenario is None:
        scenario = bag_scenario(reader)
    names, prey_count = scenario.robot_names, len(scenario.target.starts)
    diff_drive = drive_of(scenario).has_heading
    caught = _caught(path, reader, prey_count) if prey_count > 1 else [None]
    steps: dict[int, tuple[Any, int]] = {}  # stamp (ns) of a decision step -> (it, received)
    for m in bag_messages(reader, [STEP.name]):
        if m.msg.decision:
            steps.setdefault(_stamp_ns(m.msg), (m.msg, m.timestamp_ns))
    if not steps:
        raise BagError(f"{path} holds no decision step on {STEP.name}")
    # Only the decision steps' poses: the memory stays a line's worth per iteration.
    topics = {ROBOT_ODOM.of(n): n for n in names} | {
        PREY_ODOM.of_prey(k): prey_name(k) for k in range(prey_count)}
    poses: dict[tuple[str, int], tuple[float, float]] = {}
    orientations: dict[tuple[str, int], tuple[float, float]] = {}  # yaw (z, w)
    for m in bag_messages(reader, list(topics)):
        if (stamp := _stamp_ns(m.msg)) in steps:
            key = (topics[m.topic], stamp)
            poses.setdefault(key, _xy(m.msg.pose.pose.position))
            q = m.msg.pose.pose.orientation
            orientations.setdefault(key, (float(q.z), float(q.w)))
    decided: dict[tuple[str, int], Reported] = {}  # (robot, iteration) -> its first
    newest: dict[int, dict[str, Reported]] = {}  # real time: stamp -> newest before it
    received = sorted((at, stamp) for stamp, (_, at) in steps.items())
    current: dict[str, Reported] = {}
    for m in bag_messages(reader, [ROBOT_DECISION.of(n) for n in names]):
        while received and received[0][0] < m.timestamp_ns:
            newest[received.pop(0)[1]] = dict(current)
        reported = (int(m.msg.prey), Decision(Role(m.msg.role), Behaviour(m.msg.behaviour),
                                              _xy(m.msg.virtual_target)))
        decided.setdefault((m.msg.robot, m.msg.iteration), reported)
        current[m.msg.robot] = reported
    for _, stamp in received:
        newest[stamp] = dict(current)
    trace: list[TraceLine] = []
    decisions: dict[str, Decision] = {}
    packs: Packs | None = None
    for stamp in sorted(steps):
        step = steps[stamp][0]
        try:
            positions = np.array([poses[(n, stamp)] for n in names], dtype=np.float64)
            targets = [poses[(prey_name(k), stamp)] for k in range(prey_count)]
        except KeyError as exc:
            raise BagError(f"{path} lacks the pose of {exc.args[0][0]} at step "
                           f"{step.step}") from None
        if step.lockstep:
            reported_now = {n: r for n in step.active
                            if (r := decided.get((n, step.iteration))) is not None}
        else:
            reported_now = newest[stamp]
        decisions, packs = reported_packs(names, positions, reported_now, decisions, packs,
                                          prey_count)
        headings = yaw(np.array([orientations[(n, stamp)] for n in names],
                                dtype=np.float64)) if diff_drive else None
        trace.append(trace_line(step.iteration, targets,
                                [c if c is not None and c <= step.iteration else None
                                 for c in caught], names, positions, packs, decisions,
                                headings))
    return trace
