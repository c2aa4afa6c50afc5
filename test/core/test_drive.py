"""The diff-drive robot: the look-ahead controller (D1-D4), unicycle kinematics, headings."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfhunt_ros.core.apf import accelerated_row
from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    with_drive,
    with_hunt_overrides,
)
from wolfhunt_ros.core.coordinator import Coordinator
from wolfhunt_ros.core.drive import (
    DRIVE_MODELS,
    DiffDrive,
    Holonomic,
    drive_of,
    heading_vectors,
    integrate_unicycle,
    start_headings,
    unicycle_command,
    yaw,
    yaw_quaternions,
)
from wolfhunt_ros.core.engine import Hunt, run
from wolfhunt_ros.core.geometry import obstacle_array
from wolfhunt_ros.core.hunter import HunterBrain, command_velocity
from wolfhunt_ros.core.scenario import DRIVES, RobotSpec
from wolfhunt_ros.core.world import World

PAPER = load_scenario(default_scenario_path())
DIFF = with_drive(PAPER, "diff_drive")
OPEN = dataclasses.replace(PAPER.workspace, x_min=-100.0, y_min=-100.0, x_max=100.0,
                           y_max=100.0)
NO_LIMIT = np.array([np.inf])


def arr(*rows):
    return np.array(rows, dtype=np.float64)


def facing(*headings):
    return yaw_quaternions(np.array(headings, dtype=np.float64))


def test_d1_d2_forward_speed_is_the_projection_and_the_turn_the_side_part_over_l():
    # θ = 0, u = (1, 0.5), l = 0.2: v = 1, ω = 0.5 / 0.2 = 2.5.
    command = unicycle_command(arr([1.0, 0.5]), facing(0.0), 0.2, 100.0, NO_LIMIT)
    assert command.tolist() == [[1.0, 2.5]]
    # θ = π/2, u = (1, 0): v = cos(π/2) = 0, ω = -1 / 0.2 = -5 (turn right, toward +x).
    command = unicycle_command(arr([1.0, 0.0]), facing(math.pi / 2), 0.2, 100.0, NO_LIMIT)
    assert command[0].tolist() == pytest.approx([0.0, -5.0], abs=1e-15)
    # θ = π, u = (1, 0): the robot backs up at 1 and does not turn.
    command = unicycle_command(arr([1.0, 0.0]), facing(math.pi), 0.2, 100.0, NO_LIMIT)
    assert command[0].tolist() == pytest.approx([-1.0, 0.0], abs=1e-15)


def test_d3_a_saturated_turn_scales_the_forward_speed_with_it():
    # θ = π/4, u = (1, 0), l = 0.2: v = √2/2, ω = -(√2/2)/0.2 = -3.5355; with ω_max = 1
    # both scale by 1/3.5355 = 0.28284: v = 0.2, ω = -1.
    command = unicycle_command(arr([1.0, 0.0]), facing(math.pi / 4), 0.2, 1.0, NO_LIMIT)
    assert command[0].tolist() == pytest.approx([0.2, -1.0])


def test_d4_the_speed_limit_caps_the_forward_speed_and_not_the_turn():
    # θ = 0, u = (±2, 0.4): v = ±2, ω = 2; a limit of 0.5 leaves v = ±0.5, ω = 2.
    command = unicycle_command(arr([2.0, 0.4], [-2.0, 0.4]), facing(0.0, 0.0), 0.2, 100.0,
                               np.array([0.5, 0.5]))
    assert command.tolist() == [[0.5, 2.0], [-0.5, 2.0]]


unit = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False)
angle = st.floats(min_value=-math.pi, max_value=math.pi, allow_nan=False)


@given(unit, unit, angle, st.floats(min_value=0.05, max_value=1.0))
def test_the_look_ahead_point_moves_at_the_apf_velocity(ux, uy, theta, look_ahead):
    """Olfati-Saber's identity: ṗ = R(θ) diag(1, l) (v, ω) = u when nothing saturates."""
    v, omega = unicycle_command(arr([ux, uy]), facing(theta), look_ahead, 1e9, NO_LIMIT)[0]
    px = v * math.cos(theta) - look_ahead * omega * math.sin(theta)
    py = v * math.sin(theta) + look_ahead * omega * math.cos(theta)
    assert (px, py) == pytest.approx((ux, uy), abs=1e-12)


