"""The world: robot physics, the prey (one or several), capture detection and metrics.

What the world node runs (the order of a step is :class:`~wolfhunt_ros.core.engine.Hunt`'s):
the holonomic kinematics (the unicycle's are :mod:`~wolfhunt_ros.core.drive`'s), the prey
models (the paper's random walk of section 4; beyond the paper the evasive prey, whose
flight is the repulsion of eqs. 15/19, and the ``maxmin`` and ``voronoi`` prey), the
capture rule and its walls-as-enclosure variant, and the safety and effort metrics (the
best cost of Fig. 13).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .apf import PYTHON_PAIRS, repulsion_magnitude
from .config import Obstacle, Scenario, Workspace
from .drive import drive_of, yaw, yaw_quaternions
from .geometry import in_obstacle, obstacle_array, widest_gap, wrap
from .rng import agent_generator
from .types import Array, Point
from .voronoi import farthest_point

PREY_NAME = "target"
PREY_RESAMPLES = 16
"""Random-walk draws tried per iteration before the prey stays where it is."""
FLEE_TURN = math.pi / 8
"""Turn between the headings an evasive prey tries when its flight is blocked."""
FLEE_TURNS = 4
"""Turns tried on each side (up to ±π/2 off the flight direction) before it stays."""
MAXMIN_HEADINGS = 32
"""Headings the ``maxmin`` prey tries each control step, evenly from straight away."""
MAXMIN_REACH = (1.0, 0.5)
"""Fractions of its control step's length the ``maxmin`` prey tries on each heading."""


def prey_name(index: int) -> str:
    """The name (and random stream) of prey ``index``: ``target``, ``target_2``, ..."""
    return PREY_NAME if index == 0 else f"{PREY_NAME}_{index + 1}"


def _reflect(value: float, low: float, high: float) -> float:
    if value < low:
        value = 2.0 * low - value
    elif value > high:
        value = 2.0 * high - value
    return min(max(value, low), high)


def flee_force(position: Point, hunters: Array, robot_radius: float,
               flee_distance: float) -> tuple[float, float]:
    """The hunters' repulsion on an evasive prey at ``position`` (zero when none is near).

    The sum over the hunters (rows x, y) within ``flee_distance`` of the prey, measured to
    the hunter's body, of the Khatib repulsion of eqs. 15/19 with unit gain,
    ``(1/d - 1/ρ)/d² · (P - q)/‖P - q‖``. A hunter on the prey pushes it along +x.
    """
    fx = fy = 0.0
    for hx, hy in hunters.tolist():
        dx, dy = position[0] - hx, position[1] - hy
        centre = math.sqrt(dx * dx + dy * dy)
        push = repulsion_magnitude(centre - robot_radius, flee_distance, 1.0)
        if push:
            fx += push * (dx / centre if centre > 0.0 else 1.0)
            fy += push * (dy / centre if centre > 0.0 else 0.0)
    return (fx, fy)


