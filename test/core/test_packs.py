"""Several prey: allocation of the hunters, one encirclement per prey, end of the hunt."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml

from wolfhunt_ros.core.config import (
    ConfigError,
    default_scenario_path,
    scenario_from_dict,
    scenario_to_dict,
)
from wolfhunt_ros.core.coordinator import Coordinator
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.packs import allocate
from wolfhunt_ros.core.world import World


def test_each_hunter_goes_to_the_prey_near_it():
    # Three robots around (2, 2), three around (18, 18).
    names = [f"r{i}" for i in range(6)]
    positions = [(1.0, 2.0), (17.0, 18.0), (3.0, 2.0), (18.0, 17.0), (2.0, 3.0), (19.0, 18.0)]
    allocation = allocate(names, positions, [(2.0, 2.0), (18.0, 18.0)], [True, True])
    assert allocation == {"r0": 0, "r1": 1, "r2": 0, "r3": 1, "r4": 0, "r5": 1}


def test_quotas_balance_the_packs():
    # Seven robots on a line at x = 1..7, all nearer prey 0 at (0, 0) than prey 1 at
    # (20, 0). Quotas: ⌊7/2⌋ = 3, plus one for the first prey: 4 and 3. The nearest pairs
    # are r0-prey0 (1), r1 (2), r2 (3), r3 (4): prey 0 is full; r4..r6 go to prey 1.
    names = [f"r{i}" for i in range(7)]
    positions = [(float(i + 1), 0.0) for i in range(7)]
    allocation = allocate(names, positions, [(0.0, 0.0), (20.0, 0.0)], [True, True])
    assert [allocation[n] for n in names] == [0, 0, 0, 0, 1, 1, 1]


def test_caught_prey_get_no_hunters_and_ties_go_to_the_first_listed():
    names = ["a", "b", "c"]
    positions = [(0.0, 1.0), (0.0, -1.0), (1.0, 0.0)]  # all 1 from prey 1 at the origin
    assert allocate(names, positions, [(5.0, 5.0), (0.0, 0.0)], [False, True]) == {
        "a": 1, "b": 1, "c": 1}
    # Equal distance to two prey: the prey listed first.
    assert allocate(["a"], [(0.0, 0.0)], [(1.0, 0.0), (-1.0, 0.0)], [True, True]) == {"a": 0}


def test_allocation_holds_until_a_prey_is_caught():
    scenario = two_prey_scenario()
    coordinator = Coordinator(scenario)
    names = scenario.robot_names
    start = np.array([r.start for r in scenario.robots])
    first = coordinator.assign_packs(names, start, [(2.0, 2.0), (18.0, 18.0)], [True, True])
    # Every robot moved next to the other prey: the allocation still holds.
    swapped = coordinator.assign_packs(names, start[::-1].copy(), [(2.0, 2.0), (18.0, 18.0)],
                                       [True, True])
    assert swapped.prey_of == first.prey_of
    caught = coordinator.assign_packs(names, start, [(2.0, 2.0), (18.0, 18.0)],
                                      [False, True])
    assert set(caught.prey_of.values()) == {1}
    assert caught.roles[0] is None and caught.roles[1] is not None


def ring(centre, radius, angles_deg):
    return [[centre[0] + radius * math.cos(math.radians(a)),
             centre[1] + radius * math.sin(math.radians(a))] for a in angles_deg]


def two_prey_scenario(rings=(True, True), extra=None):
    """Prey at (4, 4) and (16, 16) and six robots, three on a ring of radius 1 each.

    A ring encircles its prey (angles 90, 210, 330) or, if not, stands on one side of it.
    """
    data = copy.deepcopy(yaml.safe_load(default_scenario_path().read_text()))
    data["obstacles"] = []
    data["target"]["start"] = [[4.0, 4.0], [16.0, 16.0]]
    starts = []
    for centre, around in zip(((4.0, 4.0), (16.0, 16.0)), rings, strict=True):
        starts += ring(centre, 1.0, [90, 210, 330] if around else [0, 30, 60])
    data["robots"] = [{"name": f"robot_{i + 1}", "start": s} for i, s in enumerate(starts)]
    data.update(extra or {})
    return scenario_from_dict(data)


def test_both_prey_encircled_at_the_start_end_the_hunt_at_once():
    result = run(two_prey_scenario())
    summary = result.summary
    assert summary["captured"] and summary["iterations"] == 0
    assert [p["capture_iteration"] for p in summary["prey"]] == [0, 0]
    assert summary["prey"][0]["encircling"] == ["robot_1", "robot_2", "robot_3"]
    assert summary["prey"][1]["encircling"] == ["robot_4", "robot_5", "robot_6"]
    line = result.trace[0]
    assert line["caught"] == [0, 0] and line["targets"] == [[4.0, 4.0], [16.0, 16.0]]
    assert [r["prey"] for r in line["robots"].values()] == [0, 0, 0, 1, 1, 1]


def test_a_prey_is_caught_only_by_its_own_pack():
    # Robots 4-6 ring prey 1 at (16, 16); prey 0 is moved inside their ring too, at
    # (16.2, 16), while its own pack, robots 1-3, stands on one side of (4, 4).
    scenario = two_prey_scenario(rings=(False, True))
    world = World(scenario, 0)
    world.targets[0] = (16.2, 16.0)
    assert not world.capture_pack(0, ["robot_1", "robot_2", "robot_3"]).captured
    assert world.caught == [None, None]
    assert world.capture_pack(1, ["robot_4", "robot_5", "robot_6"]).captured
    assert world.caught == [None, 0]
    assert world.encircling == [(), ("robot_4", "robot_5", "robot_6")]


def test_freed_hunters_join_the_remaining_hunt_and_the_caught_prey_stops():
    scenario = two_prey_scenario(rings=(True, False), extra={"max_iterations": 3})
    result = run(scenario, 1)
    first, second = result.trace[0], result.trace[1]
    assert first["caught"] == [0, None]
    assert [r["prey"] for r in first["robots"].values()] == [0, 0, 0, 1, 1, 1]
    assert [r["prey"] for r in second["robots"].values()] == [1] * 6
    assert second["leaders"][0] is None
    assert all(line["targets"][0] == [4.0, 4.0] for line in result.trace)
    summary = result.summary
    assert summary["prey"][0]["capture_iteration"] == 0
    assert summary["captured"] == summary["prey"][1]["captured"]
    assert summary["capture_iteration"] == summary["prey"][1]["capture_iteration"]


def test_config_takes_several_starts_and_checks_there_are_hunters_enough():
    scenario = two_prey_scenario()
    assert scenario.target.starts == ((4.0, 4.0), (16.0, 16.0))
    assert scenario_from_dict(scenario_to_dict(scenario)) == scenario
    data = scenario_to_dict(scenario)
    data["robots"] = data["robots"][:5]
    with pytest.raises(ConfigError, match="for each of 2 prey") as info:
        scenario_from_dict(data)
    assert info.value.field_path == "robots" and info.value.allowed == "at least 6 robots"
    for bad, field in (([[4.0, 4.0], 3.0], "target.start"),
                       ([[4.0, 4.0], [30.0, 1.0]], "target.start[1]"),
                       ([[4.0, 4.0], [1.0]], "target.start[1]")):
        data = scenario_to_dict(scenario)
        data["target"]["start"] = bad
        with pytest.raises(ConfigError) as info:
            scenario_from_dict(data)
        assert info.value.field_path == field
