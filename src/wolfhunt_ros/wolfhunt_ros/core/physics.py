"""The world's engines (``world.engine``): kinematic, or rigid bodies in MuJoCo.

Both take the same command rows (what each robot's Twist carries, within its limits,
:meth:`~wolfhunt_ros.core.drive.Drive.limit`) for one control step and give back every
robot's position and heading; the hunters and the coordinator see no difference but in the
poses.

* **kinematic** (:class:`Kinematic`): the drive's own equations
  (:meth:`~wolfhunt_ros.core.drive.Drive.integrate`): the paper's point robots, or exact
  unicycles.
* **mujoco** (:class:`Mujoco`): every robot is a rigid body with mass and inertia in the
  MuJoCo physics engine (E. Todorov, T. Erez, Y. Tassa, "MuJoCo: A physics engine for
  model-based control", IROS 2012), stepped ``control period / world.timestep`` times per
  control step. A ``diff_drive`` robot is a free body on the floor with two driven wheels
  (hinges, each a velocity actuator limited to ``world.wheel_torque``, with friction
  ``world.friction`` on the floor under ``world.gravity``) and a frictionless caster
  behind them; its command ``(v, ω)`` becomes the wheels' angular velocities

      ω_l = (v - ω·b/2) / r,   ω_r = (v + ω·b/2) / r                    (E1)

  (``b`` the track, ``r`` the wheel radius), and its pose is its body's: the position,
  and the heading the yaw of its orientation. A ``holonomic`` robot is a planar base (two
  slides) whose velocity actuators, limited to ``world.base_force`` along each axis, track
  the command ``(v_x, v_y)``. The obstacles and the workspace's walls are static;
  each robot collides with them and with the other robots through a
  sphere of ``robot.radius`` at its body's height (a disc in the plane). The prey is a
  mocap body that follows the prey's model and collides with nothing. (The walls are
  planes and the obstacles vertical capsules, whose straight part spans the bodies'
  height: the cheapest shapes MuJoCo meets a sphere with exactly.)

Each actuator is a velocity servo that gives its whole force (or torque) at an error of
:data:`FULL_FORCE_ERROR` of the top speed (``robot.max_speed``; for a wheel, its angular
velocity at that speed), and less in proportion: a stiff motor controller within its
limits. The simulation is
deterministic: the same commands give the same poses, bit for bit, so the lockstep graph
on MuJoCo reproduces ``wolfhunt-sim --engine mujoco``. MuJoCo is imported only when the
engine is asked for.

**A body answers late.** A kinematic robot takes each command at once. A body of mass told
to slow from ``u`` to rest slides on at least ``u² / (2 a_b)``, ``a_b`` its largest
deceleration: the grip's ``μ g`` or what the wheels' torque gives the whole mass with its
wheels, ``2 τ / (r m)``, whichever is less (``diff_drive``), or ``F / m`` (``holonomic``).
That is at least ``u / (2 a_b dt)`` control steps more at its old speed, so the clearance
guard, which lets a step cover a fraction of the clearance its command answers, counts

    k = ⌈v_max / (2 a_b dt)⌉  (mujoco),   k = 0  (kinematic)            (E2)

steps more, as it counts late poses (eq. S6 of :mod:`~wolfhunt_ros.core.sensing`). It is a
floor: a body that brakes worse than ``a_b`` needs more. At the defaults ``k = 1``, and the
bodies' measured braking rounds to it too: the wheeled body's ``a_b`` is its grip's 22.4
units/s² (0.446 steps); it measured 14.4 (0.69 steps), its wheels hopping off the floor
under full braking torque.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .drive import Drive, drive_of, wrap_headings
from .fidelity import MUJOCO
from .scenario import Scenario
from .types import Array, Point

FULL_FORCE_ERROR = 0.05
"""The velocity error, as a share of the top speed, at which an actuator is saturated."""

CASTER_RADIUS = 0.02
"""The caster's radius, in units."""

WHEEL_MASS_SHARE = 0.05
"""Each wheel's mass, as a share of the robot's."""


def response_steps(scenario: Scenario) -> int:
    """Eq. E2: the control steps the clearance guard adds for a body of mass (0: kinematic)."""
    if scenario.world.engine != MUJOCO:
        return 0
    params, robot = scenario.world, scenario.robot
    if drive_of(scenario).has_heading:
        whole_mass = params.mass * (1.0 + 2.0 * WHEEL_MASS_SHARE)
        deceleration = min(params.friction * params.gravity,
                           2.0 * params.wheel_torque / (params.wheel_radius * whole_mass))
    else:
        deceleration = params.base_force / params.mass
    return math.ceil(robot.max_speed / (2.0 * deceleration * scenario.control_period) - 1e-9)


class Engine:
    """What moves the robots: one control step of command rows at a time."""

    contact_events: int | None = None
    """Contacts the engine itself reports between bodies (``None``: it reports none)."""

    def step(self, positions: Array, headings: Array | None, commands: Array,
             prey: Sequence[Point]) -> tuple[Array, Array | None]:
        """The poses after one control step of ``commands`` (``prey``: where the prey are)."""
        raise NotImplementedError


