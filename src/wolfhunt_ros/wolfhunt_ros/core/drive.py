"""The robot's drive (``robot.drive``): holonomic, or differential (a unicycle).

A **holonomic** robot is a point that moves at the velocity it is commanded, ``q̇ = u``
(map frame); the APF's velocity is its command. A **diff_drive** robot has a heading ``θ``
and moves only along it, as a unicycle: ``ẋ = v cos θ``, ``ẏ = v sin θ``, ``θ̇ = ω``.

Its controller turns the APF's holonomic velocity ``u`` (computed at the body's centre
``q``, as for a holonomic robot) into ``(v, ω)`` by the near-identity diffeomorphism of
R. Olfati-Saber, "Near-identity diffeomorphisms and exponential ε-tracking and
ε-stabilization of first-order nonholonomic SE(2) vehicles", American Control Conference
2002, pp. 4690-4695: the look-ahead point ``p = q + l (cos θ, sin θ)``, ``l`` the
``robot.look_ahead`` distance, moves at ``ṗ = R(θ) diag(1, l) (v, ω)``, so commanding

    v = cos θ · u_x + sin θ · u_y                      (D1)
    ω = (cos θ · u_y - sin θ · u_x) / l                (D2)

makes ``ṗ = u`` exactly. The Robotarium maps single-integrator velocities to its
unicycles the same way (``create_si_to_uni_mapping``, projection distance 0.05 m; Wilson
et al., "The Robotarium: Globally Impactful Opportunities, Challenges, and Lessons
Learned in Remote-Access, Distributed Control of Multirobot Systems", IEEE Control
Systems Magazine, 2020). The body itself moves at ``v`` along its heading, the projection
of ``u`` on it: in continuous time the potential never increases along its path
(``U̇ = -(e·u)(e·F) <= 0`` for ``u`` parallel to the force ``F = -∇U``, ``e`` the
heading's unit vector).
Then the robot's limits, in this order:

    s = min(1, ω_max / |ω|);  ω ← s·ω;  v ← s·v         (D3)
    v ← clip(v, -L, L)                                  (D4)

(D3) keeps ``ṗ`` along ``u`` when the turn saturates (the robot turns before it drives
off); (D4) is the clearance guard's speed limit ``L`` (:func:`~.apf.speed_limit`), which
bounds the length of the body's step whatever the heading, so it holds unchanged for a
robot that cannot move sideways. Turning in place never brings the body (a disc) nearer
anything, so the guard does not limit ``ω``.

**The acceleration limit.** A base cannot change its velocity at once: a command differs
from the robot's previous one by at most ``Δ = a_max·dt`` (``robot.max_accel``, one
control step ``dt``). Each controller plans within it, from the command it sent last
(``u⁻``, ``v⁻``; zero at the start, the robots at rest):

    holonomic:   u ← u⁻ + (u - u⁻) · min(1, Δ / |u - u⁻|)         (D5)
    diff_drive:  v ← clip(v, v⁻ - Δ, v⁻ + Δ)                       (D5)

then the speed limit again, ``u ← sat(u, L)`` (holonomic) or (D4) (diff_drive, whose
(D5) comes between (D3) and (D4))                                  (D6)

When ``Δ >= v_max`` (the default: ``a_max = 20``, ``dt = 0.1``, ``v_max = 2``) the set of
velocities (D5) allows holds the origin, and it is convex, so (D6)'s shrinking toward the
origin leaves the command within both limits: the guard's cap still holds at every step,
and a robot can stop in one. Below that, the guard's cap wins (safety first) and the
world saturates what is left. The turn rate has no acceleration limit here.

**The heading as the graph carries it.** A pose carries the heading as its orientation,
the yaw quaternion ``(0, 0, sin(θ/2), cos(θ/2))``; :func:`yaw_quaternions` gives its
``(z, w)`` rows. The controller reads the heading from those two numbers only
(:func:`heading_vectors`), and the trace's ``heading`` is :func:`yaw` of them, so a hunter
or a bag reader that has the pose computes the same bits as the headless loop.

**Commands as Twists.** A command row is what a ``geometry_msgs/Twist`` carries
(:meth:`Drive.twist_fields`): holonomic ``(linear.x, linear.y)`` in the map frame, with
``angular.z = 0``; diff_drive ``(linear.x, angular.z) = (v, ω)`` with ``linear.y = 0``.

**The robot's limits, on every command.** Whoever sent a command, the robot takes it only
within its limits (:meth:`Drive.limit`), as a real base's driver saturates what it is told:
a holonomic robot's speed to ``v_max`` (the velocity scaled down, its direction kept), a
diff_drive robot's forward speed to ``±v_max`` and its turn rate to ``±ω_max``; then the
change from the command it applied at the previous step to ``a_max·dt`` (D5). A command
within :data:`LIMIT_TOLERANCE` of a limit is taken as it is: the controllers' own
saturation (eqs. D3-D4, :func:`~.apf.saturate`) may round to a float just past it.

**One object per drive.** :class:`Holonomic` and :class:`DiffDrive` hold what differs
between the two: the Twist fields, the start headings, the controller, the limits and the
kinematics.
:func:`drive_of` looks a scenario's up once, by ``robot.drive``; nothing else compares
the drive's name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from .apf import accelerated_row, limited_row, saturate, saturated_row
from .scenario import DIFF_DRIVE, HOLONOMIC, RobotParams, Scenario, Workspace
from .types import Array

TwistFields = tuple[float, float, float]
"""A Twist's ``(linear.x, linear.y, angular.z)``."""

