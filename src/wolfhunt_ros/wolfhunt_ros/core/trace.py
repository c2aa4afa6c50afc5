"""The trace: one record per iteration, the state at its start and the robots' decisions.

A line has the ``iteration``, the prey's position (``target``), the first pack's ``leader``
and, per robot, its ``position``, ``role``, ``behaviour`` and ``virtual_target`` (and its
``heading`` under diff_drive). With several prey, each trace line also has ``targets``
(every prey's position), ``caught`` (per prey, the iteration it was caught at, or
``null``), ``leaders`` (per prey, its pack's leader, ``null`` once caught) and, per robot,
``prey`` (the index of its prey); ``target`` and ``leader`` are those of the first pack.
With one prey it is as it always was.

The headless loop (:mod:`~wolfhunt_ros.core.engine`), the world node and a bag's replay
write their lines with :func:`trace_line`. A line is a :data:`TraceLine`, the JSON object
the file holds; readers take it as a typed :class:`TraceRecord` (:func:`read_trace`), which
always has every prey's position and capture, whatever the number of prey, so that no
reader looks up a line's keys or tells one prey from several. No equation of the paper
lives here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .packs import Packs
from .scenario import Scenario
from .types import Array, Point
from .world import check_capture
from .wsa import Decision

TraceLine = dict[str, Any]
"""A trace line as the file holds it (JSON): the fields of the module's documentation."""


def xy(point: Sequence[float]) -> list[float]:
    """A point as the trace and the summary write it, ``[x, y]``."""
    return [float(point[0]), float(point[1])]


def trace_line(iteration: int, targets: Sequence[Point], caught: Sequence[int | None],
               names: Sequence[str], positions: Array, packs: Packs,
               decisions: Mapping[str, Decision],
               headings: Sequence[float] | None = None) -> TraceLine:
    """One trace record: the state at the start of ``iteration`` and its decisions.

    With several prey it also holds the fields of the module's documentation: every prey's
    position (``targets``), the iteration each was ``caught`` at (``None`` while hunted),
    each pack's leader and each robot's prey. ``headings`` (diff_drive: each robot's, as
    its pose gives it back, :attr:`World.pose_headings`) adds a ``heading`` to every robot.
    """
    robots: dict[str, dict[str, Any]] = {}
    for i, (name, position) in enumerate(zip(names, positions.tolist(), strict=True)):
        decision = decisions[name]
        robots[name] = {
            "position": xy(position),
            "role": decision.role.label,
            "behaviour": decision.behaviour.name.lower(),
            "virtual_target": xy(decision.virtual_target),
        }
        if headings is not None:
            robots[name]["heading"] = float(headings[i])
    line: TraceLine = {"iteration": iteration, "target": xy(targets[0]),
                       "leader": packs.first.leader, "robots": robots}
    if len(targets) > 1:
        line.update(targets=[xy(t) for t in targets], caught=list(caught),
                    leaders=[r.leader if r is not None else None for r in packs.roles])
        for name, robot in robots.items():
            robot["prey"] = packs.prey_of[name]
    return line


@dataclass(frozen=True)
class RobotRecord:
    """One robot in a trace line: where it was, its role, and the decision it took."""

    position: Point
    role: str
    behaviour: str
    virtual_target: Point
    prey: int = 0
    """The index of its pack's prey (0 with one prey)."""
    heading: float | None = None
    """Its heading (radians) under diff_drive; ``None`` for a holonomic robot."""


@dataclass(frozen=True)
class TraceRecord:
    """A trace line, typed: the state at the start of an iteration and its decisions."""

    iteration: int
    targets: tuple[Point, ...]
    """Every prey's position, in prey order (one with one prey)."""
    caught: tuple[int | None, ...]
    """Per prey, the iteration it was caught at by this line (``None``: still hunted)."""
    leader: str
    """The first pack's leader."""
    robots: Mapping[str, RobotRecord]
    """Every robot, in the scenario's order."""

    @property
    def target(self) -> Point:
        """The first prey's position (the only one with one prey)."""
        return self.targets[0]

    @property
    def names(self) -> tuple[str, ...]:
        """The robots' names, in order."""
        return tuple(self.robots)

    def positions(self) -> Array:
        """The robots' positions, one row each."""
        return np.array([r.position for r in self.robots.values()], dtype=np.float64)

    @classmethod
    def from_line(cls, line: TraceLine, caught: Sequence[int | None] | None = None
                  ) -> TraceRecord:
        """The record of one line; a one-prey line's ``caught`` is ``caught`` (default hunted).

        :raises ValueError: the line lacks a field (which one is said).
        """
        try:
            several = "targets" in line
            robots = {name: RobotRecord(
                position=_point(r["position"]), role=str(r["role"]),
                behaviour=str(r["behaviour"]), virtual_target=_point(r["virtual_target"]),
                prey=int(r["prey"]) if several else 0,
                heading=float(r["heading"]) if "heading" in r else None)
                for name, r in line["robots"].items()}
            targets = tuple(_point(t) for t in line["targets"]) if several \
                else (_point(line["target"]),)
            kept = tuple(line["caught"]) if several else tuple(caught or (None,))
            return cls(int(line["iteration"]), targets, kept, str(line["leader"]), robots)
        except KeyError as exc:
            raise ValueError(f"a trace line has no {exc.args[0]!r}") from None


def _point(value: Sequence[float]) -> Point:
    return (float(value[0]), float(value[1]))


def read_trace(lines: Sequence[TraceLine], scenario: Scenario) -> list[TraceRecord]:
    """Every line of a trace as a :class:`TraceRecord`.

    With several prey each line says which were caught; a one-prey trace does not (its
    format is the paper's), so its capture is judged on its last line with the scenario's
    rule: the hunt ends at the decision state where the prey is encircled.
    """
    records = [TraceRecord.from_line(line) for line in lines]
    if records and len(records[0].targets) == 1:
        last = records[-1]
        capture = check_capture(last.target, last.names, last.positions(),
                                scenario.capture.radius, scenario.capture.min_hunters)
        if capture.captured:
            records[-1] = TraceRecord(last.iteration, last.targets, (last.iteration,),
                                      last.leader, last.robots)
    return records