def flee_landing(position: Point, force: tuple[float, float], step_length: float,
                 workspace: Workspace, obstacles: Sequence[Obstacle]) -> Point:
    """Where an evasive prey's flight along ``force`` ends (``force`` not zero).

    A step of ``step_length`` along the force, clipped to the workspace (so it slides
    along a wall). If it ends inside an obstacle, headings turned by ``±π/8``, ``±2π/8``,
    ... up to ``±π/2`` are tried (counter-clockwise first); if all are blocked, the prey
    stays at ``position``.
    """
    heading = math.atan2(force[1], force[0])
    ws = workspace
    for k in range(2 * FLEE_TURNS + 1):
        angle = heading + FLEE_TURN * ((k + 1) // 2) * (1 if k % 2 else -1)
        candidate = (min(max(position[0] + step_length * math.cos(angle), ws.x_min),
                         ws.x_max),
                     min(max(position[1] + step_length * math.sin(angle), ws.y_min),
                         ws.y_max))
        if not in_obstacle(candidate, obstacles):
            return candidate
    return position


class Prey:
    """A prey model: how a prey moves, once per iteration or at every control step.

    :meth:`step` moves it at the end of an iteration, :meth:`control_step` at each
    control step (a model moves by one of the two, :attr:`control_rate` says which); the
    other leaves it where it is.
    """

    control_rate = False
    """Whether the prey moves at every control step (like the robots)."""

    def step(self, position: Point, hunters: Array | None = None) -> Point:
        """The prey's position after one iteration, given the hunters (rows x, y)."""
        return position

    def control_step(self, position: Point, hunters: Array) -> Point:
        """The prey's position after one control step, given the hunters (rows x, y)."""
        return position


class RandomWalkPrey(Prey):
    """The paper's prey (section 4): ``P(i+1) = P(i) + μ``, ``μ_d`` uniform in ``[-1, 1]``.

    ``μ`` is scaled by ``target.max_step``. A step that leaves the workspace is reflected
    at the wall; one that ends inside an obstacle is drawn again, up to
    ``PREY_RESAMPLES`` times, after which the prey stays put for this iteration.
    """

    def __init__(self, scenario: Scenario, seed: int, name: str = PREY_NAME) -> None:
        self._workspace = scenario.workspace
        self._obstacles = scenario.obstacles
        self._max_step = scenario.target.max_step
        self._generator = agent_generator(seed, name)

    def step(self, position: Point, hunters: Array | None = None) -> Point:
        """The prey's position after one iteration (``hunters`` is not looked at)."""
        ws = self._workspace
        for _ in range(PREY_RESAMPLES):
            mu = self._generator.uniform(-1.0, 1.0, 2).tolist()
            candidate = (_reflect(position[0] + self._max_step * mu[0], ws.x_min, ws.x_max),
                         _reflect(position[1] + self._max_step * mu[1], ws.y_min, ws.y_max))
            if not in_obstacle(candidate, self._obstacles):
                return candidate
        return position


class EvasivePrey(RandomWalkPrey):
    """A prey that flees the hunters near it (beyond the paper; ``prey.motion: evasive``).

    Its flight direction is the APF of the hunters alone: the sum over the hunters within
    ``prey.flee_distance`` of the Khatib repulsion of eqs. 15/19 with unit gain,
    ``(1/d - 1/ρ)/d² · (P - q)/‖P - q‖``, ``d`` the distance from the prey to the hunter's
    body. Each iteration it covers ``prey.speed_ratio x robot.max_speed x decision_period``
    in that direction, clipped to the workspace (so it slides along a wall). If the step
    ends inside an obstacle it tries headings turned by ``±π/8``, ``±2π/8``, ... up to
    ``±π/2`` (counter-clockwise first), and stays put if all are blocked. With no hunter
    within ``flee_distance`` it takes the paper's random-walk step.
    """

    def __init__(self, scenario: Scenario, seed: int, name: str = PREY_NAME) -> None:
        super().__init__(scenario, seed, name)
        self._scenario = scenario

    def flight(self, position: Point, hunters: Array) -> tuple[float, float]:
        """The hunters' repulsion on the prey at ``position``: :func:`flee_force`."""
        return flee_force(position, hunters, self._scenario.robot.radius,
                          self._scenario.prey.flee_distance)

    def step(self, position: Point, hunters: Array | None = None) -> Point:
        """The prey's position after one iteration, fleeing ``hunters`` (rows x, y)."""
        fled = flee_step(position, hunters, self._scenario) if hunters is not None else None
        return super().step(position) if fled is None else fled


def flight_length(scenario: Scenario) -> float:
    """How far the evasive prey flees in one iteration: ``speed_ratio x v_max x period``."""
    return (scenario.prey.speed_ratio * scenario.robot.max_speed
            * scenario.timing.decision_period)


def flee_step(position: Point, hunters: Array, scenario: Scenario) -> Point | None:
    """Where the evasive prey's flight from ``hunters`` ends, or ``None`` if none is near.

    :func:`flee_landing` along :func:`flee_force`, :func:`flight_length` long; ``None``
    when the force is zero (no hunter within ``prey.flee_distance``: the prey walks).
    """
    force = flee_force(position, hunters, scenario.robot.radius, scenario.prey.flee_distance)
    if force == (0.0, 0.0):
        return None
    return flee_landing(position, force, flight_length(scenario), scenario.workspace,
                        scenario.obstacles)


def control_step_length(scenario: Scenario) -> float:
    """How far a prey moving at the control rate goes in one control step.

    ``speed_ratio x v_max x control_period``: the ``maxmin`` and ``voronoi`` prey.
    """
    return scenario.prey.speed_ratio * scenario.robot.max_speed * scenario.control_period


class MaxminPrey(Prey):
    """A prey that keeps as far from the nearest hunter as it can (``prey.motion: maxmin``).

    Beyond the paper. At every control step it goes to the point, among those it can reach,
    whose distance to the nearest hunter (centre to centre) is largest. It can reach the
    points within :func:`control_step_length` (``speed_ratio x v_max x control_period``);
    the ones tried are its position and the points at :data:`MAXMIN_REACH` of that length
    on :data:`MAXMIN_HEADINGS` headings evenly spaced from straight away from the nearest
    hunter, each clipped to the workspace (so it slides along a wall); the ones inside an
    obstacle are left out. The first of the best wins: the longest step, the heading
    nearest to straight away, counter-clockwise first; then staying. It sees every hunter,
    however far.
    """

    control_rate = True

    def __init__(self, scenario: Scenario, seed: int = 0, name: str = PREY_NAME) -> None:
        self._workspace = scenario.workspace
        self._obstacles = obstacle_array(scenario.obstacles)
        k = np.arange(MAXMIN_HEADINGS)
        turns = 2.0 * math.pi * ((k + 1) // 2) / MAXMIN_HEADINGS * np.where(k % 2, 1.0, -1.0)
        self._turns = np.tile(turns, len(MAXMIN_REACH))
        self._reach = np.repeat(np.array(MAXMIN_REACH) * control_step_length(scenario),
                                MAXMIN_HEADINGS)

    def control_step(self, position: Point, hunters: Array) -> Point:
        """The reachable point farthest from the nearest hunter (class documentation)."""
        dx = position[0] - hunters[:, 0]
        dy = position[1] - hunters[:, 1]
        nearest = int(np.argmin(dx * dx + dy * dy))
        away = math.atan2(float(dy[nearest]), float(dx[nearest]))
        ws = self._workspace
        angles = away + self._turns
        xs = np.append(np.clip(position[0] + self._reach * np.cos(angles), ws.x_min, ws.x_max),
                       position[0])
        ys = np.append(np.clip(position[1] + self._reach * np.sin(angles), ws.y_min, ws.y_max),
                       position[1])
        o = self._obstacles
        inside = np.append((np.sqrt((xs[:-1, None] - o[None, :, 0]) ** 2
                                    + (ys[:-1, None] - o[None, :, 1]) ** 2)
                            <= o[None, :, 2]).any(axis=1), False)  # not where it stands
        gap = np.sqrt((xs[:, None] - hunters[None, :, 0]) ** 2
                      + (ys[:, None] - hunters[None, :, 1]) ** 2).min(axis=1)
        best = int(np.argmax(np.where(inside, -1.0, gap)))
        return (float(xs[best]), float(ys[best]))


class VoronoiPrey(Prey):
    """A prey that heads for the safest point of its Voronoi cell (``prey.motion: voronoi``).

    Beyond the paper. At every control step it computes its Voronoi cell among the hunters,
    clipped to the workspace with the obstacles cut out, and the point of the cell farthest
    from every hunter (:func:`~wolfhunt_ros.core.voronoi.farthest_point`): no hunter can
    get there before it. It moves toward that point by :func:`control_step_length`, or
    less if the point is nearer; the step is clipped to the workspace and turned off
    obstacles as the evasive prey's flight is (:func:`flee_landing`). It sees every hunter.
    """

    control_rate = True

    def __init__(self, scenario: Scenario, seed: int = 0, name: str = PREY_NAME) -> None:
        self._workspace = scenario.workspace
        self._obstacles = scenario.obstacles
        self._length = control_step_length(scenario)

    def goal(self, position: Point, hunters: Array) -> Point:
        """The point of its cell farthest from every hunter."""
        return farthest_point(position, tuple((float(h[0]), float(h[1])) for h in hunters),
                              self._workspace, self._obstacles)

    def control_step(self, position: Point, hunters: Array) -> Point:
        """One control step toward :meth:`goal`."""
        goal = self.goal(position, hunters)
        distance = math.dist(position, goal)
        if distance == 0.0:
            return position
        return flee_landing(position, (goal[0] - position[0], goal[1] - position[1]),
                            min(self._length, distance), self._workspace, self._obstacles)


PREY_MODELS: dict[str, Callable[[Scenario, int, str], Prey]] = {
    "random": RandomWalkPrey, "evasive": EvasivePrey, "maxmin": MaxminPrey,
    "voronoi": VoronoiPrey}
"""The prey models by ``prey.motion``."""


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
        integrates them (:meth:`~.drive.Drive.integrate`).
        """
        previous = self.positions
        scenario = self.scenario
        self.positions, self.headings = self.drive.integrate(
            previous, self.headings, velocities, scenario.control_period, scenario.workspace,
            scenario.robot.radius)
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