class Kinematic(Engine):
    """The drive's equations (:meth:`~wolfhunt_ros.core.drive.Drive.integrate`)."""

    def __init__(self, scenario: Scenario, drive: Drive) -> None:
        self._scenario = scenario
        self._drive = drive

    def step(self, positions: Array, headings: Array | None, commands: Array,
             prey: Sequence[Point]) -> tuple[Array, Array | None]:
        """The drive's kinematics, the bodies kept inside the walls."""
        scenario = self._scenario
        return self._drive.integrate(positions, headings, commands, scenario.control_period,
                                     scenario.workspace, scenario.robot.radius)


def model_xml(scenario: Scenario, headings: Array | None) -> str:
    """The MuJoCo model (MJCF) of a scenario's scene, robots at their starts."""
    params, robot = scenario.world, scenario.robot
    radius, dt = robot.radius, params.timestep
    ws = scenario.workspace
    error = FULL_FORCE_ERROR * robot.max_speed  # of the base's speed
    wheel_mass = WHEEL_MASS_SHARE * params.mass
    friction = f'friction="{params.friction!r} 0.005 0.0001"'
    body_geom = (f'<geom type="sphere" size="{radius!r}" pos="0 0 {radius!r}" contype="2" '
                 'conaffinity="2" mass="0"/>')
    parts = [f'<geom name="floor" type="plane" size="0 0 1" {friction} contype="1" '
             'conaffinity="1"/>']
    # The walls are planes facing into the workspace, the obstacles vertical capsules whose
    # straight part spans the bodies' height: a body's sphere meets both as a disc would.
    cx, cy = 0.5 * (ws.x_min + ws.x_max), 0.5 * (ws.y_min + ws.y_max)
    for name, (x, y, normal) in {
            "wall_west": (ws.x_min, cy, "1 0 0"), "wall_east": (ws.x_max, cy, "-1 0 0"),
            "wall_south": (cx, ws.y_min, "0 1 0"), "wall_north": (cx, ws.y_max, "0 -1 0")}.items():
        parts.append(f'<geom name="{name}" type="plane" pos="{x!r} {y!r} 0" zaxis="{normal}" '
                     'size="0 0 1" contype="2" conaffinity="2"/>')
    top = 4.0 * radius
    for k, obstacle in enumerate(scenario.obstacles):
        (x, y), r = obstacle.center, obstacle.radius
        parts.append(f'<geom name="obstacle_{k}" type="capsule" '
                     f'fromto="{x!r} {y!r} {-top!r} {x!r} {y!r} {top!r}" size="{r!r}" '
                     'contype="2" conaffinity="2"/>')
    actuators = []
    diff = headings is not None
    for i, spec in enumerate(scenario.robots):
        x, y = spec.start
        name = spec.name
        if diff:
            assert headings is not None
            wheel, half = params.wheel_radius, 0.5 * params.track
            gain = params.wheel_torque / (error / wheel)
            caster = radius - 2.0 * CASTER_RADIUS
            wheels = "".join(
                f'<body name="{name}_wheel_{side}" pos="0 {sign * half!r} {wheel!r}">'
                f'<joint name="{name}_{side}" type="hinge" axis="0 1 0"/>'
                f'<geom type="sphere" size="{wheel!r}" mass="{wheel_mass!r}" {friction} '
                'contype="1" conaffinity="1"/></body>'
                for side, sign in (("left", 1.0), ("right", -1.0)))
            parts.append(
                f'<body name="{name}" pos="{x!r} {y!r} 0" '
                f'euler="0 0 {float(headings[i])!r}"><freejoint name="{name}_free"/>'
                f'<inertial pos="{-0.1 * caster!r} 0 {wheel * 0.5!r}" mass="{params.mass!r}" '
                f'diaginertia="{_inertia(params.mass, radius)}"/>{body_geom}'
                f'<geom name="{name}_caster" type="sphere" size="{CASTER_RADIUS!r}" '
                f'pos="{-caster!r} 0 {CASTER_RADIUS!r}" condim="1" mass="0" contype="1" '
                f'conaffinity="1"/>{wheels}</body>')
            actuators += [f'<velocity joint="{name}_{side}" kv="{gain!r}" '
                          f'forcerange="{-params.wheel_torque!r} {params.wheel_torque!r}"/>'
                          for side in ("left", "right")]
        else:
            gain = params.base_force / error
            parts.append(
                f'<body name="{name}" pos="{x!r} {y!r} 0">'
                f'<joint name="{name}_x" type="slide" axis="1 0 0"/>'
                f'<joint name="{name}_y" type="slide" axis="0 1 0"/>'
                f'<inertial pos="0 0 {radius!r}" mass="{params.mass!r}" '
                f'diaginertia="{_inertia(params.mass, radius)}"/>{body_geom}</body>')
            actuators += [f'<velocity joint="{name}_{axis}" kv="{gain!r}" '
                          f'forcerange="{-params.base_force!r} {params.base_force!r}"/>'
                          for axis in ("x", "y")]
    for k, (x, y) in enumerate(scenario.target.starts):
        parts.append(f'<body name="prey_{k}" mocap="true" pos="{x!r} {y!r} {radius!r}">'
                     f'<geom type="sphere" size="{0.5 * radius!r}" contype="0" '
                     'conaffinity="0"/></body>')
    return (f'<mujoco model="wolfhunt"><compiler angle="radian"/>'
            f'<option timestep="{dt!r}" '
            f'gravity="0 0 {-params.gravity!r}" integrator="implicitfast"/>'
            f'<worldbody>{"".join(parts)}</worldbody>'
            f'<actuator>{"".join(actuators)}</actuator></mujoco>')


