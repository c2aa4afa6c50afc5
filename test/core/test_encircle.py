"""The encircle strategy: lead targets, slots, assignment, the stalking and closing rings."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wolfhunt_ros.core.apf import attractive_force, saturate
from wolfhunt_ros.core.assignment import (
    FULL_ASSIGNMENT_MAX,
    attraction_travel,
    bottleneck_assignment,
    lead_target,
)
from wolfhunt_ros.core.config import (
    ConfigError,
    default_scenario_path,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
)
from wolfhunt_ros.core.encircle import CLOSE_STEP, RELEASE_EXTRA, STALK_RADIUS, RingPlanner
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.geometry import widest_gap
from wolfhunt_ros.core.hunter import HunterBrain, follow
from wolfhunt_ros.core.prey import PREY_MODELS
from wolfhunt_ros.core.scenario import Obstacle, PreyParams, TargetSpec
from wolfhunt_ros.core.wsa import Role, RoleState


@pytest.fixture(scope="module")
def paper():
    return dataclasses.replace(load_scenario(default_scenario_path()), strategy="encircle")


@pytest.fixture(scope="module")
def open_field(paper):
    """The paper's scene without obstacles, the prey at the centre."""
    return dataclasses.replace(paper, obstacles=(), target=TargetSpec(((10.0, 10.0),), 1.0))


def evasive(scenario, ratio=1.0, motion="evasive"):
    return dataclasses.replace(scenario, prey=PreyParams(motion=motion, speed_ratio=ratio))


def rushing(scenario):
    """A planner that has already decided to close in at once."""
    planner = RingPlanner(scenario)
    planner.rush = True
    return planner


def test_attraction_travel_of_eq_11_by_hand():
    # ξ = 1.5, v_max = 2, dt = 0.1, 10 steps. From 1.0 every step is unsaturated
    # (ξ·d < v_max) and keeps 1 - 0.15 = 0.85 of the distance: 1 - 0.85^10 = 0.803125.
    assert attraction_travel(1.0, 1.5, 2.0, 0.1, 10) == pytest.approx(1 - 0.85 ** 10)
    # From 2.0: four saturated steps of 0.2 (2.0, 1.8, 1.6, 1.4 ≥ 4/3) leave 1.2, then six
    # unsaturated ones leave 1.2 x 0.85^6 = 0.452585: the travel is 1.547415.
    assert attraction_travel(2.0, 1.5, 2.0, 0.1, 10) == pytest.approx(2.0 - 1.2 * 0.85 ** 6)
    # From 5.0 every step is saturated: 10 x 0.2 = 2.0.
    assert attraction_travel(5.0, 1.5, 2.0, 0.1, 10) == pytest.approx(2.0)


def _drive(scenario, start, virtual_target):
    """One decision period of eq. 11's saturated attraction alone (no repulsion)."""
    q = np.array([start], dtype=np.float64)
    vt = np.array([virtual_target], dtype=np.float64)
    for _ in range(scenario.steps_per_iteration):
        v = saturate(attractive_force(q, vt, scenario.apf.attraction), scenario.robot.max_speed)
        q = q + v * scenario.control_period
    return (float(q[0, 0]), float(q[0, 1]))


@pytest.mark.parametrize("goal", [(10.5, 10.0), (11.2, 11.2), (10.0, 8.2)])
def test_lead_target_brings_the_robot_to_its_goal_in_one_period(paper, goal):
    start = (10.0, 10.0)
    vt = lead_target(start, goal, paper)
    # The led target is beyond the goal, on the same line.
    assert math.dist(start, vt) > math.dist(start, goal)
    cross = ((goal[0] - start[0]) * (vt[1] - start[1])
             - (goal[1] - start[1]) * (vt[0] - start[0]))
    assert cross == pytest.approx(0.0, abs=1e-9)
    assert _drive(paper, start, vt) == pytest.approx(goal, abs=1e-9)


def test_lead_target_beyond_reach_runs_at_top_speed(paper):
    end = _drive(paper, (2.0, 2.0), lead_target((2.0, 2.0), (10.0, 2.0), paper))
    assert end == pytest.approx((4.0, 2.0), abs=1e-9)  # v_max x 1 s toward the goal
    assert lead_target((3.0, 4.0), (3.0, 4.0), paper) == (3.0, 4.0)