LIMIT_TOLERANCE = 1e-9
"""Relative margin past a limit within which a command is taken unchanged (rounding)."""


def start_headings(scenario: Scenario) -> Array:
    """Each robot's heading at the start, in ``(-π, π]``.

    A robot's own ``heading`` if the scenario gives one (wrapped), else the bearing from its
    start to the nearest prey's start (the first listed on a tie; 0 if it starts on it).
    """
    headings = []
    for robot in scenario.robots:
        if robot.heading is not None:
            headings.append(robot.heading)
            continue
        prey = min(scenario.target.starts, key=lambda p: math.dist(p, robot.start))
        dx, dy = prey[0] - robot.start[0], prey[1] - robot.start[1]
        headings.append(math.atan2(dy, dx) if (dx, dy) != (0.0, 0.0) else 0.0)
    return wrap_headings(np.array(headings, dtype=np.float64))


def wrap_headings(headings: Array) -> Array:
    """Headings in ``(-π, π]``: those outside become ``π - ((π - θ) mod 2π)``."""
    outside = (headings > math.pi) | (headings <= -math.pi)
    wrapped: Array = np.where(outside,
                              math.pi - np.remainder(math.pi - headings, 2.0 * math.pi),
                              headings)
    return wrapped


def yaw_quaternions(headings: Array) -> Array:
    """The ``(z, w)`` of each heading's yaw quaternion ``(0, 0, sin(θ/2), cos(θ/2))``.

    Computed with :mod:`math` one heading at a time, so a single pose and a whole state
    give the same bits.
    """
    rows = [(math.sin(0.5 * h), math.cos(0.5 * h)) for h in headings.tolist()]
    return np.array(rows, dtype=np.float64).reshape(len(rows), 2)


def heading_vectors(orientations: Array) -> tuple[Array, Array]:
    """``(cos θ, sin θ)`` of each yaw quaternion row ``(z, w)``: ``(w² - z², 2wz)``."""
    z, w = orientations[:, 0], orientations[:, 1]
    return w * w - z * z, 2.0 * w * z


def yaw(orientations: Array) -> list[float]:
    """The heading of each yaw quaternion row ``(z, w)``, in ``(-π, π]``.

    ``atan2(2wz, w² - z²)``, the angle of :func:`heading_vectors` (``q`` and ``-q`` give
    the same).
    """
    cos, sin = heading_vectors(orientations)
    return [math.atan2(s, c) for c, s in zip(cos.tolist(), sin.tolist(), strict=True)]


