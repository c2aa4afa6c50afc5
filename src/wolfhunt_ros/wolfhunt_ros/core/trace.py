"""The trace: one record per iteration, the state at its start and the robots' decisions.

A line has the ``iteration``, the prey's position (``target``), the first pack's ``leader``
and, per robot, its ``position``, ``role``, ``behaviour`` and ``virtual_target`` (and its
``heading`` under diff_drive). With several prey, each trace line also has ``targets``
(every prey's position), ``caught`` (per prey, the iteration it was caught at, or
``null``), ``leaders`` (per prey, its pack's leader, ``null`` once caught) and, per robot,
``prey`` (the index of its prey); ``target`` and ``leader`` are those of the first pack.
With one prey it is as it always was.

The headless loop (:mod:`~wolfhunt_ros.core.engine`), the world node and a bag's replay
write their lines with :func:`trace_line`. No equation of the paper lives here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .packs import Packs
from .types import Array, Point
from .wsa import Decision

TraceLine = dict[str, Any]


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
