"""The evasive prey: flight from the hunters' APF, obstacles, walls, random walk when safe."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wolfhunt_ros.core.config import (
    Obstacle,
    PreyParams,
    default_scenario_path,
    load_scenario,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.world import EvasivePrey, RandomWalkPrey


@pytest.fixture(scope="module")
def open_field():
    """The paper's scenario without obstacles; evasive prey at 0.8 x v_max (1.6 units/s)."""
    paper = load_scenario(default_scenario_path())
    return dataclasses.replace(paper, obstacles=(),
                               prey=PreyParams(motion="evasive", speed_ratio=0.8))


def test_flight_is_the_khatib_repulsion_of_the_hunters(open_field):
    # Hunter at (12, 10), prey at (10, 10): d = 2 - 0.2 (robot radius) = 1.8 < ρ = 5;
    # (1/1.8 - 1/5) / 1.8² = 0.355556 / 3.24 = 0.109739, pointing from the hunter (-x).
    prey = EvasivePrey(open_field, 0)
    force = prey.flight((10.0, 10.0), np.array([[12.0, 10.0]]))
    assert force[0] == pytest.approx(-0.109739, abs=1e-6)
    assert force[1] == 0.0
    # Two hunters at equal distance (12, 10) and (10, 12): the sum points along (-1, -1).
    both = prey.flight((10.0, 10.0), np.array([[12.0, 10.0], [10.0, 12.0]]))
    assert both[0] == pytest.approx(both[1]) and both[0] < 0.0


def test_prey_flees_a_step_of_speed_ratio_times_v_max(open_field):
    # 0.8 x 2 units/s x 1 s = 1.6 units straight away from the hunter: (8.4, 10).
    prey = EvasivePrey(open_field, 0)
    assert prey.step((10.0, 10.0), np.array([[12.0, 10.0]])) == pytest.approx((8.4, 10.0))


def test_blocked_flight_turns_counter_clockwise_first(open_field):
    # An obstacle of radius 0.5 at (8.4, 10) covers the straight step. Heading π + π/8:
    # (10 + 1.6 cos(9π/8), 10 + 1.6 sin(9π/8)) = (10 - 1.478207, 10 - 0.612293), which
    # is 0.624 > 0.5 from the obstacle's centre: free.
    scenario = dataclasses.replace(open_field, obstacles=(Obstacle((8.4, 10.0), 0.5),))
    new = EvasivePrey(scenario, 0).step((10.0, 10.0), np.array([[12.0, 10.0]]))
    assert new == pytest.approx((8.521793, 9.387707), abs=1e-6)
    assert math.dist(new, (8.4, 10.0)) > 0.5


def test_walls_clip_the_flight(open_field):
    # Prey at (0.5, 10) fleeing west by 1.6: x = -1.1 is clipped to the wall, x = 0.
    prey = EvasivePrey(open_field, 0)
    assert prey.step((0.5, 10.0), np.array([[2.0, 10.0]])) == (0.0, 10.0)


def test_prey_boxed_in_stays_put(open_field):
    # Obstacles all around (radius 1.5 at distance 1.6 in eight directions): no heading
    # within ±π/2 of the flight is free.
    ring = tuple(Obstacle((10.0 + 1.6 * math.cos(a), 10.0 + 1.6 * math.sin(a)), 1.0)
                 for a in np.linspace(0, 2 * math.pi, 16, endpoint=False))
    scenario = dataclasses.replace(open_field, obstacles=ring)
    assert EvasivePrey(scenario, 0).step((10.0, 10.0), np.array([[12.0, 10.0]])) == (10.0, 10.0)


def test_with_no_hunter_near_it_walks_like_the_paper_prey(open_field):
    # The hunter's body is 5.3 - 0.2 = 5.1 from the prey, beyond ρ = 5: no repulsion.
    assert EvasivePrey(open_field, 3).flight((10.0, 10.0), np.array([[15.3, 10.0]])) == (
        0.0, 0.0)
    # A hunter in the far corner: the prey, starting at (3, 3), takes the paper's steps.
    evasive, walker = EvasivePrey(open_field, 3), RandomWalkPrey(open_field, 3)
    far = np.array([[19.8, 19.8]])
    p = q = (3.0, 3.0)
    for _ in range(5):
        p, q = evasive.step(p, far), walker.step(q)
        assert p == q


def test_an_evasive_run_differs_from_a_random_one_and_is_deterministic(open_field):
    random_prey = dataclasses.replace(open_field, prey=PreyParams())
    evasive = run(open_field, 2)
    assert evasive.trace == run(open_field, 2).trace
    assert evasive.trace != run(random_prey, 2).trace