def test_a_quarter_circle_is_integrated_exactly():
    # v = 1, ω = π/2 for 1 s from (5, 5) facing +x: a quarter of a circle of radius 2/π,
    # ending at (5 + 2/π, 5 + 2/π) facing +y.
    moved, headings = integrate_unicycle(arr([5.0, 5.0]), np.array([0.0]),
                                         arr([1.0, math.pi / 2]), 1.0, OPEN, 0.2)
    assert moved[0].tolist() == pytest.approx([5.0 + 2.0 / math.pi, 5.0 + 2.0 / math.pi])
    assert headings.tolist() == pytest.approx([math.pi / 2])


def test_straight_steps_walls_and_the_wrapped_heading():
    # ω = 0: 2 units/s for 0.1 s along θ = π/2 is 0.2 up. A step through the wall at
    # x = 20 stops at the body's edge, 19.8. A heading turned past π comes back at -π.
    moved, headings = integrate_unicycle(arr([5.0, 5.0], [19.7, 5.0], [1.0, 1.0]),
                                         np.array([math.pi / 2, 0.0, 3.0]),
                                         arr([2.0, 0.0], [2.0, 0.0], [0.0, 2.0]), 0.1,
                                         PAPER.workspace, 0.2)
    assert moved[0].tolist() == pytest.approx([5.0, 5.2])
    assert moved[1].tolist() == [19.8, 5.0]
    assert headings.tolist() == pytest.approx([math.pi / 2, 0.0, 3.2 - 2.0 * math.pi])


def test_the_yaw_quaternion_and_back():
    # θ = π/2: (z, w) = (sin π/4, cos π/4); its heading vector is (0, 1).
    (z, w), = facing(math.pi / 2).tolist()
    assert (z, w) == (math.sin(math.pi / 4), math.cos(math.pi / 4))
    cos, sin = heading_vectors(np.array([[z, w]]))
    assert (cos[0], sin[0]) == pytest.approx((0.0, 1.0))
    headings = [-math.pi + 1e-9, -2.0, 0.0, 1.0, math.pi]
    assert yaw(facing(*headings)) == pytest.approx(headings, abs=1e-15)
    assert yaw(-facing(1.0)) == pytest.approx([1.0])  # q and -q: one rotation


def test_commands_as_twists():
    assert Holonomic().twist_fields((1.5, -0.5)) == (1.5, -0.5, 0.0)
    assert DiffDrive().twist_fields((1.5, -0.5)) == (1.5, 0.0, -0.5)
    assert Holonomic().command_from_twist(1.5, -0.5, 9.0) == (1.5, -0.5)
    assert DiffDrive().command_from_twist(1.5, 9.0, -0.5) == (1.5, -0.5)


def test_each_drive_is_looked_up_by_its_name_and_knows_its_heading():
    assert sorted(DRIVE_MODELS) == sorted(DRIVES)
    assert isinstance(drive_of(DIFF), DiffDrive) and drive_of(DIFF).has_heading
    assert isinstance(drive_of(PAPER), Holonomic) and not drive_of(PAPER).has_heading
    assert Holonomic().start_headings(PAPER) is None
    assert DiffDrive().start_headings(DIFF).tolist() == start_headings(DIFF).tolist()
    with pytest.raises(ValueError, match="needs its orientation"):
        DiffDrive().command(np.zeros((1, 2)), np.ones(1), None, DIFF.robot)