def test_widest_gap_by_hand():
    # Robots east, north and west of the origin: the gap from west to east through the
    # south is π wide, its middle due south.
    gap, middle = widest_gap((0.0, 0.0), np.array([[1.0, 0.0], [0.0, 2.0], [-3.0, 0.0]]))
    assert gap == pytest.approx(math.pi)
    assert middle == pytest.approx(-math.pi / 2)


def test_bottleneck_assignment_minimises_the_longest_travel():
    # Identity: longest 4 (sum of squares 17); swapped: longest 3 (18). The bottleneck
    # assignment swaps, though the identity has the smaller sum.
    assert bottleneck_assignment(np.array([[1.0, 3.0], [3.0, 4.0]])) == (1, 0)
    # Equal longest travels: the smaller sum of squares wins (1 + 4 against 4 + 4).
    assert bottleneck_assignment(np.array([[1.0, 2.0], [2.0, 2.0]])) == (0, 1)


def test_large_packs_take_the_best_cyclic_shift():
    n = FULL_ASSIGNMENT_MAX + 2
    cost = np.random.default_rng(3).uniform(0.0, 10.0, (n, n))
    perm = bottleneck_assignment(cost)
    # Brute force over the n cyclic shifts: the longest cost, then the sum of squares.
    shifts = [tuple((i + k) % n for i in range(n)) for k in range(n)]
    best = min(shifts, key=lambda p: (max(cost[i, p[i]] for i in range(n)),
                                      sum(cost[i, p[i]] ** 2 for i in range(n))))
    assert perm == best


def test_a_closing_ring_is_even_and_its_widest_gap_comes_first(open_field):
    planner = rushing(open_field)
    positions = np.array([[14.0, 10.0], [10.0, 14.0], [6.0, 10.0], [9.0, 13.0]])
    ring = planner.plan(["a", "b", "c", "d"], positions, (10.0, 10.0))
    assert ring.centre == (10.0, 10.0)
    assert ring.radius == pytest.approx(0.6 * open_field.capture.radius)
    assert ring.escape == pytest.approx(-math.pi / 2)  # nobody south of the prey
    assert sorted(s.index for s in ring.slots.values()) == [0, 1, 2, 3]
    for slot in ring.slots.values():
        assert math.dist(slot.point, ring.centre) == pytest.approx(ring.radius)
        assert slot.angle == pytest.approx(
            math.remainder(ring.escape + 2 * math.pi * slot.index / 4, 2 * math.pi))
    # Each robot takes the slot nearest its side: a (east) gets the east slot, etc.
    east = min(ring.slots.values(), key=lambda s: abs(s.angle))
    assert ring.slots["a"] == east


def test_the_assignment_holds_while_it_is_nearly_as_good(open_field):
    # Slots 0 at (11, 10) and 1 at (9, 10); a had slot 0, b slot 1.
    slots = np.array([[11.0, 10.0], [9.0, 10.0]])
    planner = RingPlanner(open_field)
    planner._assignment = {"a": 0, "b": 1}
    # a at (9.9, 10), b at (10, 10): keeping costs 1.1 (a) and 1.0 (b), the swap 0.9 and
    # 1.0; it shortens the longest travel by 0.1 < KEEP_MARGIN: kept.
    near = np.array([[9.9, 10.0], [10.0, 10.0]])
    assert planner._assign(["a", "b"], near, (10.0, 10.0), slots) == [0, 1]
    fresh = RingPlanner(open_field)
    assert fresh._assign(["a", "b"], near, (10.0, 10.0), slots) == [1, 0]
    # a at (9, 10.2), b at (11.1, 10): keeping costs 2.01 and 2.1, the swap 0.2 and 0.1;
    # it shortens the longest travel by 1.9: swapped.
    far = np.array([[9.0, 10.2], [11.1, 10.0]])
    assert planner._assign(["a", "b"], far, (10.0, 10.0), slots) == [1, 0]


def test_blocked_slots_are_moved_off_walls_and_obstacles(paper):
    scenario = dataclasses.replace(paper, obstacles=(Obstacle((1.5, 3.0), 0.5),))
    planner = rushing(scenario)
    positions = np.array([[5.0, 5.0], [2.0, 6.0], [5.0, 1.0], [3.0, 3.0]])
    ring = planner.plan(["a", "b", "c", "d"], positions, (0.5, 2.0))
    for slot in ring.slots.values():
        assert planner.free(slot.point)


