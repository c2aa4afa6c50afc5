"""The sections of a faithful world: its engine (``world``) and what the team senses.

Beyond the paper, whose robots are points that take any command at once and know every
pose exactly: :class:`EngineParams` chooses the world's engine and describes the MuJoCo
engine's rigid bodies (:mod:`~wolfhunt_ros.core.physics`), :class:`SensingParams` the
noise, delay and loss of the poses the team is given (:mod:`~wolfhunt_ros.core.sensing`).
The scenario (:mod:`~wolfhunt_ros.core.scenario`) holds them as its ``world`` and
``sensing`` sections.
"""

from __future__ import annotations

from dataclasses import dataclass

from .schema import NON_NEGATIVE, POSITIVE, Bound, param

KINEMATIC = "kinematic"


MUJOCO = "mujoco"


ENGINES = (KINEMATIC, MUJOCO)
"""The world's engines of ``world.engine`` (:mod:`~wolfhunt_ros.core.physics`)."""


@dataclass(frozen=True)
class EngineParams:
    """The world's engine, and the rigid bodies of the MuJoCo one (the ``world`` section).

    The bodies' defaults are a TurtleBot3 Burger's, scaled to the scene by its body: a
    radius of 0.105 m is ``robot.radius`` 0.2 units, so a metre is 1.9 units.
    """

    engine: str = param(
        KINEMATIC,
        choices=ENGINES,
        description="kinematic: each robot moves as its drive's equations say (the paper's "
        "point robots; diff_drive an exact unicycle); mujoco: each robot is a rigid body "
        "with mass in the MuJoCo physics engine, driven through force-limited actuators "
        "(diff_drive: two wheels with friction on the floor and a caster; holonomic: a "
        "planar base), colliding with the obstacles, the walls and the other robots; on "
        "mujoco the hunters' clearance guard also counts the control steps a body slides on "
        "past its command, from its mass, grip and force limits (docs/physics.md)",
        why="the paper's model, and the fastest",
    )
    timestep: float = param(
        0.005,
        unit="s",
        bound=POSITIVE,
        description="mujoco: the physics step; the control period must be a whole number "
        "of them",
        why="20 steps per control step; at 0.01 s the force-limited servos overshoot (a "
        "holonomic base covered 0.6 units for 0.5)",
    )
    mass: float = param(
        1.0,
        unit="kg",
        bound=POSITIVE,
        description="mujoco: a robot's mass (its body; each wheel adds 5%)",
        why="a TurtleBot3 Burger's, 1 kg",
    )
    wheel_radius: float = param(
        0.063,
        unit="units",
        bound=POSITIVE,
        description="mujoco, diff_drive: the driven wheels' radius",
        why="a TurtleBot3 Burger's 0.033 m at 1.9 units/m",
    )
    track: float = param(
        0.305,
        unit="units",
        bound=POSITIVE,
        description="mujoco, diff_drive: the distance between the two driven wheels; below "
        "2 x robot.radius",
        why="a TurtleBot3 Burger's 0.160 m at 1.9 units/m",
    )
    wheel_torque: float = param(
        1.26,
        unit="kg units^2/s^2",
        bound=POSITIVE,
        description="mujoco, diff_drive: the largest torque of each wheel's motor",
        why="both wheels together give twice the force robot.max_accel asks of the mass: "
        "mass x max_accel x wheel_radius each",
    )
    base_force: float = param(
        40.0,
        unit="kg units/s^2",
        bound=POSITIVE,
        description="mujoco, holonomic: the largest force of the base's actuator along "
        "each axis",
        why="twice the force robot.max_accel asks of the mass",
    )
    friction: float = param(
        1.2,
        unit="-",
        bound=POSITIVE,
        description="mujoco: sliding friction coefficient between the wheels and the floor",
        why="rubber on a hard floor; traction enough for robot.max_accel under gravity",
    )
    gravity: float = param(
        18.7,
        unit="units/s^2",
        bound=POSITIVE,
        description="mujoco: the acceleration of gravity, which presses the wheels on the "
        "floor",
        why="9.81 m/s^2 at 1.9 units/m",
    )


@dataclass(frozen=True)
class SensingParams:
    """What the team sees of the world: the poses it is sent, noisy, late and lost.

    Beyond the paper, whose robots know every pose exactly and at once. The world applies
    them to every pose it publishes (the robots' and the prey's), the headless loop to what
    its hunters and coordinator see (:mod:`~wolfhunt_ros.core.sensing`); the trace, the
    capture and the contacts stay the truth's. All zero (the default): the paper's exact
    poses.
    """

    pose_noise: float = param(
        0.0,
        symbol="σ_p",
        unit="units",
        bound=NON_NEGATIVE,
        description="standard deviation of the Gaussian noise on each coordinate of a "
        "published position (the result is kept inside the workspace)",
        why="the paper's exact poses",
    )
    yaw_noise: float = param(
        0.0,
        symbol="σ_θ",
        unit="rad",
        bound=NON_NEGATIVE,
        description="diff_drive: standard deviation of the Gaussian noise on a published "
        "heading (refused with holonomic robots, which publish none)",
        why="the paper's exact poses",
    )
    pose_delay: float = param(
        0.0,
        unit="s",
        bound=NON_NEGATIVE,
        description="age of a pose when it is published: the world sends the state of "
        "this long ago, rounded up to whole control steps (it publishes once per step)",
        why="the paper's poses, known at once",
    )
    pose_drop: float = param(
        0.0,
        unit="-",
        bound=Bound(0.0, 1.0, high_open=True),
        description="probability that a published pose is lost (each robot's and prey's, "
        "each step, independently); a receiver keeps the last one it got",
        why="the paper's poses, never lost",
    )
