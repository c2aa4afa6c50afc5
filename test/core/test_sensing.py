"""What the team sees (eqs. S1-S4): noisy, late and lost poses; the truth stays in the trace."""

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
    with_sensing,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.fidelity import SensingParams
from wolfhunt_ros.core.rng import agent_generator
from wolfhunt_ros.core.sensing import STREAM, Sensing, delay_steps, guarded_apf, stale_steps

PAPER = load_scenario(default_scenario_path())


def sensing(scenario=PAPER, **values):
    return dataclasses.replace(scenario, sensing=SensingParams(**values))


def state(*rows):
    return np.array(rows, dtype=np.float64)


def test_s3_the_delay_is_rounded_up_to_whole_control_steps():
    # At 10 Hz: 0.05 s is half a step, rounded up to 1; 0.3 s is 3 (0.3 / 0.1 is
    # 2.9999999999999996 in floats: within rounding of a step).
    assert [delay_steps(d, 0.1) for d in (0.0, 0.05, 0.1, 0.2, 0.3, 0.5)] == [0, 1, 1, 2, 3, 5]


def test_ideal_sensing_is_the_truth_itself_and_draws_nothing():
    seen = Sensing(PAPER, 0)
    positions = state([1.0, 2.0], [3.0, 4.0])
    observation = seen.observe(positions, None, [(5.0, 6.0)])
    assert seen.ideal and observation.positions is positions
    assert observation.targets == [(5.0, 6.0)] and observation.delivered == (True,) * 3


def test_s1_each_coordinate_gets_its_own_gaussian_noise_inside_the_workspace():
    scenario = sensing(pose_noise=0.5)
    positions = state([10.0, 10.0], [0.1, 19.9])  # the second robot at a corner
    observation = Sensing(scenario, 7).observe(positions, None, [(5.0, 6.0)])
    normals = agent_generator(7, STREAM).standard_normal((3, 2))
    expected = np.clip(np.concatenate([positions, [[5.0, 6.0]]]) + 0.5 * normals, 0.0, 20.0)
    assert observation.positions.tolist() == expected[:2].tolist()
    assert observation.targets == [tuple(expected[2])]
    assert observation.positions[0].tolist() != [10.0, 10.0]
    assert all(0.0 <= v <= 20.0 for v in observation.positions.ravel())


def test_s2_a_noisy_heading_stays_in_minus_pi_to_pi():
    scenario = sensing(with_drive(PAPER, "diff_drive"), yaw_noise=1.0)
    seen = Sensing(scenario, 0)
    headings = np.full(2, math.pi - 0.01)
    wrapped = [seen.observe(state([5.0, 5.0], [8.0, 8.0]), headings, [(1.0, 1.0)]).headings
               for _ in range(50)]
    values = np.concatenate(wrapped)
    assert ((values > -math.pi) & (values <= math.pi)).all()
    assert (values < 0.0).any()  # some went past π and came back from -π


def test_s3_the_world_publishes_the_state_of_d_steps_before_the_start_first():
    # pose_delay 0.2 s = 2 steps, no noise: states s0, s1, s2, s3 are seen as s0, s0, s0, s1
    # (before the hunt the robots stood at their starts).
    seen = Sensing(sensing(pose_delay=0.2), 0)
    states = [state([float(k), 1.0]) for k in range(4)]
    observed = [seen.observe(s, None, [(9.0, float(k))]).positions[0, 0]
                for k, s in enumerate(states)]
    assert observed == [0.0, 0.0, 0.0, 1.0]


def test_s3_a_delay_longer_than_the_run_shows_the_start_throughout_in_bounded_memory():
    # 1e9 s are 1e10 control steps: a buffer of them would not fit in memory. Within a run
    # of 2 iterations (20 steps) every state is seen as the start's.
    short = dataclasses.replace(sensing(pose_delay=1e9), max_iterations=2)
    seen = Sensing(short, 0)
    steps = short.max_iterations * short.steps_per_iteration
    observed = {seen.observe(state([float(k), 1.0]), None, [(9.0, 1.0)]).positions[0, 0]
                for k in range(steps)}
    assert observed == {0.0}
    assert run(short, 0).summary["iterations"] == 2