def unicycle_command(velocities: Array, orientations: Array, look_ahead: float,
                     max_angular_speed: float, limit: Array, previous: Array | None = None,
                     max_change: float = math.inf) -> Array:
    """Eqs. D1-D6 of the module: rows ``(v, ω)`` from holonomic velocities ``u``.

    ``orientations`` are the rows' yaw quaternions ``(z, w)``, ``limit`` their speed
    limits; ``previous`` the rows' previous commands, whose forward speed ``v`` may change
    by at most ``max_change`` (eq. D5; ``None``: no acceleration limit). Element-wise, so
    each row depends only on its own inputs.
    """
    cos, sin = heading_vectors(orientations)
    ux, uy = velocities[:, 0], velocities[:, 1]
    v = cos * ux + sin * uy
    omega = (cos * uy - sin * ux) / look_ahead
    scale = max_angular_speed / np.maximum(np.abs(omega), max_angular_speed)  # 1 unless over
    command = np.empty_like(velocities)
    v = v * scale
    if previous is not None:
        v = np.clip(v, previous[:, 0] - max_change, previous[:, 0] + max_change)
    command[:, 0] = np.clip(v, -limit, limit)
    command[:, 1] = omega * scale
    return command


def integrate_unicycle(positions: Array, headings: Array, commands: Array, dt: float,
                       workspace: Workspace, robot_radius: float) -> tuple[Array, Array]:
    """Unicycle kinematics over one control step of constant ``(v, ω)`` rows, exactly.

    The body moves along an arc; its chord is ``v·dt·sinc(ω·dt/2)`` long, at the heading
    ``θ + ω·dt/2``, and the heading turns by ``ω·dt`` (wrapped into ``(-π, π]``). The body
    is then kept inside the workspace walls, as a holonomic robot's is (clipping never
    lengthens a step).
    """
    v, omega = commands[:, 0], commands[:, 1]
    half = 0.5 * omega * dt
    chord = v * dt * np.sinc(half / math.pi)  # np.sinc(x) = sin(πx)/(πx)
    middle = headings + half
    moved = np.empty_like(positions)
    moved[:, 0] = np.clip(positions[:, 0] + chord * np.cos(middle),
                          workspace.x_min + robot_radius, workspace.x_max - robot_radius)
    moved[:, 1] = np.clip(positions[:, 1] + chord * np.sin(middle),
                          workspace.y_min + robot_radius, workspace.y_max - robot_radius)
    return moved, wrap_headings(headings + omega * dt)


def integrate_holonomic(positions: Array, velocities: Array, dt: float, workspace: Workspace,
                        robot_radius: float) -> Array:
    """Holonomic kinematics, ``q ← q + v·dt``, the body kept inside the workspace walls.

    Row by row in Python floats (a handful of robots; NumPy calls cost more than their
    arithmetic), with the bits of ``np.minimum(np.maximum(q + v·dt, low), high)``: on a tie
    the bound, and NaN passes through.
    """
    x_low, x_high = workspace.x_min + robot_radius, workspace.x_max - robot_radius
    y_low, y_high = workspace.y_min + robot_radius, workspace.y_max - robot_radius
    moved: list[float] = []  # flat: NumPy builds an array from it faster than from rows
    for (x, y), (vx, vy) in zip(positions.tolist(), velocities.tolist(), strict=True):
        x += vx * dt
        y += vy * dt
        x = x_low if x <= x_low else x
        y = y_low if y <= y_low else y
        moved += (x_high if x >= x_high else x, y_high if y >= y_high else y)
    return np.array(moved, dtype=np.float64).reshape(positions.shape)


