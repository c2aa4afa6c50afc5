"""The world: robot physics, the prey (one or several), capture detection and metrics.

What the world node runs (the order of a step is :class:`~wolfhunt_ros.core.engine.Hunt`'s):
the robots' kinematics (their :mod:`~wolfhunt_ros.core.drive`'s), the prey (the models of
:mod:`~wolfhunt_ros.core.prey`: the paper's random walk of section 4; beyond the paper the
evasive prey, whose flight is the repulsion of eqs. 15/19, and the ``maxmin`` and
``voronoi`` prey), the capture rule and its walls-as-enclosure variant, and the safety and
effort metrics (the best cost of Fig. 13).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .apf import PYTHON_PAIRS
from .drive import drive_of, yaw, yaw_quaternions
from .geometry import in_obstacle, obstacle_array, widest_gap, wrap
from .physics import engine_of
from .prey import (
    PREY_MODELS,
    prey_name,
)
from .scenario import Scenario, Workspace
from .types import Array, Point


@dataclass(frozen=True)
class CaptureResult:
    """Whether the prey is encircled, and by whom."""

    captured: bool
    encircling: tuple[str, ...]
    largest_gap: float


def check_capture(target: Point, names: Sequence[str], positions: Array, radius: float,
                  min_hunters: int) -> CaptureResult:
    """Capture: ``min_hunters`` robots near the prey, the prey inside their hull.

    At least ``min_hunters`` robots within ``radius`` of the prey, and the prey strictly
    inside their convex hull. The prey is strictly inside the hull of points around it
    exactly when the largest angular gap between them, seen from the prey, is below π.
    A robot exactly on the prey puts it on the hull, which counts as inside.
    """
    rows = positions.tolist()
    tx, ty = target
    distance = [math.sqrt((x - tx) * (x - tx) + (y - ty) * (y - ty)) for x, y in rows]
    near = [i for i in range(len(names)) if distance[i] <= radius]
    encircling = tuple(names[i] for i in near)
    if len(near) < min_hunters:
        return CaptureResult(False, encircling, 2.0 * math.pi)
    if any(distance[i] < 1e-12 for i in near):
        return CaptureResult(True, encircling, 0.0)
    largest = widest_gap(target, [rows[i] for i in near])[0]
    return CaptureResult(largest < math.pi, encircling, largest)


def check_wall_capture(target: Point, positions: Array, radius: float, min_hunters: int,
                       workspace: Workspace) -> bool:
    """A variant of the capture rule, beyond the paper: the walls close the enclosure.

    At least ``min_hunters`` robots within ``radius`` of the prey, as in
    :func:`check_capture`, and the prey strictly inside the convex hull of those robots
    together with the part of the plane beyond the walls. Equivalently every direction
    from the prey is closed: a robot at bearing ``β`` closes the open half-circle of
    directions ``(β - π/2, β + π/2)`` (the directions in which it lies ahead of the prey:
    these half-circles cover every direction exactly when the prey is strictly inside the
    robots' hull, the paper's rule), and a wall at distance ``w < radius`` closes the open
    arc of directions in which the prey would meet it within ``radius``, ``arccos(w/radius)``
    on each side of the bearing toward it. Away from the walls it is :func:`check_capture`.
    A prey on a wall (``w = 0``) needs robots on both sides of it along the wall.
    """
    dx = positions[:, 0] - target[0]
    dy = positions[:, 1] - target[1]
    distance = np.sqrt(dx * dx + dy * dy)
    near = [i for i in range(positions.shape[0]) if distance[i] <= radius]
    if len(near) < min_hunters:
        return False
    if any(distance[i] < 1e-12 for i in near):
        return True
    arcs = [(math.atan2(float(dy[i]), float(dx[i])), 0.5 * math.pi) for i in near]
    ws = workspace
    for w, bearing in ((target[0] - ws.x_min, math.pi), (ws.x_max - target[0], 0.0),
                       (target[1] - ws.y_min, -0.5 * math.pi),
                       (ws.y_max - target[1], 0.5 * math.pi)):
        if w < radius:
            arcs.append((bearing, math.acos(max(w, 0.0) / radius)))
    # Open arcs cover the circle exactly when every arc's two ends lie inside other arcs.
    return all(any(abs(wrap(c + side * h - other)) < width
                   for k, (other, width) in enumerate(arcs) if k != j)
               for j, (c, h) in enumerate(arcs) for side in (-1.0, 1.0))


class Metrics:
    """Safety and effort over a run: clearances, contacts, path lengths."""

    def __init__(self, names: Sequence[str], obstacles: Array, robot_radius: float) -> None:
        self.names = tuple(names)
        self._obstacles = obstacles
        self._obstacle_rows: list[list[float]] = obstacles.tolist()
        self._radius = robot_radius
        self.min_obstacle_clearance = math.inf
        self.min_robot_separation = math.inf
        self.collisions = 0
        self.path_length = [0.0] * len(self.names)
        self._in_contact: set[tuple[str, int, int]] = set()

    def observe(self, positions: Array, previous: Array | None = None) -> None:
        """Account for one state (and the step that led to it from ``previous``)."""
        now = positions.tolist()
        if previous is not None:
            self.path_length = [length + math.sqrt((x - px) * (x - px) + (y - py) * (y - py))
                                for length, (x, y), (px, py)
                                in zip(self.path_length, now, previous.tolist(), strict=True)]
        n, m = len(now), len(self._obstacle_rows)
        # Few pairs in plain Python floats, many as arrays: the same gaps, bit for bit.
        if n * m + n * (n - 1) // 2 > PYTHON_PAIRS:
            obstacle_gap, robot_gap, contacts = self._array_gaps(positions)
        else:
            obstacle_gap, robot_gap = self._gaps(now)
            # The pairs in contact, when there are any (seldom), from the arrays.
            contacts = (self._array_gaps(positions)[2] if min(obstacle_gap, robot_gap) < 0.0
                        else set())
        if obstacle_gap < self.min_obstacle_clearance:
            self.min_obstacle_clearance = obstacle_gap
        if robot_gap < self.min_robot_separation:
            self.min_robot_separation = robot_gap
        self.collisions += len(contacts - self._in_contact)
        self._in_contact = contacts

    def _gaps(self, now: list[list[float]]) -> tuple[float, float]:
        """The smallest obstacle clearance and robot gap of a state.

        Per obstacle (and for the robots) the smallest squared centre distance is found
        first and its square root taken once: a correctly rounded square root and the
        subtractions are monotonic, so this is the smallest gap, bit for bit.
        """
        radius = self._radius
        sqrt = math.sqrt
        obstacle_gap = robot_gap = math.inf
        for ox, oy, obstacle_radius in self._obstacle_rows:
            nearest = math.inf
            for x, y in now:
                dx = x - ox
                dy = y - oy
                squared = dx * dx + dy * dy
                if squared < nearest:
                    nearest = squared
            gap = sqrt(nearest) - obstacle_radius - radius
            if gap < obstacle_gap:
                obstacle_gap = gap
        nearest = math.inf
        for i, (x, y) in enumerate(now):
            for qx, qy in now[i + 1:]:
                dx = x - qx
                dy = y - qy
                squared = dx * dx + dy * dy
                if squared < nearest:
                    nearest = squared
        if nearest < math.inf:
            robot_gap = sqrt(nearest) - 2.0 * radius
        return obstacle_gap, robot_gap

    def _array_gaps(self, positions: Array) -> tuple[float, float, set[tuple[str, int, int]]]:
        """:meth:`_gaps` as ``(robots, obstacles)``, ``(robots, robots)`` arrays; the contacts."""
        contacts: set[tuple[str, int, int]] = set()
        obstacle_gap = robot_gap = math.inf
        if self._obstacles.shape[0]:
            dx = positions[:, None, 0] - self._obstacles[None, :, 0]
            dy = positions[:, None, 1] - self._obstacles[None, :, 1]
            gap = np.sqrt(dx * dx + dy * dy) - self._obstacles[None, :, 2] - self._radius
            obstacle_gap = float(gap.min())
            contacts.update(("obstacle", int(i), int(j)) for i, j in np.argwhere(gap < 0.0))
        if positions.shape[0] > 1:
            first, second = np.triu_indices(positions.shape[0], k=1)  # each pair once
            dx = positions[first, 0] - positions[second, 0]
            dy = positions[first, 1] - positions[second, 1]
            pair_gap = np.sqrt(dx * dx + dy * dy) - 2.0 * self._radius
            robot_gap = float(pair_gap.min())
            contacts.update(("robot", int(first[k]), int(second[k]))
                            for k in np.flatnonzero(pair_gap < 0.0))
        return obstacle_gap, robot_gap, contacts


class World:
    """The physical state of a hunt: robot poses, the prey, time and metrics.

    ``headings`` holds each robot's heading (radians, in ``(-π, π]``) under
    ``robot.drive: diff_drive``, and is ``None`` for holonomic robots, which have none.
    ``targets`` holds every prey's position (``target`` is the first, the paper's only
    one); ``caught[k]`` is the iteration prey ``k`` was captured at, ``None`` while it is
    hunted. A caught prey no longer moves.
    """

    def __init__(self, scenario: Scenario, seed: int) -> None:
        self.scenario = scenario
        self.names = scenario.robot_names
        self.obstacles = obstacle_array(scenario.obstacles)
        self.positions: Array = np.array([r.start for r in scenario.robots], dtype=np.float64)
        self.drive = drive_of(scenario)
        self.headings: Array | None = self.drive.start_headings(scenario)
        self.engine = engine_of(scenario, self.headings)
        self.targets: list[Point] = list(scenario.target.starts)
        self.caught: list[int | None] = [None] * len(self.targets)
        self.encircling: list[tuple[str, ...]] = [()] * len(self.targets)
        self.iteration = 0
        self.step = 0
        model = PREY_MODELS[scenario.prey.motion]
        self.prey = [model(scenario, seed, prey_name(k)) for k in range(len(self.targets))]
        self._control_rate_prey = any(prey.control_rate for prey in self.prey)
        self.metrics = Metrics(self.names, self.obstacles, scenario.robot.radius)
        self.metrics.observe(self.positions)
        self.saturated = [0] * len(self.names)  # commands beyond a limit, per robot
        self.commands: Array = np.zeros((len(self.names), 2))  # the last step's, as applied
        self.last_saturated: tuple[str, ...] = ()  # the robots of the last step's

    @property
    def target(self) -> Point:
        """The first prey's position."""
        return self.targets[0]

    @target.setter
    def target(self, position: Point) -> None:
        self.targets[0] = position

    @property
    def orientations(self) -> Array | None:
        """Each robot's pose orientation, the yaw quaternion's ``(z, w)`` (diff_drive only).

        What the graph carries and the controller reads (:mod:`~wolfhunt_ros.core.drive`).
        """
        return yaw_quaternions(self.headings) if self.headings is not None else None

    @property
    def pose_headings(self) -> list[float] | None:
        """Each robot's heading as its pose orientation gives it back (the trace's)."""
        orientations = self.orientations
        return yaw(orientations) if orientations is not None else None

    def apply_velocities(self, velocities: Array) -> None:
        """One control step: integrate the robots' commands (rows in robot order).

        A row is what the robot's ``Twist`` carries (:meth:`~.drive.Drive.twist_fields`):
        holonomic ``(linear.x, linear.y)``, the velocity in the map frame; diff_drive
        ``(linear.x, angular.z)``, the forward speed and the turn rate. The robots' drive
        takes each within the robot's limits (speed, turn rate, and the change from the
        command it applied at the step before, eq. D5), whoever sent it
        (:meth:`~.drive.Drive.limit`; each one beyond them is counted in :attr:`saturated`),
        and the world's engine moves the robots by them (:mod:`~wolfhunt_ros.core.physics`:
        the drive's kinematics, or MuJoCo's rigid bodies).
        """
        previous = self.positions
        scenario = self.scenario
        velocities, saturated = self.drive.limit(velocities, scenario.robot,
                                                 self.commands, scenario.control_period)
        self.commands = velocities
        self.last_saturated = tuple(n for n, s in zip(self.names, saturated, strict=True) if s)
        for i, was in enumerate(saturated):
            self.saturated[i] += was
        self.positions, self.headings = self.engine.step(previous, self.headings, velocities,
                                                         self.targets)
        self.metrics.observe(self.positions, previous)
        self.step += 1

    def control_step(self, velocities: Array, move_prey: bool = True) -> None:
        """One control step: the prey that move at the control rate, then the robots.

        Each such prey still hunted takes its step from the state before the robots move
        (the state the hunters decided on: both move at once); then the robots' velocities
        are integrated (:meth:`apply_velocities`). ``move_prey`` false (a teleoperated
        prey) leaves the prey where they are.
        """
        if move_prey and self._control_rate_prey:
            self.targets = [prey.control_step(self.targets[k], self.positions)
                            if prey.control_rate and self.caught[k] is None
                            else self.targets[k] for k, prey in enumerate(self.prey)]
        self.apply_velocities(velocities)

    def end_iteration(self, random_prey: bool = True) -> None:
        """Close the decision period: every prey still hunted takes its step.

        ``random_prey`` false (a teleoperated prey) leaves the prey where it is.
        """
        if random_prey:
            for k, prey in enumerate(self.prey):
                if self.caught[k] is None and not prey.control_rate:
                    self.targets[k] = prey.step(self.targets[k], self.positions)
        self.iteration += 1

    def move_target(self, velocity: tuple[float, float]) -> None:
        """Drive the prey at ``velocity`` for one control step (a person playing the prey).

        The prey stays inside the workspace; a step that would end inside an obstacle is
        not taken.
        """
        ws, dt = self.scenario.workspace, self.scenario.control_period
        candidate = (min(max(self.target[0] + velocity[0] * dt, ws.x_min), ws.x_max),
                     min(max(self.target[1] + velocity[1] * dt, ws.y_min), ws.y_max))
        if not in_obstacle(candidate, self.scenario.obstacles):
            self.target = candidate

    def capture(self) -> CaptureResult:
        """Check the capture condition on the current state."""
        capture = self.scenario.capture
        return check_capture(self.target, self.names, self.positions, capture.radius,
                             capture.min_hunters)

    def capture_pack(self, prey: int, members: Sequence[str]) -> CaptureResult:
        """Check whether ``members`` encircle prey ``prey``; if they do, it is caught now."""
        capture = self.scenario.capture
        rows = [self.names.index(name) for name in members]
        result = check_capture(self.targets[prey], members, self.positions[rows],
                               capture.radius, capture.min_hunters)
        if result.captured and self.caught[prey] is None:
            self.caught[prey] = self.iteration
            self.encircling[prey] = result.encircling
        return result

    def best_cost(self) -> float:
        """The paper's best cost (Fig. 13): distance of the robot closest to the prey."""
        dx = self.positions[:, 0] - self.target[0]
        dy = self.positions[:, 1] - self.target[1]
        return float(np.sqrt(dx * dx + dy * dy).min())