def test_s4_a_lost_pose_leaves_the_last_one_got_and_the_first_is_never_lost():
    seen = Sensing(sensing(pose_drop=0.5), 3)
    uniforms = agent_generator(3, STREAM)
    kept = None
    lost_count = 0
    for k in range(400):
        x = k / 40.0  # a new value at each step, inside the workspace
        robots = state([x, 0.0], [x, 1.0])
        observation = seen.observe(robots, None, [(x, 2.0)])
        uniforms.standard_normal((3, 2))  # the step's position noise comes first (σ 0)
        lost = (uniforms.random(3) < 0.5).tolist()
        if kept is None:
            assert observation.delivered == (True, True, True)
        else:
            assert observation.delivered == tuple(not x for x in lost)
            columns = [*observation.positions[:, 0].tolist(), observation.targets[0][0]]
            assert columns == [kept[i] if lost[i] else x for i in range(3)]
            lost_count += sum(lost)
        kept = [*observation.positions[:, 0].tolist(), observation.targets[0][0]]
    assert 0.45 < lost_count / (3 * 399) < 0.55  # p = 0.5 over 1197 poses: ±0.05 is 3.5σ


def test_one_seed_gives_one_observation_and_another_seed_another():
    scenario = sensing(pose_noise=0.1, pose_drop=0.2, pose_delay=0.1)
    runs = [[Sensing(scenario, seed).observe(state([5.0, 5.0]), None, [(1.0, 1.0)])
             .positions.tolist() for _ in range(3)] for seed in (1, 1, 2)]
    assert runs[0] == runs[1] != runs[2]


def test_the_trace_is_the_truth_and_the_hunters_saw_the_noise():
    noisy = sensing(pose_noise=0.1)
    result = run(noisy, 0)
    ideal = run(PAPER, 0)
    start = {r.name: list(r.start) for r in PAPER.robots}
    assert {n: r["position"] for n, r in result.trace[0]["robots"].items()} == start
    assert result.trace[1] != ideal.trace[1]  # they decided from what they saw
    assert result.summary["collisions"] == 0


@pytest.mark.parametrize(("key", "value", "words"), [
    ("pose_noise", -0.1, "[0, inf)"), ("pose_drop", 1.0, "[0, 1)"),
    ("pose_delay", "late", "a number"), ("yaw_noise", math.inf, "yaw_noise")])
def test_bad_sensing_values_are_named(key, value, words):
    data = scenario_to_dict(PAPER)
    data["sensing"] = {key: value}
    with pytest.raises(ConfigError) as error:
        scenario_from_dict(data)
    assert f"sensing.{key}" in str(error.value) and words in str(error.value)


def test_s5_a_pose_is_as_old_as_its_delay_and_its_mean_run_of_losses():
    # d = ⌈delay / 0.1⌉; p / (1 - p): 0.1 / 0.9 = 0.11 -> 1, 0.3 / 0.7 = 0.43 -> 1, 0.5 -> 1.
    cases = {(0.0, 0.0): 0, (0.1, 0.0): 1, (0.05, 0.1): 2, (0.0, 0.3): 1, (0.2, 0.5): 3}
    for (delay, drop), steps in cases.items():
        assert stale_steps(SensingParams(pose_delay=delay, pose_drop=drop), 0.1) == steps


def test_s6_the_guard_divides_its_fraction_among_the_steps_a_pose_governs():
    apf = PAPER.apf  # clearance_step f = 0.5
    late = guarded_apf(apf, SensingParams(pose_delay=0.1, pose_drop=0.1), 0.1)  # s = 2
    assert late.clearance_step == 0.5 / 3
    assert dataclasses.replace(late, clearance_step=0.5) == apf  # nothing else changes
    assert guarded_apf(apf, SensingParams(pose_noise=0.2), 0.1) is apf  # exact timing


def test_s6_a_real_time_hunter_counts_the_tick_its_command_waits():
    # Exact poses, but the command is applied a step after the poses it answers: s = 1.
    assert guarded_apf(PAPER.apf, SensingParams(), 0.1, 1).clearance_step == 0.5 / 2
    # With poses a step late too: s = 2.
    assert guarded_apf(PAPER.apf, SensingParams(pose_delay=0.1), 0.1, 1).clearance_step \
        == 0.5 / 3


def test_a_heading_noise_on_robots_without_a_heading_is_refused():
    data = scenario_to_dict(PAPER)  # holonomic
    data["sensing"] = {"yaw_noise": 0.2}
    with pytest.raises(ConfigError, match=r"sensing\.yaw_noise: 0\.2 is a heading's noise"):
        scenario_from_dict(data)
    with pytest.raises(ConfigError, match=r"--yaw-noise: .*robot\.drive diff_drive"):
        with_sensing(PAPER, {"yaw_noise": 0.2})
    assert with_sensing(with_drive(PAPER, "diff_drive"), {"yaw_noise": 0.2}).sensing.yaw_noise \
        == 0.2