def _inertia(mass: float, radius: float) -> str:
    """A solid cylinder's principal moments (height 2 x radius): the body's inertia."""
    side = mass * (3.0 * radius * radius + 4.0 * radius * radius) / 12.0
    return f"{side!r} {side!r} {0.5 * mass * radius * radius!r}"


class Mujoco(Engine):
    """Rigid bodies in MuJoCo (the module's model), stepped per control step."""

    def __init__(self, scenario: Scenario, drive: Drive, headings: Array | None) -> None:
        import mujoco  # only when the engine is asked for

        self._mujoco: Any = mujoco
        self.model = mujoco.MjModel.from_xml_string(model_xml(scenario, headings))
        self.data = mujoco.MjData(self.model)
        self._substeps = round(scenario.control_period / scenario.world.timestep)
        self._diff = drive.has_heading
        names = scenario.robot_names
        joint = self.model.joint
        if self._diff:
            self._free = [int(self.model.jnt_qposadr[joint(f"{n}_free").id]) for n in names]
        else:
            self._slides = [(int(self.model.jnt_qposadr[joint(f"{n}_x").id]),
                             int(self.model.jnt_qposadr[joint(f"{n}_y").id])) for n in names]
        self._starts = [spec.start for spec in scenario.robots]  # a slide's qpos is from it
        self._floor = self.model.geom("floor").id
        self._touching: set[tuple[int, int]] = set()
        self.contact_events = 0
        self._half_track = 0.5 * scenario.world.track
        self._wheel = scenario.world.wheel_radius
        mujoco.mj_forward(self.model, self.data)

    def step(self, positions: Array, headings: Array | None, commands: Array,
             prey: Sequence[Point]) -> tuple[Array, Array | None]:
        """Eq. E1 (diff_drive) or the base's velocity targets, then the physics steps."""
        data, mujoco = self.data, self._mujoco
        ctrl = np.empty(2 * commands.shape[0])
        if self._diff:
            v, omega = commands[:, 0], commands[:, 1]
            ctrl[0::2] = (v - omega * self._half_track) / self._wheel
            ctrl[1::2] = (v + omega * self._half_track) / self._wheel
        else:
            ctrl[:] = commands.reshape(-1)
        data.ctrl[:] = ctrl
        for k, (x, y) in enumerate(prey):
            data.mocap_pos[k, 0], data.mocap_pos[k, 1] = x, y
        mujoco.mj_step(self.model, data, nstep=self._substeps)
        self._count_contacts()
        return self.poses()

    def _count_contacts(self) -> None:
        """Count each pair of geoms that came into contact, but a wheel or caster on the floor.

        What MuJoCo reports at the end of the control step: a body's sphere against an
        obstacle, a wall or another body's (the wheels and casters touch the floor only).
        """
        data, floor = self.data, self._floor
        touching = {(min(g1, g2), max(g1, g2))
                    for g1, g2 in zip(data.contact.geom1[:data.ncon].tolist(),
                                      data.contact.geom2[:data.ncon].tolist(), strict=True)
                    if floor not in (g1, g2)}
        self.contact_events = (self.contact_events or 0) + len(touching - self._touching)
        self._touching = touching

    def poses(self) -> tuple[Array, Array | None]:
        """Every robot's position and (diff_drive) heading, from the engine's state."""
        qpos = self.data.qpos
        if not self._diff:
            return np.array([(x0 + qpos[i], y0 + qpos[j])
                             for (i, j), (x0, y0) in zip(self._slides, self._starts, strict=True)],
                            dtype=np.float64), None
        rows, yaws = [], []
        for a in self._free:
            rows.append((qpos[a], qpos[a + 1]))
            w, x, y, z = qpos[a + 3:a + 7]
            yaws.append(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
        return (np.array(rows, dtype=np.float64),
                wrap_headings(np.array(yaws, dtype=np.float64)))


def engine_of(scenario: Scenario, headings: Array | None) -> Engine:
    """The engine ``world.engine`` names, the robots at their starts (``headings``)."""
    drive = drive_of(scenario)
    if scenario.world.engine == MUJOCO:
        return Mujoco(scenario, drive, headings)
    return Kinematic(scenario, drive)
