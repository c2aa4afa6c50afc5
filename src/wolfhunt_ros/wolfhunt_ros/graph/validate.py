"""The checks of every message a node takes in: why it must be rejected, or ``None``.

Each ``*_problem`` function takes a received message (or a pose already converted by
:mod:`~wolfhunt_ros.graph.convert`) and the scenario, and returns one line that says which
field is wrong and what is allowed, or ``None`` when the node may act on the message. A node
counts and warns of what it rejects (:class:`~wolfhunt_ros.graph.support.InputGuard`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from geometry_msgs.msg import Twist

from wolfhunt_msgs.msg import HunterDecision, HuntStatus, RoleArray, Step

from ..core.scenario import Scenario
from ..core.strategy import STRATEGIES
from ..core.types import Point
from ..core.wsa import Behaviour, Role
from .convert import IDENTITY, RING_FIELDS, SLOT_FIELDS, MsgField


def _point_problem(name: str, x: float, y: float) -> str | None:
    if not (math.isfinite(x) and math.isfinite(y)):
        return f"{name} ({x}, {y}) is not finite"
    return None


def _fields_problem(msg: Any, fields: Sequence[MsgField], owner: str = "") -> str | None:
    """The first field of ``msg`` whose value its kind refuses (``owner``: " of robot_1")."""
    for f in fields:
        v = getattr(msg, f.msg)
        name = f"{f.msg}{owner}"
        if f.kind == "point":
            problem = _point_problem(name, v.x, v.y)
            if problem:
                return problem
        elif f.kind != "index" and not math.isfinite(v):
            return f"{name} {v} is not finite"
        elif f.kind == "length" and v < 0.0:
            return f"{name} {v} is negative"
    return None


def _enum_problem(name: str, value: int, kind: type[Role] | type[Behaviour]) -> str | None:
    if value in {int(m) for m in kind}:
        return None
    allowed = ", ".join(f"{int(m)} ({m.name.lower()})" for m in kind)
    return f"{name} {value} is none of {allowed}"


def twist_problem(name: str, msg: Twist) -> str | None:
    """A velocity command must be finite (the fields a planar robot reads)."""
    return _point_problem(name, msg.linear.x, msg.linear.y) or (
        None if math.isfinite(msg.angular.z) else f"{name} angular.z {msg.angular.z} is "
        "not finite")


def _prey_problem(name: str, prey: int, scenario: Scenario) -> str | None:
    count = len(scenario.target.starts)
    if prey < count:
        return None
    return f"{name} {prey} is not a prey of this scenario (it has {count}: 0 to {count - 1})"


def decision_problem(msg: HunterDecision, scenario: Scenario) -> str | None:
    """A hunter's decision: a robot and prey of the scenario, finite, known role, behaviour."""
    if msg.robot not in scenario.robot_names:
        return f"robot {msg.robot!r} is not a robot of this scenario"
    return (_prey_problem("prey", msg.prey, scenario)
            or _point_problem("virtual_target", msg.virtual_target.x, msg.virtual_target.y)
            or _enum_problem("role", msg.role, Role)
            or _enum_problem("behaviour", msg.behaviour, Behaviour))


def pose_problem(name: str, point: Point, scenario: Scenario,
                 orientation: Sequence[float] = IDENTITY) -> str | None:
    """A robot's or the prey's position: finite, inside the workspace; its yaw finite.

    Nothing of a hunt is ever outside the workspace, so a position outside it (by more
    than a rounding error) is an error, not a position.
    """
    problem = _point_problem(name, *point) or _point_problem(
        f"orientation (z, w) of {name}", *orientation)
    if problem:
        return problem
    ws = scenario.workspace
    slack = 1e-9 * max(ws.x_max - ws.x_min, ws.y_max - ws.y_min)
    x, y = point
    if not (ws.x_min - slack <= x <= ws.x_max + slack
            and ws.y_min - slack <= y <= ws.y_max + slack):
        return (f"{name} ({x}, {y}) is outside the workspace "
                f"[{ws.x_min}, {ws.x_max}] x [{ws.y_min}, {ws.y_max}]")
    return None


