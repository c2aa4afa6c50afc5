"""Random scenario generation: every scenario it makes is valid."""

from __future__ import annotations

import dataclasses
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
)
from wolfhunt_ros.core.fidelity import SensingParams
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.scenario import PARAM_SECTIONS, RobotParams


@settings(max_examples=60)
@given(seed=st.integers(0, 2**32), n_prey=st.integers(1, 3), extra=st.integers(0, 5),
       obstacles=st.tuples(st.integers(0, 12), st.integers(0, 6)),
       size=st.floats(15.0, 40.0), radius=st.tuples(st.floats(0.2, 1.0), st.floats(0.0, 0.5)))
def test_random_scenarios_are_valid(seed, n_prey, extra, obstacles, size, radius):
    n_robots = 3 * n_prey + extra
    low = obstacles[0]
    scenario = random_scenario(seed, n_robots, (low, low + obstacles[1]), size=size,
                               obstacle_radius=(radius[0], radius[0] + radius[1]),
                               n_prey=n_prey)
    # The loader's own validation accepts it unchanged: nothing starts inside an
    # obstacle, outside the workspace or overlapping a robot; enough hunters per prey.
    assert scenario_from_dict(scenario_to_dict(scenario)) == scenario
    assert len(scenario.robots) == n_robots and len(scenario.target.starts) == n_prey
    assert low <= len(scenario.obstacles) <= low + obstacles[1]
    body = scenario.robot.radius
    starts = [*scenario.target.starts, *(r.start for r in scenario.robots)]
    for i, a in enumerate(scenario.obstacles):
        assert scenario.workspace.contains(a.center)
        assert all(math.dist(a.center, b.center) > a.radius + b.radius
                   for b in scenario.obstacles[i + 1:])
        assert all(math.dist(p, a.center) > a.radius + body for p in starts)
    for i, p in enumerate(starts):
        assert scenario.workspace.contains(p)
        assert all(math.dist(p, q) > 2 * body for q in starts[i + 1:])


def test_same_seed_same_scene_and_the_obstacles_do_not_depend_on_the_robots():
    assert random_scenario(7, 4, (6, 12)) == random_scenario(7, 4, (6, 12))
    assert random_scenario(7, 4, (6, 12)) != random_scenario(8, 4, (6, 12))
    assert random_scenario(7, 4, (6, 12)).obstacles == random_scenario(7, 8, (6, 12)).obstacles


def test_a_random_scene_keeps_every_parameter_section_of_its_base():
    base = dataclasses.replace(load_scenario(default_scenario_path()), strategy="encircle",
                               sensing=SensingParams(pose_delay=0.2),
                               robot=RobotParams(drive="diff_drive", max_accel=5.0))
    scene = random_scenario(3, 5, (6, 8), base=base)
    for name in PARAM_SECTIONS:
        if name != "wsa":  # its antagonism is fitted to the robot count
            assert getattr(scene, name) == getattr(base, name), name
    assert (scene.strategy, scene.max_iterations) == (base.strategy, base.max_iterations)