def test_start_headings_face_the_nearest_prey_unless_given():
    robots = (RobotSpec("a", (1.0, 1.0)), RobotSpec("b", (5.0, 5.0), heading=4.0),
              RobotSpec("c", (9.0, 1.0)), RobotSpec("d", (9.0, 9.0)))
    scenario = dataclasses.replace(
        DIFF, robots=robots,
        target=dataclasses.replace(DIFF.target, starts=((1.0, 3.0), (9.0, 9.0))))
    # a: prey 0 straight up; b: its own 4 rad wrapped to 4 - 2π; c: prey 1 straight up
    # (prey 0 is farther); d: on prey 1, facing 0.
    assert start_headings(scenario).tolist() == pytest.approx(
        [math.pi / 2, 4.0 - 2.0 * math.pi, math.pi / 2, 0.0])


@settings(max_examples=100)
@given(st.lists(st.tuples(st.floats(0.0, 20.0), st.floats(0.0, 20.0), angle, angle,
                          st.floats(0.0, 20.0), st.floats(0.0, 20.0)),
                min_size=1, max_size=10))
def test_each_diff_drive_row_is_computed_as_if_alone(rows):
    """A hunter computing its own command gets the headless loop's bits (issue 15)."""
    positions = np.array([r[:2] for r in rows])
    orientations = facing(*[r[2] for r in rows])
    targets = np.array([r[4:] for r in rows])
    obstacles = obstacle_array(DIFF.obstacles)
    indices = np.arange(len(rows))
    together = command_velocity(DIFF, positions, targets, indices, positions, obstacles,
                                orientations)
    for i in range(len(rows)):
        alone = command_velocity(DIFF, positions[i:i + 1], targets[i:i + 1], indices[i:i + 1],
                                 positions, obstacles, orientations[i:i + 1])
        assert alone.tobytes() == together[i:i + 1].tobytes()


def test_the_brain_commands_what_the_headless_loop_integrates():
    brain = HunterBrain(DIFF, "robot_2", 0)
    positions = np.array([r.start for r in DIFF.robots])
    orientations = yaw_quaternions(start_headings(DIFF))
    brain.decision = None  # no roles yet: hold where it stands
    command = command_velocity(DIFF, positions[1:2], positions[1:2], np.array([1]), positions,
                               obstacle_array(DIFF.obstacles), orientations[1:2])
    assert brain.velocity(positions, orientations) == tuple(command[0].tolist())
    with pytest.raises(ValueError, match="needs its orientation"):
        brain.velocity(positions)


corner = st.floats(min_value=0.2, max_value=4.0, allow_nan=False)


@settings(max_examples=200)
@given(st.lists(st.tuples(corner, corner, angle), min_size=1, max_size=12),
       st.floats(0.0, 20.0), st.floats(0.0, 20.0))
def test_a_robot_that_cannot_move_sideways_never_touches_anything(starts, vx, vy):
    """The clearance guard holds for diff-drive robots: no obstacle, no other body.

    Up to 12 robots with any headings, from any valid start in a 4 x 4 corner of the paper
    scene (bodies clear of each other and inside the walls), 30 steps toward one virtual
    target anywhere, which may lie behind an obstacle.
    """
    obstacles = obstacle_array(DIFF.obstacles)
    radius = DIFF.robot.radius
    kept = [s for i, s in enumerate(starts)
            if all(math.dist(s[:2], q[:2]) > 2 * radius for q in starts[:i])]
    positions = np.array([s[:2] for s in kept])
    headings = np.array([s[2] for s in kept])
    targets = np.tile([vx, vy], (len(kept), 1))
    pairs = np.triu_indices(len(kept), k=1)
    for _ in range(30):
        commands = command_velocity(DIFF, positions, targets, np.arange(len(kept)), positions,
                                    obstacles, yaw_quaternions(headings))
        positions, headings = integrate_unicycle(positions, headings, commands,
                                                 DIFF.control_period, DIFF.workspace, radius)
        centre = np.sqrt(((positions[:, None, :] - obstacles[None, :, :2]) ** 2).sum(axis=2))
        assert (centre > obstacles[None, :, 2] + radius).all()
        gaps = np.sqrt(((positions[:, None, :] - positions[None, :, :]) ** 2).sum(axis=2))
        assert (gaps[pairs] > 2 * radius).all()


