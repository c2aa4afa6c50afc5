"""The MuJoCo engine (``world.engine: mujoco``): rigid bodies that take the same commands."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wolfhunt_ros.core.config import (
    ConfigError,
    default_scenario_path,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
    with_drive,
    with_engine,
    with_fields,
    with_sensing,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.hunter import hunters_apf
from wolfhunt_ros.core.physics import Kinematic, Mujoco, engine_of, response_steps
from wolfhunt_ros.core.scenario import Obstacle, RobotSpec, TargetSpec

PAPER = load_scenario(default_scenario_path())


def alone(drive, start=(5.0, 5.0), heading=None, obstacles=()):
    """One robot (and the prey far away) on the paper's workspace, on MuJoCo."""
    scenario = dataclasses.replace(with_drive(PAPER, drive), robots=(
        RobotSpec("robot_1", start, heading if drive == "diff_drive" else None),),
        obstacles=tuple(obstacles), target=TargetSpec(((18.0, 18.0),)))
    return with_engine(scenario, "mujoco")


def drive_for(engine, steps, command, start=(5.0, 5.0), heading=None):
    positions = np.array([start])
    headings = None if heading is None else np.array([heading])
    for _ in range(steps):
        positions, headings = engine.step(positions, headings, np.array([command]),
                                          [(18.0, 18.0)])
    return positions, headings


def test_the_engine_is_the_configs():
    assert isinstance(engine_of(PAPER, None), Kinematic)
    assert isinstance(engine_of(with_engine(PAPER, "mujoco"), None), Mujoco)


def test_e1_a_diff_drive_command_becomes_the_wheels_angular_velocities():
    # v = 1, ω = 2, track b = 0.305, r = 0.063: ω_l = (1 - 2 x 0.1525) / 0.063 = 11.032,
    # ω_r = (1 + 0.305) / 0.063 = 20.714 rad/s.
    scenario = alone("diff_drive", heading=0.0)
    engine = engine_of(scenario, np.array([0.0]))
    drive_for(engine, 1, (1.0, 2.0), heading=0.0)
    assert engine.data.ctrl.tolist() == pytest.approx([0.695 / 0.063, 1.305 / 0.063])


def test_a_holonomic_base_tracks_its_velocity():
    engine = engine_of(alone("holonomic"), None)
    (x, y), = drive_for(engine, 10, (1.0, -0.5))[0].tolist()  # 1 s at (1, -0.5)
    # The base lags its target by its time constant (4 physics steps, 0.02 s).
    assert x - 5.0 == pytest.approx(1.0, rel=0.05) and y - 5.0 == pytest.approx(-0.5, rel=0.05)


def test_a_diff_drive_robot_drives_along_its_heading_and_turns_in_place():
    heading = math.pi / 2
    engine = engine_of(alone("diff_drive", heading=heading), np.array([heading]))
    # 1 s north at 1 unit/s: once up to speed (after its first steps), 0.5 units in 0.5 s.
    positions, headings = drive_for(engine, 5, (1.0, 0.0), heading=heading)
    half = positions.copy()
    positions, headings = drive_for(engine, 5, (1.0, 0.0), tuple(half[0]), float(headings[0]))
    (x, y), = positions.tolist()
    assert abs(x - 5.0) < 0.05 and y - half[0, 1] == pytest.approx(0.5, rel=0.05)
    assert headings[0] == pytest.approx(heading, abs=0.05)
    # From rest, turning at 2 rad/s: once up to speed, 1 rad in 0.5 s, on the spot.
    engine = engine_of(alone("diff_drive", heading=0.0), np.array([0.0]))
    positions, started = drive_for(engine, 5, (0.0, 2.0), heading=0.0)
    positions, turned = drive_for(engine, 5, (0.0, 2.0), heading=float(started[0]))
    assert float(turned[0] - started[0]) == pytest.approx(1.0, rel=0.1)
    assert np.linalg.norm(positions - np.array([[5.0, 5.0]])) < 0.05


@pytest.mark.parametrize("drive", ["holonomic", "diff_drive"])
def test_an_obstacle_and_a_wall_stop_a_body_driven_into_them(drive):
    obstacle = Obstacle((7.0, 5.0), 0.7)
    scenario = alone(drive, (5.0, 5.0), 0.0, [obstacle])
    engine = engine_of(scenario, np.array([0.0]) if drive == "diff_drive" else None)
    positions, _ = drive_for(engine, 30, (2.0, 0.0), heading=0.0)  # 3 s straight at it
    gap = math.dist(positions[0], obstacle.center) - obstacle.radius - scenario.robot.radius
    assert -0.02 < gap < 0.05  # held at its surface (soft contacts: a little inside)
    # MuJoCo reports it (a wheeled body pushing on bounces off and back: more than once);
    # the wheels on the floor are no contact
    assert engine.contact_events >= 1
    west = alone(drive, (1.0, 5.0), math.pi)
    engine = engine_of(west, np.array([math.pi]) if drive == "diff_drive" else None)
    command = (2.0, 0.0) if drive == "diff_drive" else (-2.0, 0.0)
    positions, _ = drive_for(engine, 20, command, (1.0, 5.0), math.pi)
    assert positions[0, 0] == pytest.approx(west.robot.radius, abs=0.03)  # at the west wall
    assert engine.contact_events >= 1


