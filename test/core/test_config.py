"""Scenario loading: the paper's scenario, and a clear error for each bad input."""

from __future__ import annotations

import copy

import pytest
import yaml

from wolfhunt_ros.core.config import (
    REQUIRED_KEYS,
    TOP_LEVEL_KEYS,
    ConfigError,
    default_scenario_path,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
    with_drive,
)
from wolfhunt_ros.tools import sim as sim_cli


@pytest.fixture(scope="module")
def paper_dict():
    return yaml.safe_load(default_scenario_path().read_text())


def test_paper_scenario_matches_tables_1_and_2():
    scenario = load_scenario(default_scenario_path())
    assert scenario.target.start == (9.0, 11.5)
    assert [r.start for r in scenario.robots] == [
        (17.0606, 12.4411), (7.0190, 10.2650), (8.0362, 1.5193), (4.7983, 2.4664)]
    assert [o.center for o in scenario.obstacles] == [
        (10.0, 10.0), (8.0, 12.0), (7.0, 9.0), (8.0, 14.0), (15.0, 14.0), (11.0, 14.0)]
    assert {o.radius for o in scenario.obstacles} == {0.7}
    assert scenario.steps_per_iteration == 10


def test_round_trip_through_plain_data(paper_dict):
    scenario = scenario_from_dict(paper_dict)
    assert scenario_from_dict(scenario_to_dict(scenario)) == scenario


def edit(data, path, value):
    data = copy.deepcopy(data)
    *parents, last = path
    node = data
    for key in parents:
        node = node[key]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return data


DELETE = object()

CASES = [
    # (path to change, new value, field named in the error, words in the problem)
    (("colour",), "red", "colour", "unknown key"),
    (("workspace", "x_max"), "wide", "workspace.x_max", "expected a number"),
    (("workspace", "x_max"), float("nan"), "workspace.x_max", "not finite"),
    (("workspace", "y_max"), float("inf"), "workspace.y_max", "not finite"),
    (("workspace", "x_max"), 0.0, "workspace.x_max", "no area"),
    (("workspace", "y_min"), DELETE, "workspace.y_min", "missing"),
    (("obstacles", 0, "radius"), -0.7, "obstacles[0].radius", "out of range"),
    (("obstacles", 0, "radius"), 0.0, "obstacles[0].radius", "out of range"),
    (("obstacles", 1, "center"), [1.0], "obstacles[1].center", "expected a point"),
    (("target", "start"), [30.0, 1.0], "target.start", "outside the workspace"),
    (("target", "start"), [10.0, 10.2], "target.start", "inside obstacles[0]"),
    (("robots", 0, "start"), [-1.0, 2.0], "robots[0].start", "outside the workspace"),
    (("robots", 0, "start"), [7.0, 9.5], "robots[0].start", "inside obstacles[2]"),
    (("robots", 1, "name"), "robot_1", "robots[1].name", "duplicate"),
    (("robots", 1, "name"), "2robot", "robots[1].name", "not a valid robot name"),
    (("robots", 1, "start"), [17.1, 12.4], "robots[1].start", "overlaps robots[0]"),
    (("robots",), [{"name": "a", "start": [1.0, 1.0]}, {"name": "b", "start": [2.0, 2.0]}],
     "robots", "cannot make a capture"),
    (("seed",), 1.5, "seed", "expected an integer"),
    (("seed",), True, "seed", "expected an integer"),
    (("seed",), 10**300, "seed", "too large"),
    (("seed",), 2**62 + 1, "seed", "out of range"),
    (("max_iterations",), 0, "max_iterations", "out of range"),
    (("wsa",), {"antagonism": 0.5}, "wsa.antagonism", "out of range"),
    (("wsa",), {"antagonism": 2.5}, "wsa.antagonism", "out of range for N = 4"),
    (("wsa",), {"convergence": 1.5}, "wsa.convergence", "out of range"),
    (("wsa",), {"step_factor": 1.0}, "wsa.step_factor", "out of range"),
    (("wsa",), {"directions": 0}, "wsa.directions", "out of range"),
    (("wsa",), {"directions": 8.5}, "wsa.directions", "expected an integer"),
    (("wsa",), {"sector_low": 0}, "wsa.sector_low", "out of range"),
    (("wsa",), {"sector_high": 13}, "wsa.sector_high", "exceeds wsa.directions"),
    (("wsa",), {"lambda": 2}, "wsa.lambda", "unknown key"),
    (("apf",), {"repulsion": -1.0}, "apf.repulsion", "out of range"),
    (("robot",), {"max_speed": 0.0}, "robot.max_speed", "out of range"),
    (("timing",), {"control_rate": 7.5}, "timing.control_rate", "whole number"),
    (("capture",), {"min_hunters": 2}, "capture.min_hunters", "out of range"),
    (("capture",), {"radius": 0.0}, "capture.radius", "out of range"),
    (("robot",), {"radius": 0.0}, "robot.radius", "out of range"),
    (("robot",), {"radius": -0.2}, "robot.radius", "out of range"),
    (("robot",), {"max_speed": -2.0}, "robot.max_speed", "out of range"),
    (("target", "max_step"), 0.0, "target.max_step", "out of range"),
    (("apf",), {"obstacle_influence": float("nan")}, "apf.obstacle_influence", "not finite"),
    (("wsa",), {"step_factor": float("inf")}, "wsa.step_factor", "not finite"),
    (("timing",), {"decision_period": 0.0}, "timing.decision_period", "out of range"),
    (("workspace", "y_max"), -5.0, "workspace.y_max", "no area"),
    (("robots",), [], "robots", "expected a non-empty list"),
    (("strategy",), "greedy", "strategy", "not a known strategy"),
    (("strategy",), 3, "strategy", "not a known strategy"),
    (("prey",), {"motion": "teleport"}, "prey.motion", "not a known choice"),
    (("prey",), {"speed_ratio": 0.0}, "prey.speed_ratio", "out of range"),
    (("prey",), {"flee_distance": -1.0}, "prey.flee_distance", "out of range"),
    (("target", "start"), [], "target.start", "expected a point"),
    (("robot",), {"drive": "tracked"}, "robot.drive", "not a known choice"),
    (("robot",), {"max_angular_speed": 0.0}, "robot.max_angular_speed", "out of range"),
    (("robot",), {"look_ahead": -0.1}, "robot.look_ahead", "out of range"),
    (("robots", 2, "heading"), 1.0, "robots[2].heading", "robot.drive is holonomic"),
    (("robots", 0, "start"), [19.9, 12.0], "robots[0].start", "(robot.radius 0.2) across a wall"),
    (("robots", 0, "start"), [0.1, 12.0], "robots[0].start", "across a wall"),
    (("robot",), {"radius": 10.5}, "robot.radius", "does not fit in the workspace"),
]