def test_a_diff_drive_robot_squeezed_between_two_obstacles_does_not_overshoot():
    """The holonomic guard's own case (test_apf), facing either obstacle or away."""
    obstacles = obstacle_array(DIFF.obstacles)
    for heading in (0.0, math.pi / 2, -math.pi / 2, math.pi):
        positions, headings = arr([8.0, 13.0]), np.array([heading])
        for _ in range(30):
            commands = command_velocity(DIFF, positions, arr([0.0, 0.0]), np.array([0]),
                                        positions, obstacles, yaw_quaternions(headings))
            positions, headings = integrate_unicycle(positions, headings, commands, 0.1,
                                                     DIFF.workspace, 0.2)
            gaps = np.sqrt(((positions[0] - obstacles[:, :2]) ** 2).sum(axis=1))
            assert (gaps - obstacles[:, 2] > 0.2).all()


@given(st.lists(st.floats(min_value=-10.0, max_value=10.0, allow_nan=False), min_size=1,
                max_size=16))
def test_a_single_pose_gives_the_bits_of_a_whole_state(headings):
    """What a node computes from one pose message equals the headless loop's, bit for bit."""
    together = yaw_quaternions(np.array(headings))
    back = yaw(together)
    for i, heading in enumerate(headings):
        alone = yaw_quaternions(np.array([heading]))
        assert alone.tobytes() == together[i:i + 1].tobytes()
        assert yaw(alone) == [back[i]]


def graph_like_run(scenario, seed):
    """The hunt as the node graph runs it, without ROS: each hunter alone, Twists between.

    Each hunter sees every pose as a message carries it (position, orientation (z, w)),
    computes its own command with its own brain, and sends the three Twist fields the
    drive uses; the world takes each robot's command back from its Twist.
    """
    trace = []
    hunt = Hunt(scenario, seed, trace.append)
    world = hunt.world
    coordinator = Coordinator(scenario)
    brains = [HunterBrain(scenario, name, seed) for name in world.names]
    drive = drive_of(scenario)
    while True:
        packs = coordinator.assign_packs(world.names, world.positions, world.targets,
                                         [c is None for c in world.caught])
        decisions = {b.name: b.decide(world.iteration, world.positions, world.target,
                                      packs.roles[0]) for b in brains}
        if hunt.decide(decisions, packs):
            return trace, hunt.summary()
        for k in range(scenario.steps_per_iteration):
            # the poses as messages carry them: plain floats, the orientation as (z, w)
            positions = np.array(world.positions.tolist())
            orientations = (None if world.orientations is None
                            else np.array(world.orientations.tolist()))
            # as a hunter node: it steers from the step's state, but at a decision state
            seen = None if k == 0 else (tuple(world.target), world.step)
            twists = [drive.twist_fields(b.velocity(positions, orientations, seen))
                      for b in brains]
            hunt.control_step(np.array([drive.command_from_twist(*t) for t in twists]))


@pytest.mark.parametrize("drive", ["holonomic", "diff_drive"])
@pytest.mark.parametrize(("strategy", "prey"), [("paper", "random"), ("encircle", "random"),
                                                ("encircle", "maxmin"),
                                                ("voronoi", "voronoi")])
def test_hunters_alone_with_twists_reproduce_the_headless_hunt_bit_for_bit(drive, strategy,
                                                                          prey):
    scenario = dataclasses.replace(
        with_drive(with_hunt_overrides(PAPER, strategy, prey, 1.0), drive), max_iterations=30)
    expected = run(scenario, 2)
    trace, summary = graph_like_run(scenario, 2)
    assert trace == expected.trace
    assert summary == expected.summary


def test_every_command_is_taken_within_the_robots_limits():
    robot = PAPER.robot  # v_max 2 units/s, ω_max 10 rad/s, a_max 20 units/s² (2 per step)
    rest = np.zeros((3, 2))
    commands = arr([30.0, 40.0], [1.2, 1.6], [2.0 * (1 + 1e-12), 0.0])
    limited, saturated = Holonomic().limit(commands, robot, rest, 0.1)
    assert limited.tolist() == [[1.2, 1.6], [1.2, 1.6], [2.0 * (1 + 1e-12), 0.0]]
    assert saturated == [True, False, False]  # rounding past v_max is no saturation
    within = arr([1.0, 0.5])
    assert Holonomic().limit(within, robot, rest[:1], 0.1)[0] is within  # the very array
    limited, saturated = DiffDrive().limit(arr([5.0, -20.0], [-3.0, 4.0], [1.0, 9.0]), robot,
                                           rest, 0.1)
    assert limited.tolist() == [[2.0, -10.0], [-2.0, 4.0], [1.0, 9.0]]
    assert saturated == [True, True, False]