def step_problem(msg: Step, scenario: Scenario) -> str | None:
    """A lockstep barrier: its active robots are robots of this scenario, each named once.

    Its iteration and decision flag are its step's (``step // steps_per_iteration``, the
    first step of each iteration a decision). It says of every prey of the scenario whether
    it is hunted. A real-time step (``lockstep`` false) is refused: only lockstep nodes read
    the steps, and every node of a graph must run in the world's mode.
    """
    if not msg.lockstep:
        return ("a real-time step (lockstep is false): the world runs in real time, this "
                "node in lockstep; every node of a graph must use the same mode")
    per_iteration = scenario.steps_per_iteration
    if msg.iteration != msg.step // per_iteration:
        return (f"iteration {msg.iteration} is not step {msg.step}'s ({msg.step} // "
                f"{per_iteration} steps per iteration = {msg.step // per_iteration})")
    if msg.decision != (msg.step % per_iteration == 0):
        return (f"decision is {str(msg.decision).lower()} at step {msg.step}: only the first "
                f"step of an iteration (a multiple of {per_iteration}) is a decision")
    unknown = [name for name in msg.active if name not in scenario.robot_names]
    if unknown:
        return f"active robots {unknown} are not robots of this scenario"
    if len(set(msg.active)) != len(msg.active):
        return f"active robots {list(msg.active)} name a robot twice"
    return _count_problem("hunted", len(msg.hunted), scenario)


def _count_problem(name: str, count: int, scenario: Scenario) -> str | None:
    """A per-prey array of ``count`` entries: one per prey of the scenario."""
    prey = len(scenario.target.starts)
    if count != prey:
        return f"{name} has {count} entries for the {prey} prey of this scenario"
    return None


def status_problem(msg: HuntStatus, scenario: Scenario) -> str | None:
    """A hunt status: a known state, one finite entry per prey in each per-prey array."""
    if msg.state > HuntStatus.ABORTED:
        return f"state {msg.state} is none of 0 (running), 1 (captured), 2 (iteration " \
            "limit), 3 (aborted)"
    problem = (_count_problem("prey_capture_iteration", len(msg.prey_capture_iteration),
                              scenario)
               or _count_problem("prey_positions", len(msg.prey_positions), scenario))
    if problem:
        return problem
    return next((p for k, point in enumerate(msg.prey_positions)
                 if (p := _point_problem(f"prey_positions[{k}]", point.x, point.y))), None)


def roles_problem(msg: RoleArray, scenario: Scenario) -> str | None:
    """One pack's role assignment: known robots and roles, its leader among them as the leader.

    Its prey is one of the scenario's, and the packs of the iteration are at least one and
    at most one per prey. Its ring, too (:func:`ring_problem`).
    """
    problem = _prey_problem("prey", msg.prey, scenario)
    if problem:
        return problem
    if not 1 <= msg.packs <= len(scenario.target.starts):
        return (f"packs {msg.packs} is not a pack count of this scenario (1 to "
                f"{len(scenario.target.starts)}, one per prey hunted)")
    roles = {}
    for a in msg.assignments:
        if a.robot not in scenario.robot_names:
            return f"assignment of {a.robot!r}, not a robot of this scenario"
        if a.robot in roles:
            return f"{a.robot} is assigned twice"
        problem = _enum_problem(f"role of {a.robot}", a.role, Role)
        if problem:
            return problem
        roles[a.robot] = Role(a.role)
    if roles.get(msg.leader) is not Role.LEADER:
        return f"leader {msg.leader!r} is not assigned the leader role"
    return ring_problem(msg, scenario)


def ring_problem(msg: RoleArray, scenario: Scenario) -> str | None:
    """The ring of a role assignment: there under ``encircle`` only, finite, a slot each.

    No slot without a ring; with a ring, every assigned robot has a slot, each slot index
    is taken once, and the ring's and slots' values are finite (the radius not negative).
    The strategy is the scenario's: a ring where the scenario plans none (or none where it
    plans one) comes from a coordinator with another configuration.
    """
    slotted = next((a.robot for a in msg.assignments if a.has_slot), None)
    if slotted is not None and not msg.has_ring:
        return f"slot of {slotted} without a ring (has_ring is false)"
    planned = STRATEGIES[scenario.strategy].targeting == "slots"
    if msg.has_ring != planned:
        return (f"has_ring is {str(msg.has_ring).lower()} under strategy "
                f"{scenario.strategy!r}, which plans {'a' if planned else 'no'} ring")
    if not msg.has_ring:
        return None
    problem = _fields_problem(msg, RING_FIELDS)
    if problem:
        return problem
    owners: dict[int, str] = {}
    for a in msg.assignments:
        if not a.has_slot:
            return f"{a.robot} has no slot on the ring"
        problem = _fields_problem(a, SLOT_FIELDS, f" of {a.robot}")
        if problem:
            return problem
        if a.slot in owners:
            return f"slot {a.slot} of {a.robot} is also {owners[a.slot]}'s"
        owners[a.slot] = a.robot
    return None