class Drive:
    """A robot model: its commands as Twists, its start, its controller, its kinematics."""

    #: The model's name in ``robot.drive``.
    name: ClassVar[str]
    #: Whether the robot has a heading (its pose's orientation).
    has_heading: ClassVar[bool]

    def twist_fields(self, command: Sequence[float]) -> TwistFields:
        """A command row as a Twist's ``(linear.x, linear.y, angular.z)``."""
        raise NotImplementedError

    def command_from_twist(self, linear_x: float, linear_y: float,
                           angular_z: float) -> tuple[float, float]:
        """The command row the robot takes from a Twist's three fields."""
        raise NotImplementedError

    def start_headings(self, scenario: Scenario) -> Array | None:
        """Each robot's heading at the start, or ``None`` for a robot without one."""
        return None

    def command(self, force: Array, limit: Array, orientations: Array | None,
                robot: RobotParams, previous: Array | None = None,
                max_change: float = math.inf) -> Array:
        """The command rows from the APF's force rows (``limit``: their speed limits).

        ``previous``: the rows' previous commands, from which a command changes by at most
        ``max_change`` (eqs. D5-D6; ``None``: no acceleration limit).
        """
        raise NotImplementedError

    def integrate(self, positions: Array, headings: Array | None, commands: Array, dt: float,
                  workspace: Workspace, robot_radius: float) -> tuple[Array, Array | None]:
        """One control step of ``commands``: the new positions and headings."""
        raise NotImplementedError

    def limit(self, commands: Array, robot: RobotParams, previous: Array,
              dt: float) -> tuple[Array, list[bool]]:
        """The commands within the robot's limits, and which rows had to be saturated.

        The limits are the speeds' and the change from ``previous`` (the commands applied
        at the step before, zero at the start) in a step of ``dt`` seconds (eq. D5). A row
        within its limits comes back unchanged, bit for bit; when no row is beyond them,
        ``commands`` itself is returned.
        """
        rows, saturated = [], []
        max_change = robot.max_accel * dt
        for (first, second), before in zip(commands.tolist(), previous.tolist(), strict=True):
            row = self._limited(first, second, robot, before, max_change)
            rows.append(row if row is not None else (first, second))
            saturated.append(row is not None)
        if not any(saturated):
            return commands, saturated
        return np.array(rows, dtype=np.float64).reshape(commands.shape), saturated

    def _limited(self, first: float, second: float, robot: RobotParams,
                 previous: Sequence[float], max_change: float) -> tuple[float, float] | None:
        """A command row saturated to the limits, or ``None`` when it is within them."""
        raise NotImplementedError


class Holonomic(Drive):
    """A point that moves at its commanded velocity, ``q̇ = u`` (map frame)."""

    name = HOLONOMIC
    has_heading = False

    def twist_fields(self, command: Sequence[float]) -> TwistFields:
        """``(linear.x, linear.y, 0)``: the velocity in the map frame."""
        return (float(command[0]), float(command[1]), 0.0)

    def command_from_twist(self, linear_x: float, linear_y: float,
                           angular_z: float) -> tuple[float, float]:
        """``linear.x`` and ``linear.y``; ``angular.z`` is ignored (no heading to turn)."""
        return (linear_x, linear_y)

    def command(self, force: Array, limit: Array, orientations: Array | None,
                robot: RobotParams, previous: Array | None = None,
                max_change: float = math.inf) -> Array:
        """The force saturated at each row's limit (eqs. D5-D6 from ``previous``)."""
        velocity = saturate(force, limit)
        if previous is None:
            return velocity
        rows = [limited_row(vx, vy, px, py, max_change, row_limit)
                for (vx, vy), (px, py), row_limit
                in zip(velocity.tolist(), previous.tolist(), limit.tolist(), strict=True)]
        return np.array(rows, dtype=np.float64).reshape(velocity.shape)

    def integrate(self, positions: Array, headings: Array | None, commands: Array, dt: float,
                  workspace: Workspace, robot_radius: float) -> tuple[Array, Array | None]:
        """:func:`integrate_holonomic`; no heading."""
        return integrate_holonomic(positions, commands, dt, workspace, robot_radius), None

    def _limited(self, first: float, second: float, robot: RobotParams,
                 previous: Sequence[float], max_change: float) -> tuple[float, float] | None:
        """The velocity within ``v_max`` and ``max_change`` of ``previous`` (eq. D5).

        Scaled down to ``v_max`` (:func:`~.apf.saturated_row`) when faster, then moved at
        most ``max_change`` from ``previous`` (:func:`~.apf.accelerated_row`). Both ends
        are within ``v_max``, so the second step keeps the speed within it.
        """
        dx, dy = first - previous[0], second - previous[1]
        margin = 1.0 + LIMIT_TOLERANCE
        if math.sqrt(first * first + second * second) <= robot.max_speed * margin \
                and math.sqrt(dx * dx + dy * dy) <= max_change * margin:
            return None
        vx, vy = saturated_row(first, second, robot.max_speed)
        return accelerated_row(vx, vy, previous[0], previous[1], max_change)


