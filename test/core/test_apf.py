"""Artificial potential field: eqs. 9-19 against hand-worked values, and safety."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfhunt_ros.core import apf
from wolfhunt_ros.core.apf import (
    apf_field,
    apf_velocity,
    attractive_force,
    repulsion_magnitude,
    repulsive_force,
    saturate,
    speed_limit,
)
from wolfhunt_ros.core.config import load_scenario
from wolfhunt_ros.core.drive import integrate_holonomic
from wolfhunt_ros.core.geometry import obstacle_array
from wolfhunt_ros.core.scenario import ApfParams

NO_ROBOTS = np.zeros((0, 2))


def arr(*rows):
    return np.array(rows, dtype=np.float64)


def test_eq11_attraction_is_minus_xi_times_offset():
    force = attractive_force(arr([1.0, 2.0]), arr([4.0, -2.0]), 1.5)
    assert force.tolist() == [[4.5, -6.0]]


def test_eq13_16_repulsion_magnitude_by_hand():
    # K = 2, ρ = 1, d = 0.5: 2·(2 - 1)/0.25 = 8.
    assert repulsion_magnitude(0.5, 1.0, 2.0) == 8.0


def test_repulsion_is_zero_at_and_beyond_the_influence_distance():
    assert [repulsion_magnitude(d, 1.0, 2.0) for d in (1.0, 1.5, 30.0)] == [0.0] * 3


def test_obstacle_repulsion_points_away_and_uses_surface_distance():
    params = ApfParams(repulsion=2.0, obstacle_influence=1.0)
    # Obstacle at the origin, radius 1, robot radius 0.5, robot at (0, 2): clearance 0.5.
    force = repulsive_force(arr([0.0, 2.0]), np.array([0]), arr([0.0, 2.0]),
                            arr([0.0, 0.0, 1.0]), params, 0.5)
    assert force[0, 0] == 0.0
    assert force[0, 1] == pytest.approx(8.0)  # straight up, away from the obstacle
    # Robot at (-2, 0): the push is along -x.
    force = repulsive_force(arr([-2.0, 0.0]), np.array([0]), arr([-2.0, 0.0]),
                            arr([0.0, 0.0, 1.0]), params, 0.5)
    assert force[0, 0] == pytest.approx(-8.0)
    assert force[0, 1] == pytest.approx(0.0, abs=1e-15)


def test_robot_repulsion_skips_itself_and_pushes_apart():
    params = ApfParams(repulsion=1.0, robot_influence=1.0)
    robots = arr([0.0, 0.0], [0.9, 0.0])
    # Body radius 0.2: body gap 0.5 → 1·(2 - 1)/0.25 = 4 each, opposite directions.
    force = repulsive_force(robots, np.array([0, 1]), robots, np.zeros((0, 3)), params, 0.2)
    assert force[0].tolist() == pytest.approx([-4.0, 0.0])
    assert force[1].tolist() == pytest.approx([4.0, 0.0])


def test_eq19_total_force_is_the_sum_over_sources():
    params = ApfParams(repulsion=1.0, obstacle_influence=1.0)
    # Two obstacles symmetric about the robot cancel out.
    obstacles = arr([-1.5, 0.0, 1.0], [1.5, 0.0, 1.0])
    force = repulsive_force(arr([0.0, 0.0]), np.array([0]), arr([0.0, 0.0]), obstacles,
                            params, 0.0)
    assert force[0].tolist() == pytest.approx([0.0, 0.0])


def test_saturation_keeps_direction_and_caps_speed():
    v = saturate(arr([3.0, 4.0], [0.3, 0.4], [0.0, 0.0]), 2.0)
    assert v[0].tolist() == pytest.approx([1.2, 1.6])
    assert v[1].tolist() == [0.3, 0.4]
    assert v[2].tolist() == [0.0, 0.0]


coords = st.floats(min_value=0.0, max_value=20.0, allow_nan=False)


@given(st.lists(st.tuples(coords, coords, coords, coords), min_size=1, max_size=12))
def test_each_row_is_computed_as_if_alone(rows):
    """A hunter computing its own row gets the simulator's value bit for bit."""
    scenario = load_scenario_paper()
    positions = np.array([r[:2] for r in rows])
    targets = np.array([r[2:] for r in rows])
    obstacles = obstacle_array(scenario.obstacles)
    together = apf_velocity(positions, targets, np.arange(len(rows)), positions, obstacles,
                            scenario.apf, 0.2, 2.0, 0.1)
    for i in range(len(rows)):
        alone = apf_velocity(positions[i:i + 1], targets[i:i + 1], np.array([i]), positions,
                             obstacles, scenario.apf, 0.2, 2.0, 0.1)
        assert alone.tobytes() == together[i:i + 1].tobytes()