def test_the_ring_starts_at_the_stalk_radius(open_field):
    planner = RingPlanner(open_field)
    far = np.array([[18.0, 10.0], [10.0, 18.0], [2.0, 10.0], [10.0, 2.0]])
    ring = planner.plan(["a", "b", "c", "d"], far, (10.0, 10.0))
    assert ring.radius == STALK_RADIUS
    for slot in ring.slots.values():
        assert math.dist(slot.point, (10.0, 10.0)) == pytest.approx(STALK_RADIUS)


def test_a_hunter_goes_around_the_preys_sight_not_across_it(open_field):
    scenario = evasive(open_field)
    planner = RingPlanner(scenario)
    # b, west of the prey, has its slot in the east: it goes around at the stalk radius.
    east = (10.0 + planner.stalk_radius, 10.0)
    goal = planner.orbit(np.array([10.0 - planner.stalk_radius, 10.0]), np.array(east),
                         (10.0, 10.0), planner.stalk_radius)
    assert math.dist((float(goal[0]), float(goal[1])), (10.0, 10.0)) == \
        pytest.approx(planner.stalk_radius)
    assert float(goal[1]) != pytest.approx(10.0)


def test_a_prey_flush_on_a_wall_is_released(open_field):
    # 0.1 from the wall, nearer than a body's radius (0.2): no hull of robots can hold
    # it; the ring waits beyond the stalk radius.
    planner = RingPlanner(open_field)
    positions = np.array([[3.0, 10.0], [4.0, 12.0], [4.0, 8.0], [6.0, 10.0]])
    ring = planner.plan(["a", "b", "c", "d"], positions, (0.1, 10.0))
    assert ring.radius == pytest.approx(STALK_RADIUS + RELEASE_EXTRA)
    assert ring.centre == (0.1, 10.0)


def test_detour_passes_beside_an_obstacle_in_the_way(paper):
    scenario = dataclasses.replace(paper, obstacles=(Obstacle((10.0, 10.2), 1.0),))
    planner = RingPlanner(scenario)
    waypoint = planner.detour(np.array([6.0, 10.0]), np.array([14.0, 10.0]))
    # The way passes south of the centre: the waypoint is south of it, clear of it.
    assert float(waypoint[1]) < 10.2
    assert math.dist((float(waypoint[0]), float(waypoint[1])), (10.0, 10.2)) == \
        pytest.approx(1.0 + 0.2 + 0.5)
    clear = planner.detour(np.array([6.0, 5.0]), np.array([14.0, 5.0]))
    assert tuple(clear) == (14.0, 5.0)


def test_encircle_needs_three_hunters(paper):
    data = scenario_to_dict(paper)
    data["robots"] = data["robots"][:2]
    with pytest.raises(ConfigError) as error:
        scenario_from_dict(data)
    assert error.value.field_path == "robots"


@pytest.mark.parametrize(("seed", "motion"), [(0, "evasive"), (1, "evasive"),
                                             (2, "maxmin"), (3, "voronoi")])
def test_hunts_of_a_prey_that_flees_are_safe_and_deterministic(paper, seed, motion):
    base = evasive(paper, 1.0, motion)
    scenario = random_scenario(seed, (4, 6), (6, 10), base=dataclasses.replace(
        base, max_iterations=60))
    first = run(scenario, seed)
    assert first.summary["collisions"] == 0
    assert first.summary["min_obstacle_clearance"] > 0.0
    assert run(scenario, seed).trace == first.trace


def test_each_pack_gets_its_own_ring(paper):
    scenario = random_scenario(5, 6, 4, base=paper, n_prey=2)
    result = run(scenario)
    assert len(result.summary["prey"]) == 2
    assert result.summary["collisions"] == 0
    assert all(line["robots"][n]["behaviour"] == "encircling"
               for line in result.trace for n in scenario.robot_names)


def _around(centre, radius, degrees):
    return np.array([(centre[0] + radius * math.cos(math.radians(d)),
                      centre[1] + radius * math.sin(math.radians(d))) for d in degrees])