class DiffDrive(Drive):
    """A unicycle moving along its heading, ``(v, ω)``, by the look-ahead controller."""

    name = DIFF_DRIVE
    has_heading = True

    def twist_fields(self, command: Sequence[float]) -> TwistFields:
        """``(linear.x, 0, angular.z) = (v, 0, ω)``."""
        return (float(command[0]), 0.0, float(command[1]))

    def command_from_twist(self, linear_x: float, linear_y: float,
                           angular_z: float) -> tuple[float, float]:
        """``linear.x`` and ``angular.z``, as a diff-drive base reads them; not ``linear.y``."""
        return (linear_x, angular_z)

    def start_headings(self, scenario: Scenario) -> Array | None:
        """:func:`start_headings`."""
        return start_headings(scenario)

    def command(self, force: Array, limit: Array, orientations: Array | None,
                robot: RobotParams, previous: Array | None = None,
                max_change: float = math.inf) -> Array:
        """Eqs. D1-D6 (:func:`unicycle_command`) from the force saturated at ``v_max``."""
        if orientations is None:
            raise ValueError("a diff_drive robot's command needs its orientation")
        return unicycle_command(saturate(force, robot.max_speed), orientations,
                                robot.look_ahead, robot.max_angular_speed, limit, previous,
                                max_change)

    def integrate(self, positions: Array, headings: Array | None, commands: Array, dt: float,
                  workspace: Workspace, robot_radius: float) -> tuple[Array, Array | None]:
        """:func:`integrate_unicycle`."""
        assert headings is not None, "a diff_drive robot has a heading"
        return integrate_unicycle(positions, headings, commands, dt, workspace, robot_radius)

    def _limited(self, first: float, second: float, robot: RobotParams,
                 previous: Sequence[float], max_change: float) -> tuple[float, float] | None:
        """The forward speed within ``±v_max`` and ``v⁻ ± max_change``, the turn rate ``±ω_max``.

        Eq. D5 for the forward speed. ``v⁻ ± max_change`` and ``±v_max`` overlap
        (``|v⁻| <= v_max``), so the forward speed is within both.
        """
        v_max = robot.max_speed * (1.0 + LIMIT_TOLERANCE)
        omega_max = robot.max_angular_speed * (1.0 + LIMIT_TOLERANCE)
        change = max_change * (1.0 + LIMIT_TOLERANCE)
        if abs(first) <= v_max and abs(second) <= omega_max \
                and abs(first - previous[0]) <= change:
            return None
        v = max(-robot.max_speed, min(robot.max_speed, first))
        return (max(previous[0] - max_change, min(previous[0] + max_change, v)),
                max(-robot.max_angular_speed, min(robot.max_angular_speed, second)))


DRIVE_MODELS: dict[str, Drive] = {d.name: d for d in (Holonomic(), DiffDrive())}
"""Every drive by its name in ``robot.drive``."""


def drive_of(scenario: Scenario) -> Drive:
    """The drive of the scenario's robots."""
    return DRIVE_MODELS[scenario.robot.drive]
