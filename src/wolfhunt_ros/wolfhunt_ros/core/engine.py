"""The headless hunt: world, coordinator and hunters composed in one loop.

One iteration (one decision period) runs, in this order:

1. the roles are assigned from the current state (leader election by fitness);
2. every robot decides its virtual target under its role;
3. the state and the decisions are written to the trace; if the prey is captured in this
   state, or the iteration limit is reached, the run ends here;
4. ``steps_per_iteration`` control steps: every robot's APF velocity toward its virtual
   target, integrated by the world;
5. the prey takes its random-walk step.

The node graph runs the same steps in separate processes and reproduces this loop's trace
exactly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .apf import Array, apf_velocity
from .config import Scenario
from .hunter import HunterBrain
from .world import CaptureResult, World
from .wsa import Decision, Point, Role, RoleState, assign_roles

TraceLine = dict[str, Any]


def _xy(point: Sequence[float]) -> list[float]:
    return [float(point[0]), float(point[1])]


def trace_line(iteration: int, target: Point, names: Sequence[str], positions: Array,
               roles: RoleState, decisions: Mapping[str, Decision]) -> TraceLine:
    """One trace record: the state at the start of ``iteration`` and its decisions."""
    robots = {}
    for i, name in enumerate(names):
        decision = decisions[name]
        robots[name] = {
            "position": _xy(positions[i]),
            "role": decision.role.label,
            "behaviour": decision.behaviour.name.lower(),
            "virtual_target": _xy(decision.virtual_target),
        }
    return {"iteration": iteration, "target": _xy(target), "leader": roles.leader,
            "robots": robots}


def reported_decisions(names: Sequence[str], positions: Array,
                       reported: Mapping[str, Decision],
                       previous: Mapping[str, Decision]) -> tuple[dict[str, Decision], RoleState]:
    """The decisions and roles of one iteration as the robots reported them.

    A robot that reported nothing (an inactive hunter) holds its position in its
    ``previous`` role; the leader is the first robot that reports itself as one.
    """
    decisions = {}
    for i, name in enumerate(names):
        decision = reported.get(name)
        if decision is None:
            decision = Decision.hold(previous.get(name),
                                     (float(positions[i, 0]), float(positions[i, 1])))
        decisions[name] = decision
    leader = next((n for n, d in decisions.items() if d.role is Role.LEADER), "")
    return decisions, RoleState(leader, {n: d.role for n, d in decisions.items()})


@dataclass
class RunResult:
    """A finished run: its summary and its trace."""

    summary: dict[str, Any]
    trace: list[TraceLine]


def summarize(world: World, seed: int, capture: CaptureResult,
              complete: bool = True) -> dict[str, Any]:
    """The run's summary, in the format of ``wolfhunt-sim --summary``.

    ``complete`` is false for a run that was stopped before capture or its iteration
    limit; its other fields then describe the run up to where it stopped.
    """
    metrics = world.metrics

    def finite(value: float) -> float | None:
        return value if math.isfinite(value) else None

    return {
        "captured": capture.captured,
        "capture_iteration": world.iteration if capture.captured else None,
        "capture_position": _xy(world.target) if capture.captured else None,
        "iterations": world.iteration,
        "encircling": list(capture.encircling) if capture.captured else [],
        "min_obstacle_clearance": finite(metrics.min_obstacle_clearance),
        "min_robot_separation": finite(metrics.min_robot_separation),
        "collisions": metrics.collisions,
        "path_length": dict(zip(metrics.names, metrics.path_length, strict=True)),
        "seed": seed,
        "complete": complete,
    }


class Coordinator:
    """Role assignment that remembers the previous iteration's roles."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.roles: RoleState | None = None

    def assign(self, names: Sequence[str], positions: Array, target: Point) -> RoleState:
        """Elect the leader and balance the antagonists for the current state."""
        points = [(float(p[0]), float(p[1])) for p in positions]
        self.roles = assign_roles(names, points, target, self.roles,
                                  self.scenario.wsa.antagonism)
        return self.roles


def run(scenario: Scenario, seed: int | None = None) -> RunResult:
    """Run a hunt to capture or to ``scenario.max_iterations``."""
    seed = scenario.seed if seed is None else seed
    world = World(scenario, seed)
    coordinator = Coordinator(scenario)
    hunters = [HunterBrain(scenario, name, seed) for name in world.names]
    obstacles = world.obstacles
    self_indices = np.arange(len(hunters), dtype=np.int64)
    trace: list[TraceLine] = []
    while True:
        roles = coordinator.assign(world.names, world.positions, world.target)
        decisions = {h.name: h.decide(world.iteration, world.positions, world.target, roles)
                     for h in hunters}
        trace.append(trace_line(world.iteration, world.target, world.names, world.positions,
                                roles, decisions))
        capture = world.capture()
        if capture.captured or world.iteration >= scenario.max_iterations:
            return RunResult(summarize(world, seed, capture), trace)
        targets = np.array([decisions[name].virtual_target for name in world.names])
        for _ in range(scenario.steps_per_iteration):
            velocities = apf_velocity(world.positions, targets, self_indices, world.positions,
                                      obstacles, scenario.apf, scenario.robot.radius,
                                      scenario.robot.max_speed, scenario.control_period)
            world.apply_velocities(velocities)
        world.end_iteration()