@pytest.mark.parametrize("drive", ["holonomic", "diff_drive"])
def test_one_seed_gives_one_mujoco_run_and_it_hunts(drive):
    scenario = dataclasses.replace(with_engine(with_drive(PAPER, drive), "mujoco"),
                                   max_iterations=60)
    first, second = run(scenario, 4), run(scenario, 4)
    assert first.trace == second.trace and first.summary == second.summary
    assert first.summary["captured"] and first.summary["collisions"] == 0
    assert first.summary["engine_contacts"] == 0  # nor does MuJoCo report one
    assert "engine_contacts" not in run(with_drive(PAPER, drive), 4).summary
    assert first.trace != run(with_drive(PAPER, drive), 4).trace  # the bodies have inertia


@pytest.mark.parametrize(("key", "value", "words"), [
    ("engine", "bullet", "kinematic, mujoco"), ("timestep", 0.03, "whole steps"),
    ("track", 0.4, "outside the body"), ("wheel_radius", 0.2, "not below"),
    ("mass", 0.0, "(0, inf)")])
def test_bad_world_values_are_named(key, value, words):
    data = scenario_to_dict(PAPER)
    data["world"] = {key: value}
    with pytest.raises(ConfigError) as error:
        scenario_from_dict(data)
    assert f"world.{key}" in str(error.value) and words in str(error.value)


def test_a_wheeled_body_brakes_no_faster_than_its_grip_allows():
    # From 2 units/s, a stop command: the kinematic robot stops at once; the body slides
    # at least v^2 / (2 mu g) = 4 / (2 x 1.2 x 18.7) = 0.089 units on (its grip's limit).
    heading = math.pi / 2
    scenario = alone("diff_drive", heading=heading)
    engine = engine_of(scenario, np.array([heading]))
    positions, headings = drive_for(engine, 8, (2.0, 0.0), heading=heading)
    moving = positions.copy()
    positions, _ = drive_for(engine, 10, (0.0, 0.0), tuple(moving[0]), float(headings[0]))
    world = scenario.world
    slide = float(positions[0, 1] - moving[0, 1])
    assert 4.0 / (2.0 * world.friction * world.gravity) <= slide < 0.2


@pytest.mark.parametrize("drive, world, steps", [
    # diff_drive: a_b = min(mu g, 2 tau / (r m)) = min(1.2 x 18.7, 2 x 1.26 / (0.063 x 1.1))
    # = min(22.44, 36.36) = 22.44; v_max / (2 a_b dt) = 2 / (2 x 22.44 x 0.1) = 0.446 -> 1.
    ("diff_drive", {}, 1),
    # a grip of 0.4: a_b = 7.48, 2 / 1.496 = 1.337 -> 2.
    ("diff_drive", {"world.friction": 0.4}, 2),
    # a torque of 0.33: a_b = 2 x 0.33 / (0.063 x 1.1) = 9.524 (the wheels' mass counts; on
    # the body's alone, 10.48 and 0.955 -> 1), 2 / 1.905 = 1.05 -> 2.
    ("diff_drive", {"world.wheel_torque": 0.33}, 2),
    # holonomic: a_b = F / m = 40, 2 / 8 = 0.25 -> 1; a force of 5: 2 / (2 x 5 x 0.1) = 2.
    ("holonomic", {}, 1),
    ("holonomic", {"world.base_force": 5.0}, 2),
])
def test_e2_a_body_of_mass_answers_late_by_whole_steps(drive, world, steps):
    scenario = with_fields(with_engine(with_drive(PAPER, drive), "mujoco"), world)
    assert response_steps(scenario) == steps
    assert response_steps(with_engine(scenario, "kinematic")) == 0


def test_the_guard_counts_the_bodys_steps_with_the_poses_age():
    # Eq. S6 with E2: f / (1 + s + lag + k); f = 0.5, k = 1 on the default body.
    bodies = with_engine(with_drive(PAPER, "diff_drive"), "mujoco")
    assert hunters_apf(bodies).clearance_step == 0.5 / 2
    late = with_sensing(bodies, {"pose_delay": 0.1})  # s = 1
    assert hunters_apf(late, lag=1).clearance_step == 0.5 / 4
    assert hunters_apf(with_engine(late, "kinematic"), lag=1).clearance_step == 0.5 / 3