def test_d5_the_world_takes_a_velocity_change_of_at_most_a_max_dt():
    robot = PAPER.robot  # a_max·dt = 20 x 0.1 = 2 units/s per step
    previous = arr([2.0, 0.0], [2.0, 0.0], [2.0, 0.0])
    # (-2, 0) from (2, 0): a change of 4, cut to 2 along it: (0, 0). (0, 2): a change of
    # (-2, 2), |.| = 2√2, scaled by 1/√2: (2 - √2, √2). (1, 1): a change of √2, taken.
    limited, saturated = Holonomic().limit(arr([-2.0, 0.0], [0.0, 2.0], [1.0, 1.0]), robot,
                                           previous, 0.1)
    assert limited.ravel().tolist() == pytest.approx(
        [0.0, 0.0, 2.0 - math.sqrt(2.0), math.sqrt(2.0), 1.0, 1.0], abs=1e-15)
    assert saturated == [True, True, False]
    # diff_drive: v from 2 to -2 is cut to 2 - 2 = 0; the turn rate is not (no ω limit here).
    limited, saturated = DiffDrive().limit(arr([-2.0, 3.0], [0.5, -3.0]), robot,
                                           arr([2.0, 0.0], [2.0, 0.0]), 0.1)
    assert limited.tolist() == [[0.0, 3.0], [0.5, -3.0]]
    assert saturated == [True, False]


def test_d5_d6_the_controller_plans_within_the_acceleration_and_the_guard():
    robot = PAPER.robot
    # accelerated_row: (3, 4) from rest with a change of at most 2.5: half of it, (1.5, 2).
    assert accelerated_row(3.0, 4.0, 0.0, 0.0, 2.5) == (1.5, 2.0)
    # A force (-10, 0) under the guard's cap 0.5 from (2, 0): saturated to (-0.5, 0), a
    # change of 2.5 cut to 2: (0, 0), within the cap.
    command = Holonomic().command(arr([-10.0, 0.0]), np.array([0.5]), None, robot,
                                  arr([2.0, 0.0]), 2.0)
    assert command.tolist() == [[0.0, 0.0]]
    # A change of at most 0.5 (a_max·dt < v_max) from (2, 0) toward a stop gets (1.5, 0):
    # beyond the cap 1, so D6 takes it down to (1, 0): the guard wins.
    command = Holonomic().command(arr([0.0, 0.0]), np.array([1.0]), None, robot,
                                  arr([2.0, 0.0]), 0.5)
    assert command.tolist() == [[1.0, 0.0]]
    # diff_drive facing +x: u = (-2, 0) asks v = -2; from v⁻ = 2 with a change of at most 2,
    # v = 0 (D5); ω = 0.
    command = DiffDrive().command(arr([-2.0, 0.0]), np.array([2.0]), facing(0.0), robot,
                                  arr([2.0, 0.0]), 2.0)
    assert command.tolist() == [[0.0, 0.0]]


def test_the_world_counts_the_commands_it_saturated_per_robot():
    world = World(PAPER, 0)
    fast = np.zeros((len(PAPER.robots), 2))
    fast[1] = (0.0, 50.0)
    world.apply_velocities(fast)
    assert world.saturated == [0, 1, 0, 0] and world.last_saturated == ("robot_2",)
    assert world.commands[1].tolist() == [0.0, 2.0]  # what the odometry's twist reports
    assert world.positions[1].tolist() == pytest.approx(
        [PAPER.robots[1].start[0], PAPER.robots[1].start[1] + 0.2])  # v_max x dt, not 5