#: Coordinates in a crowded corner, often on a few shared values: sources within reach,
#: robots on each other and on obstacles' centres.
near = st.one_of(st.sampled_from([0.0, 1.0, 2.5]), st.floats(min_value=0.0, max_value=5.0))


@settings(max_examples=300)
@given(st.lists(st.tuples(near, near, near, near), min_size=1, max_size=10),
       st.lists(st.tuples(near, near, st.floats(min_value=0.1, max_value=1.0)), max_size=8))
def test_the_python_and_the_array_pairs_give_the_same_bits(rows, obstacle_rows):
    """Few (row, source) pairs are worked in Python floats, many as arrays: same bits."""
    params = ApfParams(repulsion=1.0, obstacle_influence=1.5, robot_influence=1.0)
    positions = np.array([r[:2] for r in rows])
    targets = np.array([r[2:] for r in rows])
    obstacles = np.array(obstacle_rows, dtype=np.float64).reshape(-1, 3)
    me = np.arange(len(rows))

    def computed() -> list[bytes]:
        force, limit = apf_field(positions, targets, me, positions, obstacles, params, 0.2,
                                 2.0, 0.1)
        return [force.tobytes(), limit.tobytes(),
                repulsive_force(positions, me, positions, obstacles, params, 0.2).tobytes(),
                speed_limit(positions, me, positions, obstacles, 0.2, 2.0, 0.5, 0.1).tobytes()]

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(apf, "PYTHON_PAIRS", 10**9)
        in_python = computed()
        patch.setattr(apf, "PYTHON_PAIRS", -1)
        as_arrays = computed()
    assert in_python == as_arrays


def load_scenario_paper():
    from wolfhunt_ros.core.config import default_scenario_path

    return load_scenario(default_scenario_path())


@settings(max_examples=300)
@given(st.lists(st.tuples(coords, coords), min_size=1, max_size=4), coords, coords)
def test_a_robot_never_ends_a_control_step_inside_an_obstacle(starts, vx, vy):
    """No body ever overlaps an obstacle after a control step.

    From any valid start (clear of obstacles and of each other), 30 APF steps toward any
    virtual target.
    """
    scenario = load_scenario_paper()
    obstacles = obstacle_array(scenario.obstacles)
    radius = scenario.robot.radius
    positions = np.array(starts)
    clear = [
        all(math.dist(p, o[:2]) > o[2] + radius for o in obstacles) for p in positions
    ]
    positions = positions[clear]
    separated = [all(math.dist(p, q) > 2 * radius for q in positions[:i]) for i, p in
                 enumerate(positions)]
    positions = positions[separated]
    if positions.shape[0] == 0:
        return
    for moved in apf_steps(scenario, positions, (vx, vy)):
        centre_distance = np.sqrt(((moved[:, None, :] - obstacles[None, :, :2]) ** 2)
                                  .sum(axis=2))
        assert (centre_distance > obstacles[None, :, 2] + radius).all()


def apf_steps(scenario, positions, target, steps=30):
    """The robots' positions after each of ``steps`` APF control steps toward ``target``."""
    obstacles = obstacle_array(scenario.obstacles)
    targets = np.tile(target, (positions.shape[0], 1))
    for _ in range(steps):
        v = apf_velocity(positions, targets, np.arange(len(positions)), positions, obstacles,
                         scenario.apf, scenario.robot.radius, scenario.robot.max_speed,
                         scenario.control_period)
        positions = integrate_holonomic(positions, v, scenario.control_period, scenario.workspace,
                                        scenario.robot.radius)
        yield positions


def test_coincident_robots_are_pushed_apart():
    params = ApfParams(repulsion=1.0, robot_influence=1.0)
    robots = arr([5.0, 5.0], [5.0, 5.0])
    force = repulsive_force(robots, np.array([0, 1]), robots, np.zeros((0, 3)), params, 0.2)
    assert force[0, 0] < 0.0 < force[1, 0]