@pytest.mark.parametrize(("path", "value", "field", "words"), CASES,
                         ids=[f"{c[2]}:{c[3]}" for c in CASES])
def test_bad_input_names_field_problem_and_allowed(paper_dict, path, value, field, words):
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(edit(paper_dict, path, value))
    assert info.value.field_path == field
    assert words in info.value.problem
    assert info.value.allowed


def test_a_body_just_inside_the_walls_and_a_capture_no_body_can_make_are_allowed(paper_dict):
    data = edit(edit(paper_dict, ("robots", 0, "start"), [19.8, 12.0]),
                ("capture",), {"radius": 0.01})  # a hunt that cannot end: the tests' soak
    scenario = scenario_from_dict(data)
    assert scenario.robots[0].start == (19.8, 12.0) and scenario.capture.radius == 0.01


def test_the_too_large_default_antagonism_of_three_robots_says_it_is_the_default(paper_dict):
    three = edit(paper_dict, ("robots",), paper_dict["robots"][:3])
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(three)
    assert info.value.field_path == "wsa.antagonism"
    assert info.value.problem == ("2.0 is out of range for N = 3 robots (2.0 is also the "
                                  "default, taken when wsa.antagonism is not given)")
    assert info.value.allowed == "a number in [1, N/2] = [1, 1.5]"
    three["wsa"] = {"antagonism": 1.5}
    assert scenario_from_dict(three).wsa.antagonism == 1.5


def test_a_number_field_says_what_it_allows_in_its_own_kind(paper_dict):
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(edit(paper_dict, ("robots", 0, "start"), [float("nan"), 1.0]))
    assert info.value.allowed == "a finite number"
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(edit(paper_dict, ("max_iterations",), 0))
    assert info.value.allowed == "an integer in [1, 1000000]"


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot be read"):
        load_scenario(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("workspace: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML at line"):
        load_scenario(bad)
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="expected a mapping") as info:
        load_scenario(bad)
    assert info.value.field_path == str(bad)
    for empty in ("", "# only a comment\n"):
        bad.write_text(empty)
        with pytest.raises(ConfigError, match="is empty") as info:
            load_scenario(bad)
        assert info.value.field_path == str(bad)
        assert info.value.allowed.startswith("a YAML mapping with the keys workspace, "
                                             "obstacles, target, robots, and any of seed, ")
    bad.write_bytes(b"\x89PNG\r\n\x1a\n\x00")  # a binary file passed by mistake
    with pytest.raises(ConfigError, match=r"is not UTF-8 text \(byte 0 is 0x89\)"):
        load_scenario(bad)


def test_the_keys_an_empty_file_is_told_to_have_are_those_the_loader_needs(paper_dict):
    # Of the paper file's top-level keys, the required ones alone are missed.
    assert set(REQUIRED_KEYS) <= set(TOP_LEVEL_KEYS) & set(paper_dict)
    for key in set(TOP_LEVEL_KEYS) & set(paper_dict):
        without = {k: v for k, v in paper_dict.items() if k != key}
        if key in REQUIRED_KEYS:
            with pytest.raises(ConfigError, match=f"^{key}: missing"):
                scenario_from_dict(without)
        else:
            scenario_from_dict(without)


