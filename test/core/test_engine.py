"""The headless hunt and ``wolfhunt-sim``: determinism, formats, exit codes."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfhunt_ros.core.config import (
    config_file,
    default_scenario_path,
    load_scenario,
    with_drive,
    with_hunt_overrides,
)
from wolfhunt_ros.core.coordinator import reported_packs
from wolfhunt_ros.core.drive import start_headings
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.hunter import HunterBrain
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.core.packs import Packs
from wolfhunt_ros.core.rng import DecisionStream
from wolfhunt_ros.core.wsa import Behaviour, Decision, Role, RoleState
from wolfhunt_ros.tools import sim as sim_cli

SUMMARY_KEYS = {"captured", "capture_iteration", "capture_position", "iterations",
                "min_obstacle_clearance", "min_robot_separation", "collisions",
                "path_length", "seed"}


@pytest.fixture(scope="module")
def paper():
    return load_scenario(default_scenario_path())


@settings(max_examples=10)
@given(st.integers(min_value=0, max_value=2**32))
def test_same_seed_same_trace(seed):
    scenario = load_scenario(default_scenario_path())
    first, second = run(scenario, seed), run(scenario, seed)
    assert first.trace == second.trace
    assert first.summary == second.summary


def test_other_seed_other_run(paper):
    assert run(paper, 1).trace != run(paper, 2).trace


def test_paper_scenario_run_is_a_safe_capture(paper):
    result = run(paper, 0)
    summary = result.summary
    assert SUMMARY_KEYS <= summary.keys()
    assert summary["captured"]
    assert summary["collisions"] == 0
    assert summary["min_obstacle_clearance"] > 0
    assert summary["iterations"] == summary["capture_iteration"] == len(result.trace) - 1
    assert summary["capture_position"] == result.trace[-1]["target"]
    assert set(summary["path_length"]) == set(paper.robot_names)


def test_trace_lines_have_the_documented_shape(paper):
    trace = run(paper, 0).trace
    assert trace[0]["iteration"] == 0
    assert trace[0]["target"] == list(paper.target.start)
    for i, line in enumerate(trace):
        assert line["iteration"] == i
        assert set(line["robots"]) == set(paper.robot_names)
        roles = [r["role"] for r in line["robots"].values()]
        assert roles.count("leader") == 1 and roles.count("antagonist") == 1
        for robot in line["robots"].values():
            assert len(robot["position"]) == 2 and len(robot["virtual_target"]) == 2


def test_iteration_limit_ends_an_uncaptured_run(paper):
    result = run(dataclasses.replace(paper, max_iterations=3), 0)
    assert not result.summary["captured"]
    assert result.summary["iterations"] == 3
    assert result.summary["capture_iteration"] is None
    assert len(result.trace) == 4


def test_decision_stream_is_addressed_by_iteration():
    in_order = DecisionStream(5, "robot_1")
    values = [in_order.draws(i) for i in range(6)]
    jumping = DecisionStream(5, "robot_1")
    assert jumping.draws(4) == values[4]
    assert jumping.draws(1) == values[1]  # going back restarts the stream
    assert jumping.draws(5) == values[5]
    assert DecisionStream(5, "robot_2").draws(0) != values[0]


def test_hunter_without_roles_holds_its_position(paper):
    brain = HunterBrain(paper, "robot_1", 0)
    positions = np.array([r.start for r in paper.robots])
    assert brain.velocity(positions) == (0.0, 0.0)  # far from everything: no force
    decision = brain.decide(0, positions, paper.target.start, RoleState("robot_2", {}))
    assert decision.virtual_target == paper.robots[0].start


def test_cli_writes_summary_and_trace_matching_the_library(paper, tmp_path, capsys):
    summary, trace = tmp_path / "s.json", tmp_path / "t.jsonl"
    code = sim_cli.main(["--seed", "4", "--summary", str(summary), "--trace", str(trace)])
    assert code == 0
    expected = run(paper, 4)
    assert json.loads(summary.read_text()) == expected.summary
    assert read_jsonl(trace) == expected.trace
    line = capsys.readouterr().out.strip()
    assert line.startswith("seed 4: captured at iteration ")
    assert not list(tmp_path.glob("*.partial"))


@pytest.mark.parametrize("argv", [["--seed", "-3"], ["--max-iterations", "0"],
                                  ["--seed", "x"], ["--config", "/nonexistent.yaml"],
                                  ["--bogus"], ["--strategy", "greedy"],
                                  ["--prey", "teleport"], ["--prey-speed-ratio", "0"]])
def test_cli_bad_input_exits_2_with_a_message(argv, capsys):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(sim_cli.main(argv))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err


@pytest.mark.parametrize(("argv", "words"), [
    (["--summary", ""], "--summary: an empty path; allowed: a file path"),
    (["--summary", "SAME", "--trace", "SAME"], "--trace: SAME is also --summary's file"),
    (["--summary", "."], "--summary .: cannot be written (Is a directory)"),
    (["--trace", "/dev/full"], "--trace /dev/full: cannot be written (No space left on "
     "device)"),
])
def test_cli_outputs_it_cannot_write_exit_2_with_a_message(argv, words, tmp_path,
                                                           monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert sim_cli.main(["--max-iterations", "2", *argv]) == 2
    assert words in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing left behind
    assert Path("/dev/full").is_char_device()  # written to, never replaced


def test_cli_output_under_a_file_names_the_file(tmp_path, capsys):
    (tmp_path / "afile").write_text("")
    assert sim_cli.main(["--max-iterations", "2", "--trace", str(tmp_path / "afile" / "t")]) == 2
    assert (f"--trace {tmp_path / 'afile' / 't'}: cannot be written ({tmp_path / 'afile'} is "
            "a file, not a folder)") in capsys.readouterr().err


def test_cli_max_iterations_override(tmp_path):
    summary = tmp_path / "s.json"
    assert sim_cli.main(["--max-iterations", "2", "--summary", str(summary)]) == 0
    assert json.loads(summary.read_text())["iterations"] <= 2


def test_cli_runs_a_scenario_without_obstacles(tmp_path, capsys):
    config = tmp_path / "open.yaml"
    config.write_text(default_scenario_path().read_text().split("obstacles:")[0]
                      + "obstacles: []\n")
    summary = tmp_path / "s.json"
    assert sim_cli.main(["--config", str(config), "--summary", str(summary)]) == 0
    assert json.loads(summary.read_text())["min_obstacle_clearance"] is None
    assert "min obstacle clearance n/a" in capsys.readouterr().out


def test_the_result_line_names_each_prey_of_the_two_prey_example(capsys):
    config = config_file("two_prey.yaml")
    assert sim_cli.main(["--config", str(config), "--seed", "0"]) == 0
    summary = run(load_scenario(config), 0).summary
    line = capsys.readouterr().out
    for name, prey in zip(("target", "target_2"), summary["prey"], strict=True):
        x, y = prey["capture_position"]
        assert f"{name} captured at iteration {prey['capture_iteration']} at " \
               f"({x:.4f}, {y:.4f})" in line


def test_a_robot_that_reports_nothing_holds_in_its_last_role():
    names = ["a", "b", "c"]
    positions = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    previous = {"b": Decision(Role.LEADER, Behaviour.SEARCHING, (9.0, 9.0))}
    reported = {"a": (0, Decision(Role.ANTAGONIST, Behaviour.SUMMONING, (0.5, 0.5)))}
    decisions, packs = reported_packs(names, positions, reported, previous, None, 1)
    assert decisions["a"] == reported["a"][1]
    # b is silent: it holds where it stands, in its previous role; c never had one
    assert decisions["b"] == Decision(Role.LEADER, Behaviour.SEARCHING, (3.0, 4.0))
    assert decisions["c"] == Decision(Role.FOLLOWER, Behaviour.PREYING, (5.0, 6.0))
    assert packs == Packs(dict.fromkeys(names, 0), (RoleState("b", {
        "a": Role.ANTAGONIST, "b": Role.LEADER, "c": Role.FOLLOWER}),))


def test_the_packs_are_rebuilt_from_each_robots_reported_prey():
    names = ["a", "b", "c", "d"]
    positions = np.zeros((4, 2))
    leader, follower = Role.LEADER, Role.FOLLOWER
    reported = {"a": (2, Decision(follower, Behaviour.PREYING, (1.0, 1.0))),
                "b": (2, Decision(leader, Behaviour.CHASING, (2.0, 2.0))),
                "c": (0, Decision(leader, Behaviour.CHASING, (3.0, 3.0)))}
    previous = Packs({"a": 0, "b": 0, "c": 0, "d": 0}, (RoleState("c", {}), None, None))
    decisions, packs = reported_packs(names, positions, reported, {}, previous, 3)
    # d is silent: it stays in its last pack (prey 0); nobody hunts prey 1 (caught)
    assert packs.prey_of == {"a": 2, "b": 2, "c": 0, "d": 0}
    assert packs.roles == (RoleState("c", {"c": leader, "d": follower}), None,
                           RoleState("b", {"a": follower, "b": leader}))
    assert packs.first.leader == "c"


def test_cli_strategy_and_prey_options_match_the_library(paper, tmp_path):
    summary = tmp_path / "s.json"
    argv = ["--seed", "2", "--strategy", "no-antagonists", "--prey", "evasive",
            "--prey-speed-ratio", "0.5", "--summary", str(summary)]
    assert sim_cli.main(argv) == 0
    scenario = with_hunt_overrides(paper, "no-antagonists", "evasive", 0.5)
    assert json.loads(summary.read_text()) == run(scenario, 2).summary


def test_a_diff_drive_trace_gives_each_robots_heading(paper):
    scenario = with_drive(paper, "diff_drive")
    trace = run(scenario, 0).trace
    first = [trace[0]["robots"][name]["heading"] for name in scenario.robot_names]
    # At the start each robot faces the prey, e.g. robot_1 at (17.06, 12.44) looks toward
    # (9, 11.5): atan2(-0.94, -8.06), just past -π + 0.116.
    assert first == pytest.approx(start_headings(scenario).tolist(), abs=1e-15)
    assert first[0] == pytest.approx(math.atan2(11.5 - 12.4411, 9.0 - 17.0606))
    for line in trace:
        for robot in line["robots"].values():
            assert -math.pi < robot["heading"] <= math.pi
    assert trace[-1]["robots"]["robot_1"]["heading"] != first[0]


@pytest.mark.parametrize("motion", ["maxmin", "voronoi"])
def test_cli_prey_names_run_that_prey(paper, tmp_path, motion):
    summary = tmp_path / "s.json"
    argv = ["--seed", "1", "--max-iterations", "5", "--prey", motion, "--prey-speed-ratio",
            "1.2", "--strategy", "voronoi", "--summary", str(summary)]
    assert sim_cli.main(argv) == 0
    scenario = with_hunt_overrides(dataclasses.replace(paper, max_iterations=5), "voronoi",
                                   motion, 1.2)
    assert json.loads(summary.read_text()) == run(scenario, 1).summary


def test_cli_a_bad_prey_name_exits_2_with_one_line(capsys):
    assert sim_cli.main(["--prey", "sprinter"]) == 2
    err = capsys.readouterr().err
    assert err == ("wolfhunt-sim: error: --prey: 'sprinter' is not a known choice; allowed: "
                   "random, evasive, maxmin, voronoi, gap\n")
