"""The ``hull`` strategy: eqs. H1-H6 against values worked out by hand, and its promise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    with_drive,
    with_hunt_overrides,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.geometry import widest_gap
from wolfhunt_ros.core.hull import (
    RELEASE_RADIUS,
    BearingKeeper,
    capture_time_bound,
    hold_point,
    hull_spacing,
    hull_target,
    predicted_prey,
    reference_bearings,
    standoff,
)
from wolfhunt_ros.core.scenario import Workspace


def test_h1_a_prey_inside_the_hull_keeps_every_hunter_on_its_own_bearing():
    # bearings 0, π/2 and -3π/4: gaps of 90°, 135° and 135°, all below 180°
    bearings = reference_bearings((0.0, 0.0), [(1.0, 0.0), (0.0, 1.0), (-1.0, -1.0)])
    assert bearings == pytest.approx((0.0, math.pi / 2, -3 * math.pi / 4))


def test_h1_hunters_on_one_side_are_given_bearings_spread_evenly_in_their_order():
    # bearings 0 and π/2 (a gap of 270°): mean π/4, two bearings π apart around it, the
    # first counter-clockwise after the gap (the hunter at 0) on the lower one
    bearings = reference_bearings((0.0, 0.0), [(1.0, 0.0), (0.0, 1.0)])
    assert bearings == pytest.approx((-math.pi / 4, 3 * math.pi / 4))


def test_h1_three_hunters_on_one_side_are_spread_120_degrees_apart():
    # bearings 0, π/6, π/3 (mean π/6): π/6 - 2π/3, π/6, π/6 + 2π/3
    hunters = [(math.cos(a), math.sin(a)) for a in (math.pi / 6, 0.0, math.pi / 3)]
    bearings = reference_bearings((0.0, 0.0), hunters)
    assert bearings == pytest.approx((math.pi / 6, -math.pi / 2, 5 * math.pi / 6))


def test_h1b_a_hunter_behind_a_nearer_one_keeps_the_spacing_from_it():
    # Δ = 30°, r_j = 1.2: across 0.6 < 1.2, s >= 1.2 cos 30° + sqrt(1.2² - 0.6²) = 2 x 1.0392
    bearings, distances = (0.0, math.pi / 6), (1.2, 3.0)
    assert standoff(1, bearings, distances, 1.2, 1.2) == pytest.approx(2 * 1.2 * math.cos(
        math.pi / 6))
    assert standoff(0, bearings, distances, 1.2, 1.2) == 1.2  # the nearer one leads
    # a right angle apart: with a spacing of the standoff never a constraint (the bound is
    # at most the spacing); with 2.0, r_j = 1.2: 1.2 cos 90° + sqrt(4 - 1.44) = 1.6
    assert standoff(1, (0.0, math.pi / 2), distances, 1.2, 1.2) == 1.2
    assert standoff(1, (0.0, math.pi / 2), distances, 1.2, 2.0) == pytest.approx(1.6)


def test_the_spacing_is_a_body_diameter_and_the_gap_at_which_the_guard_allows_top_speed():
    paper = load_scenario(default_scenario_path())
    # 2 x 0.2 + max(0.8, 2 x 2 x 0.1 / 0.5)
    assert hull_spacing(paper, paper.apf) == pytest.approx(1.2)
    # a real-time hunter's guard (eq. S6, one step late): f = 0.25, 2 x 0.2 + 2 x 0.2 / 0.25
    late = dataclasses.replace(paper.apf, clearance_step=0.25)
    assert hull_spacing(paper, late) == pytest.approx(2.0)


def test_h2_the_prey_is_predicted_one_step_on_at_its_mean_velocity():
    assert predicted_prey((1.0, 2.0), (0.0, 0.0), 2) == (1.5, 3.0)
    assert predicted_prey((1.0, 2.0), None, 0) == (1.0, 2.0)


@pytest.mark.parametrize(("hunter", "reach", "point"), [
    ((5.0, 0.0), 0.2, (4.8, 0.0)),   # on its bearing: a full step in, s = 5 - 0.2
    ((3.0, 0.6), 1.0, (2.2, 0.0)),   # c = 3, reach² - |w|² + c² = 0.64: s = 3 - 0.8
    ((3.0, 4.0), 1.0, (3.0, 0.0)),   # the bearing out of reach: the foot, s = c = 3
    ((1.0, 0.0), 0.2, (1.2, 0.0)),   # s = 0.8 is under the standoff 1.2
])
def test_h3_the_nearest_reachable_point_of_the_bearing_not_under_the_standoff(hunter, reach,
                                                                               point):
    assert hold_point(hunter, (0.0, 0.0), 0.0, reach, 1.2) == pytest.approx(point)


def test_h4_the_virtual_target_makes_the_attraction_the_step_velocity():
    # (g - q) / Δt = (2, 0); q_vt = q + (0.2, 0) / (1.5 x 0.1), and 1.5 (q_vt - q) = (2, 0)
    target = hull_target((1.0, 1.0), (1.2, 1.0), 1.5, 0.1)
    assert target == pytest.approx((1.0 + 0.2 / 0.15, 1.0))
    assert 1.5 * (target[0] - 1.0) == pytest.approx(2.0)


def test_h5_the_bound_of_a_slower_prey_and_none_at_equal_speed():
    hunters = [(12.0, 0.0), (0.0, 5.0), (-4.0, -4.0)]
    # (12 - 2) / ((1 - 0.8) x 2) + 1 = 26 s
    assert capture_time_bound((0.0, 0.0), hunters, 0.8, 2.0, 2.0, 1.0) == pytest.approx(26.0)
    assert capture_time_bound((0.0, 0.0), hunters, 1.0, 2.0, 2.0, 1.0) == math.inf


OPEN = Workspace(-100.0, 100.0, -100.0, 100.0)
"""Walls no test prey comes near."""


def test_h6_a_prey_flush_on_a_wall_is_released_then_held_from_a_fresh_view():
    keeper = BearingKeeper(0.2, 1.2, 1.2, Workspace(0.0, 20.0, 0.0, 20.0), 0.3)
    # The prey 0.1 from the wall y = 0 (a robot's radius is 0.3): flush. The hunters on one
    # side, symmetric about x = 10: H1 spreads the bearings around their mean, π/2, and the
    # middle hunter holds π/2. Not at its standoff (1.2, s = 3.9 - 0.2 = 3.7) but at the
    # release radius: s = 8.2, the goal (10, 0.1 + 8.2), away from the prey.
    flushed = [(15.0, 5.0), (10.0, 4.0), (5.0, 5.0)]
    assert RELEASE_RADIUS == pytest.approx(8.2)
    assert keeper.goal((0, 1, 2), 1, flushed, (10.0, 0.1), 0) == pytest.approx((10.0, 8.3))
    # Hunter 0 holds π/2 - 2π/3 = -π/6, into the wall: its goal is on that bearing, beyond
    # the wall, and the world stops it at the wall. Seen again with hunter 2 moved, the
    # step keeps its bearings (a step counts once).
    goal = keeper.goal((0, 1, 2), 0, flushed, (10.0, 0.1), 0)
    assert math.atan2(goal[1] - 0.1, goal[0] - 10.0) == pytest.approx(-math.pi / 6)
    moved = [(15.0, 5.0), (10.0, 4.0), (3.0, 6.0)]
    again = keeper.goal((0, 1, 2), 0, moved, (10.0, 0.1), 0)
    assert math.atan2(again[1] - 0.1, again[0] - 10.0) == pytest.approx(-math.pi / 6)
    # The next step, still flushed: the bearings follow its view. H1 on the moved hunters
    # puts the middle one on their mean bearing, now off π/2, still at the release radius
    # (it is the nearest hunter, so H1b does not raise its standoff).
    mean = (math.atan2(4.9, 5.0) + math.pi / 2 + math.atan2(5.9, -7.0)) / 3.0
    assert abs(mean - math.pi / 2) > 0.02
    assert keeper.goal((0, 1, 2), 1, moved, (10.0, 0.1), 1) == pytest.approx(
        (10.0 + 8.2 * math.cos(mean), 0.1 + 8.2 * math.sin(mean)))
    # Off the wall (0.9 more), and now inside the hunters' hull: every bearing is taken
    # afresh from this view, each hunter's own (H1). Hunter 0 holds atan2(-0.5, 4), not
    # the -π/6 it was released on; from the prey predicted at (10, 1.9) (H2, a velocity
    # of 0.9 a step) the bearing is out of its reach: the foot of the perpendicular, s = c.
    hunters = [(14.0, 0.5), (10.0, 4.0), (6.0, 0.5)]
    bearing = math.atan2(-0.5, 4.0)
    c = (14.0 - 10.0) * math.cos(bearing) + (0.5 - 1.9) * math.sin(bearing)
    expected = (10.0 + c * math.cos(bearing), 1.9 + c * math.sin(bearing))
    assert keeper.goal((0, 1, 2), 0, hunters, (10.0, 1.0), 2) == pytest.approx(expected)
    # Held from then on: a later view of the prey elsewhere changes its bearing no more.
    later = keeper.goal((0, 1, 2), 0, hunters, (11.0, 1.5), 3)
    assert math.atan2(later[1] - 2.0, later[0] - 12.0) == pytest.approx(bearing)


def test_hull_releases_a_prey_that_hides_in_a_corner_and_catches_it():
    # maxmin at the hunters' speed runs to a corner of the paper's scene, where no hull of
    # robots holds it; held against it, it was never caught (eq. H6's reason).
    paper = load_scenario(default_scenario_path())
    scenario = with_hunt_overrides(paper, "hull", "maxmin", 1.0)
    summary = run(scenario, 0).summary
    assert summary["captured"]
    assert summary["collisions"] == 0


def test_a_step_seen_again_changes_nothing_and_a_new_pack_starts_afresh():
    keeper = BearingKeeper(0.2, 1.2, 1.2, OPEN, 0.3)
    hunters = [(5.0, 0.0), (-5.0, 1.0), (-5.0, -1.0)]
    assert keeper.goal((0, 1, 2), 0, hunters, (0.0, 0.0), 0) == pytest.approx((4.8, 0.0))
    # the prey moved (0, 0.1): predicted at (0, 0.2), the hunter holds bearing 0 there
    # (w = (5, -0.2), c = 5, no slack left: s = 5)
    assert keeper.goal((0, 1, 2), 0, hunters, (0.0, 0.1), 1) == pytest.approx((5.0, 0.2))
    assert keeper.goal((0, 1, 2), 0, hunters, (0.0, 0.1), 1) == pytest.approx((5.0, 0.2))
    # a step before the last (a clock set back): the velocity is forgotten, the bearing kept
    # (w = (5, -0.1), c = 5, reach² - |w|² + c² = 0.03: s = 5 - sqrt(0.03))
    assert keeper.goal((0, 1, 2), 0, hunters, (0.0, 0.1), 0) == pytest.approx(
        (5.0 - math.sqrt(0.03), 0.1))
    # another pack: its own bearing from this view, no velocity yet, a full step in
    w = np.array([5.0, -0.1])
    expected = np.array([0.0, 0.1]) + (np.linalg.norm(w) - 0.2) * w / np.linalg.norm(w)
    assert keeper.goal((0, 1, 3), 0, hunters, (0.0, 0.1), 2) == pytest.approx(tuple(expected))


@pytest.mark.parametrize("heading", [0.0, 1.0, 2.5, -2.0])
def test_a_prey_at_constant_velocity_never_leaves_the_ring_and_is_caught_in_time(heading):
    # The proof's setting in discrete time: four hunters that step to their eq. H3 point
    # (no APF), a prey at 0.8 x their speed on a straight line; the bearings hold, the prey
    # stays inside, and every hunter is within the capture radius before the bound.
    speed, dt, ratio, radius = 2.0, 0.1, 0.8, 2.0
    hunters = np.array([(9.0, 1.0), (-2.0, 7.0), (-6.0, -5.0), (3.0, -11.0)])
    prey = np.zeros(2)
    velocity = ratio * speed * np.array([math.cos(heading), math.sin(heading)])
    keepers = [BearingKeeper(speed * dt, 0.6 * radius, 1.2, OPEN, 0.3) for _ in hunters]
    held = reference_bearings((0.0, 0.0), [tuple(h) for h in hunters])
    bound = capture_time_bound((0.0, 0.0), [tuple(h) for h in hunters], ratio, speed, radius,
                               dt)
    for step in range(int(bound / dt) + 1):
        views = [tuple(map(float, h)) for h in hunters]
        goals = [k.goal((0, 1, 2, 3), i, views, (float(prey[0]), float(prey[1])), step)
                 for i, k in enumerate(keepers)]
        for i, goal in enumerate(goals):
            move = np.array(goal) - hunters[i]
            hunters[i] += move * min(1.0, speed * dt / max(float(np.linalg.norm(move)), 1e-12))
        prey = prey + velocity * dt
        assert widest_gap((float(prey[0]), float(prey[1])), hunters)[0] < math.pi
        if step >= 10:  # the bearings lost at the first step, before the prey's velocity
            # was known, are won back within a second, and then held
            seen = np.arctan2(hunters[:, 1] - prey[1], hunters[:, 0] - prey[0])
            assert seen == pytest.approx(np.array(held), abs=1e-9)
        if np.all(np.linalg.norm(hunters - prey, axis=1) <= radius):
            return
    pytest.fail("not every hunter within the capture radius by the bound")


@pytest.mark.parametrize("drive", ["holonomic", "diff_drive"])
def test_hull_catches_the_papers_prey_on_its_scene_without_contact(drive):
    paper = with_drive(load_scenario(default_scenario_path()), drive)
    scenario = dataclasses.replace(with_hunt_overrides(paper, "hull", None, None),
                                   max_iterations=60)
    summary = run(scenario, 0).summary
    assert summary["captured"]
    assert summary["collisions"] == 0