def test_speed_limit_caps_a_step_at_half_the_clearance():
    # Robot body 0.1 from an obstacle's surface, dt 0.1, fraction 0.5: 0.5 * 0.1 / 0.1.
    positions = arr([0.0, 1.3], [0.0, 9.0], [0.0, 0.9])
    cap = speed_limit(positions, np.array([0, 1, 2]), NO_ROBOTS, arr([0.0, 0.0, 1.0]), 0.2,
                      2.0, 0.5, 0.1)
    assert cap[0] == pytest.approx(0.5)
    assert cap[1] == 2.0  # far away: v_max
    assert cap[2] == 2.0  # in contact: not capped, the repulsion pushes it out


def test_speed_limit_caps_a_step_at_a_quarter_of_the_gap_to_another_robot():
    # Bodies of radius 0.2 at centres 0.6 apart: gap 0.2. Both may move, each 0.5 x 0.2 / 2
    # = 0.05 per step of 0.1 s: 0.5 units/s. The third robot, 9.6 away, is not capped;
    # the first two ignore it, and each ignores itself.
    robots = arr([0.0, 0.0], [0.6, 0.0], [0.0, 10.0])
    cap = speed_limit(robots, np.array([0, 1, 2]), robots, np.zeros((0, 3)), 0.2, 2.0, 0.5,
                      0.1)
    assert cap.tolist() == pytest.approx([0.5, 0.5, 2.0])
    # Touching robots (gap 0) leave each other to the repulsion, not to the cap.
    touching = arr([0.0, 0.0], [0.4, 0.0])
    assert speed_limit(touching, np.array([0, 1]), touching, np.zeros((0, 3)), 0.2, 2.0, 0.5,
                       0.1).tolist() == [2.0, 2.0]


def test_the_tighter_of_the_obstacle_and_the_robot_cap_holds():
    # Obstacle surface 0.1 away (cap 0.5), another robot's body 0.1 away (cap 0.25).
    robots = arr([0.0, 1.3], [0.5, 1.3])
    cap = speed_limit(robots[:1], np.array([0]), robots, arr([0.0, 0.0, 1.0]), 0.2, 2.0, 0.5,
                      0.1)
    assert cap.tolist() == pytest.approx([0.25])


corner = st.floats(min_value=0.2, max_value=4.0, allow_nan=False)  # bodies inside the walls


@settings(max_examples=200)
@given(st.lists(st.tuples(corner, corner), min_size=2, max_size=12), corner, corner)
def test_robots_never_touch_each_other_after_a_control_step(starts, vx, vy):
    """No two bodies ever overlap: the guard shares every gap between the two robots.

    Up to 12 robots from any valid start in a 4 x 4 corner of the paper's workspace (bodies
    clear of each other and inside the walls), 30 APF steps of all toward one virtual
    target, the case that crowds them most. Without the robots' share of the guard, about
    a third of such crowds touch.
    """
    scenario = load_scenario_paper()
    radius = scenario.robot.radius
    positions = np.array(starts)
    positions = positions[[all(math.dist(p, q) > 2 * radius for q in positions[:i])
                           for i, p in enumerate(positions)]]
    pairs = np.triu_indices(positions.shape[0], k=1)
    for moved in apf_steps(scenario, positions, (vx, vy)):
        gaps = np.sqrt(((moved[:, None, :] - moved[None, :, :]) ** 2).sum(axis=2))
        assert (gaps[pairs] > 2 * radius).all()


def test_squeezed_between_two_obstacles_a_robot_does_not_overshoot():
    """Found by the property test below: repulsions cancel between (8, 12) and (8, 14)."""
    scenario = load_scenario_paper()
    obstacles = obstacle_array(scenario.obstacles)
    positions = arr([8.0, 13.0])
    for _ in range(30):
        v = apf_velocity(positions, arr([0.0, 0.0]), np.array([0]), positions, obstacles,
                         scenario.apf, 0.2, 2.0, 0.1)
        positions = integrate_holonomic(positions, v, 0.1, scenario.workspace, 0.2)
        gaps = np.sqrt(((positions[0] - obstacles[:, :2]) ** 2).sum(axis=1)) - obstacles[:, 2]
        assert (gaps > 0.2).all()