def test_the_ring_is_formed_when_no_gap_is_too_wide(open_field):
    planner = RingPlanner(evasive(open_field))
    # 4 hunters: the widest gap may be 1.75 x 90° = 157.5°.
    assert planner.formed(_around((10.0, 10.0), 5.0, [0, 90, 180, 270]), (10.0, 10.0), 5.7)
    assert not planner.formed(_around((10.0, 10.0), 5.0, [0, 90, 180, 200]), (10.0, 10.0),
                              5.7)
    # Everyone must be within the radius + 1.
    assert not planner.formed(_around((10.0, 10.0), 6.8, [0, 90, 180, 270]), (10.0, 10.0),
                              5.7)


def test_a_wall_covers_its_side_of_the_ring(open_field):
    planner = RingPlanner(evasive(open_field))
    # Nobody east of the centre: a 180° gap, not formed in the open...
    hunters = [90, 180, 200, 270]
    assert not planner.formed(_around((10.0, 10.0), 5.0, hunters), (10.0, 10.0), 5.7)
    # ...but the east wall, 4.5 from the centre (at least WALL_COVER, inside the ring),
    # covers 0°: the widest gap is then 90°.
    assert planner.formed(_around((15.5, 10.0), 5.0, hunters), (15.5, 10.0), 5.7)


def test_slot_0_stands_beside_a_prey_too_near_the_wall_to_get_behind(open_field):
    planner = RingPlanner(evasive(open_field))
    # Prey 0.6 from the west wall: on the escape bearing (west) a robot would need
    # 0.6 - r >= 0.25 (radius 0.2 + clearance 0.05), so r <= 0.35 < 0.5: none. Turned by
    # +π/3 (bearing 240°) it needs 0.6 - r/2 >= 0.25, r <= 0.7: the first free radius of
    # the search from the ring radius down is its last, 0.5.
    point = planner._herd_point((0.6, 10.0), planner.stalk_radius, math.pi)
    assert point is not None
    assert math.dist(point, (0.6, 10.0)) == pytest.approx(0.5)
    assert math.degrees(math.atan2(point[1] - 10.0, point[0] - 0.6)) % 360 == \
        pytest.approx(240.0)


def test_hunters_already_around_the_prey_start_the_ring_where_they_are(open_field):
    planner = RingPlanner(evasive(open_field))
    # Four hunters 3 from the prey, evenly around it: formed at 3, so the ring starts at
    # 3 - CLOSE_STEP, not at the stalk radius.
    ring = planner.plan(["a", "b", "c", "d"], _around((10.0, 10.0), 3.0, [45, 135, 225, 315]),
                        (10.0, 10.0))
    assert ring.radius == pytest.approx(3.0 - CLOSE_STEP)


def test_the_centre_leads_by_half_the_move_before_last(open_field):
    planner = RingPlanner(open_field)
    hunters = _around((10.0, 10.0), 6.0, [0, 90, 180, 270])
    assert planner.observe((10.0, 10.0), hunters) == (10.0, 10.0)
    assert planner.observe((11.0, 10.0), hunters) == (11.0, 10.0)
    # Moves: (10, 10) -> (11, 10), then -> (10, 10.5): the centre is (10, 10.5) + (0.5, 0).
    assert planner.observe((10.0, 10.5), hunters) == pytest.approx((10.5, 10.5))


def test_a_prey_fleeing_hunters_the_stalk_keeps_away_makes_the_ring_close_in(open_field):
    planner = RingPlanner(open_field)
    hunters = _around((10.0, 10.0), 6.0, [0, 90, 180, 270])
    planner.plan(["a", "b", "c", "d"], hunters, (10.0, 10.0))
    # A move of 1.4 (below 0.75 x the reach of 2): not a run.
    planner.plan(["a", "b", "c", "d"], hunters, (11.4, 10.0))
    assert not planner.rush
    # A run of 1.6 while every hunter is at least 6 - 1.4 = 4.6 from where it was: 4.6 is
    # within UNSEEN (5.2), so it may have fled them: still stalking.
    planner.plan(["a", "b", "c", "d"], hunters, (11.4, 11.6))
    assert not planner.rush
    # The hunters 6.5 from (11.4, 11.6), more than 5.2, and it ran 1.6 again: it flees
    # hunters the stalk keeps away.
    away = _around((11.4, 11.6), 6.5, [0, 90, 180, 270])
    ring = planner.plan(["a", "b", "c", "d"], away, (11.4, 13.2))
    assert planner.rush
    assert ring.radius == pytest.approx(0.6 * open_field.capture.radius)
    assert ring.centre == (11.4, 13.2)


