"""World: capture detection, the prey's random walk, physics and metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.world import (
    Metrics,
    RandomWalkPrey,
    check_capture,
    in_obstacle,
    integrate,
    obstacle_array,
)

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
    moved = integrate(np.array([[19.9, 5.0]]), np.array([[2.0, 1.0]]), 0.1,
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