@pytest.mark.parametrize(("text", "field", "lines"), [
    ("seed: 1\nseed: 2\n", "seed", "lines 1 and 2"),
    ("robot:\n  max_speed: 1\n  mass: 2\n  max_speed: 3\n", "robot.max_speed", "lines 2 and 4"),
    ("robots:\n  - {name: a, start: [0, 0]}\n  - {name: b, name: c}\n", "robots[1].name",
     "lines 3 and 3"),
])
def test_a_key_given_twice_is_refused_with_its_place(tmp_path, text, field, lines):
    """YAML's loader keeps the last of two equal keys; the first would be lost silently."""
    config = tmp_path / "twice.yaml"
    config.write_text(text)
    with pytest.raises(ConfigError, match="given twice") as info:
        load_scenario(config)
    assert info.value.field_path == field
    assert lines in info.value.problem


@pytest.mark.parametrize(("text", "hint"), [("1e-1", "write 1.0e-1"), ("-2E3", "write -2.0E3")])
def test_a_number_yaml_reads_as_text_says_how_to_write_it(tmp_path, text, hint):
    # YAML 1.1 (PyYAML) needs a dot in a float with an exponent: 1e-1 is the string '1e-1'.
    config = tmp_path / "exponent.yaml"
    config.write_text(default_scenario_path().read_text().replace("max_step: 1.0",
                                                                  f"max_step: {text}"))
    with pytest.raises(ConfigError) as info:
        load_scenario(config)
    assert info.value.field_path == "target.max_step"
    assert info.value.problem == (f"expected a number, got '{text}' (YAML reads an exponent "
                                  f"without a dot as text: {hint})")


def test_aliases_that_nest_or_refer_to_themselves_are_read_in_their_own_size(tmp_path):
    config = tmp_path / "aliases.yaml"
    config.write_text("seed: &a [*a]\n")  # a list that holds itself
    with pytest.raises(ConfigError, match="workspace: missing"):
        load_scenario(config)
    laughs = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]  # 10^9 items, were it expanded
    laughs += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 10)]
    config.write_text("\n".join(laughs) + "\n")
    with pytest.raises(ConfigError, match="a0: unknown key"):
        load_scenario(config)


def test_the_cli_refuses_a_binary_config_in_one_line(tmp_path, capsys):
    config = tmp_path / "picture.png"
    config.write_bytes(bytes(range(256)))
    assert sim_cli.main(["--config", str(config)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "not UTF-8 text" in err


@pytest.mark.parametrize(("path", "value", "field", "words"), CASES,
                         ids=[f"{c[2]}:{c[3]}" for c in CASES])
def test_the_cli_refuses_bad_input_with_exit_2_and_one_line(tmp_path, capsys, paper_dict, path,
                                                            value, field, words):
    config = tmp_path / "bad.yaml"
    config.write_text(yaml.safe_dump(edit(paper_dict, path, value)))
    assert sim_cli.main(["--config", str(config)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{field}: " in err and words in err and "allowed:" in err


def test_strategy_and_prey_model_from_the_file(paper_dict):
    data = edit(edit(paper_dict, ("strategy",), "no-apf"), ("prey",),
                {"motion": "evasive", "speed_ratio": 0.5})
    scenario = scenario_from_dict(data)
    assert scenario.strategy == "no-apf"
    assert (scenario.prey.motion, scenario.prey.speed_ratio) == ("evasive", 0.5)
    assert scenario_from_dict(scenario_to_dict(scenario)) == scenario


def diff_drive(data):
    return edit(data, ("robot",), {"drive": "diff_drive"})


def test_drive_and_start_headings_from_the_file(paper_dict):
    scenario = scenario_from_dict(edit(diff_drive(paper_dict), ("robots", 1, "heading"), -1.5))
    assert scenario.robot.drive == "diff_drive"
    assert [r.heading for r in scenario.robots] == [None, -1.5, None, None]
    assert scenario_from_dict(scenario_to_dict(scenario)) == scenario


@pytest.mark.parametrize(("value", "words"), [("north", "expected a number"),
                                              (float("inf"), "not finite")])
def test_a_bad_heading_names_the_robot(paper_dict, value, words):
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(edit(diff_drive(paper_dict), ("robots", 3, "heading"), value))
    assert info.value.field_path == "robots[3].heading"
    assert words in info.value.problem


def test_with_drive_checks_the_drive_and_the_headings(paper_dict):
    paper = scenario_from_dict(paper_dict)
    assert with_drive(paper, "diff_drive").robot.drive == "diff_drive"
    with pytest.raises(ConfigError, match="drive: 'legs' is not a known choice"):
        with_drive(paper, "legs")
    headed = scenario_from_dict(edit(diff_drive(paper_dict), ("robots", 0, "heading"), 0.5))
    with pytest.raises(ConfigError, match=r"robots\[0\]\.heading: given, but robot.drive"):
        with_drive(headed, "holonomic")
