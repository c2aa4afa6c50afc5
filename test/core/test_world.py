"""World: capture detection, the prey's random walk, physics and metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfhunt_ros.core import world
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.drive import integrate_holonomic
from wolfhunt_ros.core.geometry import in_obstacle, obstacle_array
from wolfhunt_ros.core.prey import RandomWalkPrey
from wolfhunt_ros.core.scenario import Obstacle, Workspace
from wolfhunt_ros.core.world import Metrics, check_capture, check_wall_capture

NAMES = ["a", "b", "c", "d"]


def ring(radius, angles_deg, centre=(0.0, 0.0)):
    return np.array([[centre[0] + radius * math.cos(math.radians(a)),
                      centre[1] + radius * math.sin(math.radians(a))] for a in angles_deg])


def test_three_robots_around_the_prey_capture_it():
    result = check_capture((0.0, 0.0), NAMES[:3], ring(1.0, [0, 120, 240]), 2.0, 3)
    assert result.captured
    assert result.encircling == ("a", "b", "c")
    assert result.largest_gap == pytest.approx(2 * math.pi / 3)


def test_three_robots_on_one_side_do_not_capture():
    result = check_capture((0.0, 0.0), NAMES[:3], ring(1.0, [0, 60, 150]), 2.0, 3)
    assert not result.captured
    assert result.largest_gap == pytest.approx(math.radians(210))


def test_prey_on_the_hull_edge_is_not_encircled():
    # Gap of exactly π: prey on the segment between two robots.
    result = check_capture((0.0, 0.0), NAMES[:3], ring(1.0, [0, 90, 180]), 2.0, 3)
    assert not result.captured


def test_robots_outside_the_radius_do_not_count():
    positions = np.vstack([ring(1.0, [0, 120]), ring(3.0, [240])])
    result = check_capture((0.0, 0.0), NAMES[:3], positions, 2.0, 3)
    assert not result.captured
    assert result.encircling == ("a", "b")


def test_min_hunters_is_honoured():
    result = check_capture((0.0, 0.0), NAMES, ring(1.0, [0, 120, 240, 300]), 2.0, 4)
    assert result.captured
    assert not check_capture((0.0, 0.0), NAMES[:3], ring(1.0, [0, 120, 240]), 2.0, 4).captured


@given(st.lists(st.floats(0, 359.99), min_size=3, max_size=8), st.floats(0.1, 1.9),
       st.floats(0, 359.99))
def test_capture_iff_no_half_plane_holds_every_robot(angles, radius, rotation):
    """Encircled exactly when no line through the prey has every robot on one side.

    Checked by brute force over the robots' own directions.
    """
    positions = ring(radius, [a + rotation for a in angles])
    result = check_capture((0.0, 0.0), [f"r{i}" for i in range(len(angles))], positions,
                           2.0, 3)
    dirs = [math.radians(a + rotation) for a in angles]

    def one_side(theta):  # all robots within [theta, theta + π]
        return all((d - theta) % (2 * math.pi) <= math.pi + 1e-12 for d in dirs)

    assert result.captured == (not any(one_side(t) for t in dirs))


def test_random_walk_stays_in_workspace_and_out_of_obstacles():
    scenario = load_scenario(default_scenario_path())
    prey = RandomWalkPrey(scenario, seed=7)
    position = (0.3, 19.8)  # near a corner, so walls get hit
    steps = []
    for _ in range(2000):
        new = prey.step(position)
        steps.append((new[0] - position[0], new[1] - position[1]))
        position = new
        assert scenario.workspace.contains(position)
        assert not in_obstacle(position, scenario.obstacles)
    # μ_d uniform in [-1, 1]: mean near 0, every step within one unit per axis.
    dx = np.array([s[0] for s in steps])
    assert np.abs(dx).max() <= 1.0 + 1e-12
    assert abs(dx.mean()) < 0.1


def test_same_seed_same_walk_and_other_seed_other_walk():
    scenario = load_scenario(default_scenario_path())

    def walk(seed):
        prey, p, out = RandomWalkPrey(scenario, seed), scenario.target.start, []
        for _ in range(20):
            p = prey.step(p)
            out.append(p)
        return out

    assert walk(3) == walk(3)
    assert walk(3) != walk(4)


def test_integration_clips_the_body_to_the_walls():
    scenario = load_scenario(default_scenario_path())
    moved = integrate_holonomic(np.array([[19.9, 5.0]]), np.array([[2.0, 1.0]]), 0.1,
                                scenario.workspace, 0.2)
    assert moved.tolist() == [[19.8, 5.1]]


def test_metrics_count_contact_events_not_steps():
    metrics = Metrics(["a", "b"], obstacle_array([]), 0.5)
    apart, touching = np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([[0.0, 0.0], [0.5, 0.0]])
    metrics.observe(apart)
    metrics.observe(touching, apart)
    metrics.observe(touching, touching)  # still the same contact
    metrics.observe(apart, touching)
    metrics.observe(touching, apart)  # a second event
    assert metrics.collisions == 2
    assert metrics.min_robot_separation == pytest.approx(-0.5)
    assert metrics.path_length == [0.0, 4.5]


@settings(max_examples=200)
@given(st.lists(st.lists(st.tuples(st.floats(0.0, 4.0), st.floats(0.0, 4.0)), min_size=3,
                         max_size=3), min_size=1, max_size=5))
def test_the_metrics_of_few_and_of_many_pairs_give_the_same_bits(states):
    """Few pairs are measured in Python floats, many as arrays: the same metrics."""
    obstacles = obstacle_array([Obstacle((1.0, 1.0), 0.5), Obstacle((3.0, 2.0), 0.3)])

    def measured() -> tuple:
        metrics = Metrics(["a", "b", "c"], obstacles, 0.3)
        previous = None
        for state in states:
            positions = np.array(state, dtype=np.float64)
            metrics.observe(positions, previous)
            previous = positions
        return (metrics.min_obstacle_clearance, metrics.min_robot_separation,
                metrics.collisions, metrics.path_length, metrics._in_contact)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(world, "PYTHON_PAIRS", 10**9)
        in_python = measured()
        patch.setattr(world, "PYTHON_PAIRS", -1)
        as_arrays = measured()
    assert in_python == as_arrays
    assert in_python[2] > 0 or not in_python[4]  # contacts, when there are, are counted


def test_the_wall_rule_is_the_papers_away_from_the_walls():
    # Far from the walls the two rules agree, configuration by configuration.
    rng = np.random.default_rng(7)
    box = Workspace(0.0, 20.0, 0.0, 20.0)
    for _ in range(300):
        positions = (10.0, 10.0) + rng.uniform(-2.2, 2.2, (int(rng.integers(3, 7)), 2))
        paper = check_capture((10.0, 10.0), [str(i) for i in range(len(positions))],
                              positions, 2.0, 3).captured
        assert check_wall_capture((10.0, 10.0), positions, 2.0, 3, box) == paper


def test_a_prey_flush_on_a_wall_is_never_inside_a_hull_but_the_wall_closes_its_side():
    box = Workspace(0.0, 20.0, 0.0, 20.0)
    names = ["a", "b", "c"]
    # Prey on the west wall; the robots' centres are at least 0.2 (a body) from it.
    # Robots north, south and east of it along the wall: all within 2, but every hull
    # lies in x >= 0.2 and the prey at x = 0 is outside it.
    around = np.array([[0.2, 11.0], [0.2, 9.0], [1.5, 10.0]])
    assert not check_capture((0.0, 10.0), names, around, 2.0, 3).captured
    # With the wall (its open arc of directions (π/2, 3π/2)), the robot north closes
    # (π/2 - 1.37, π/2 + 1.37) ∋ π/2, the one south -π/2, the one east (-π/2, π/2).
    assert check_wall_capture((0.0, 10.0), around, 2.0, 3, box)
    # All three on the north side: going south along the wall stays open.
    north = np.array([[0.2, 11.0], [0.5, 11.5], [1.5, 10.5]])
    assert not check_wall_capture((0.0, 10.0), north, 2.0, 3, box)
    # Fewer than three within the radius: no capture, walls or not.
    assert not check_wall_capture((0.0, 10.0), around[:2], 2.0, 3, box)


def test_a_wall_farther_than_the_radius_closes_nothing_and_a_near_one_a_narrow_arc():
    box = Workspace(0.0, 20.0, 0.0, 20.0)
    # Prey 1 from the west wall. Robots 1.5 away at bearings 0° and ±60° close the
    # half-circles around them, (-150°, 150°) together: the paper's rule sees the 240° gap
    # west, open. The wall, 1 away (within the radius 2), closes the directions within
    # arccos(1/2) = 60° of west, (120°, 240°): every direction is closed.
    prey = (1.0, 10.0)
    bearings = np.radians([0.0, 60.0, -60.0])
    robots = np.column_stack([prey[0] + 1.5 * np.cos(bearings),
                              prey[1] + 1.5 * np.sin(bearings)])
    assert not check_capture(prey, ["a", "b", "c"], robots, 2.0, 3).captured
    assert check_wall_capture(prey, robots, 2.0, 3, box)
    # The same robots and prey 2.5 from the wall: it is beyond the radius, west is open.
    far = robots + (1.5, 0.0)
    assert not check_wall_capture((2.5, 10.0), far, 2.0, 3, box)