def test_a_prey_running_while_the_ring_stalks_makes_it_close_in(open_field):
    # Runs of 1.6 with hunters 3 away, all on one side (the ring is not formed, it keeps
    # the stalk radius): the fourth in a row decides.
    planner = RingPlanner(open_field)
    names = ["a", "b", "c", "d"]
    prey = (5.0, 10.0)
    for k in range(5):
        hunters = _around(prey, 3.0, [0, 30, 60, 90])
        planner.plan(names, hunters, prey)
        assert planner.rush == (k == 4)
        prey = (prey[0] + 1.6, prey[1])


def test_the_planner_uses_no_prey_model(paper):
    # Given the same observations, the plans and the hunters' steering are the same
    # whatever the scenario says of the prey.
    trace = run(evasive(paper, 1.0, "voronoi"), 0).trace[:12]
    names = list(paper.robot_names)
    results = []
    for motion in PREY_MODELS:
        for ratio, sight in ((0.5, 2.0), (1.2, 9.0)):
            scenario = dataclasses.replace(
                paper, prey=PreyParams(motion=motion, speed_ratio=ratio, flee_distance=sight))
            planner = RingPlanner(scenario)
            brain = HunterBrain(scenario, names[0], 0)
            plans = []
            for line in trace:
                positions = np.array([line["robots"][n]["position"] for n in names])
                ring = planner.plan(names, positions, tuple(line["target"]))
                roles = RoleState(names[0], dict.fromkeys(names, Role.FOLLOWER), ring)
                brain.decide(line["iteration"], positions, tuple(line["target"]), roles)
                step = line["iteration"] * paper.steps_per_iteration + 3
                plans.append((ring, brain.steer(positions, (1.0, 2.0), step)))
            results.append(plans)
    assert all(plans == results[0] for plans in results)


def test_following_the_prey_by_hand():
    # Decided with the virtual target (5, 5) when the prey was at (1, 1); 0.3 s later it
    # is at (1.6, 1): moved (0.6, 0), mean velocity (2, 0). With ξ = 1.5 the target moves
    # by 0.6 and leads by 2 / 1.5 = 4/3: (5 + 0.6 + 4/3, 5).
    assert follow((5.0, 5.0), (1.0, 1.0), (1.6, 1.0), 0.3, 1.5) == pytest.approx(
        (5.0 + 0.6 + 4.0 / 3.0, 5.0))
    assert follow((5.0, 5.0), (1.0, 1.0), (1.6, 1.0), 0.0, 1.5) == (5.6, 5.0)
    # A robot at its goal, the goal moving at the prey's velocity: eq. 11 carries it at
    # that velocity, ξ (q_vt - q) = ξ (Δ + v/ξ) - ξ Δ = v (from 0.3 s on, q = goal + Δ).
    goal, v = np.array([5.0, 5.0]), np.array([2.0, 0.0])
    q = goal + v * 0.3
    vt = np.array(follow((5.0, 5.0), (1.0, 1.0), (1.6, 1.0), 0.3, 1.5))
    assert attractive_force(q[None, :], vt[None, :], 1.5)[0] == pytest.approx(v)


def test_a_prey_that_does_not_run_from_a_near_hunter_makes_the_ring_close_in(open_field):
    planner = RingPlanner(open_field)
    names = ["a", "b", "c", "d"]
    hunters = _around((10.0, 10.0), 6.0, [0, 90, 180]).tolist() + [[12.0, 10.0]]
    planner.plan(names, np.array(hunters), (10.0, 10.0))
    # A hunter stood 2 from it (within UNSEEN - reach = 3.2) and it moved 1.0: it does
    # not flee.
    planner.plan(names, np.array(hunters), (9.0, 10.0))
    assert planner.rush
    # The same 1.8 from a wall (within a reach, 2), where a wall may have cut a flight
    # short: no evidence.
    near_wall = RingPlanner(open_field)
    moved = np.array(hunters) - (8.2, 0.0)
    near_wall.plan(names, moved, (1.8, 10.0))
    near_wall.plan(names, moved, (0.8, 10.0))
    assert not near_wall.rush
