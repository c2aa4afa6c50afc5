"""The trace's lines as typed records: every prey's position and capture, always."""

from __future__ import annotations

import dataclasses

import pytest

from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.trace import RobotRecord, TraceRecord, read_trace

PAPER = load_scenario(default_scenario_path())


def robot(x, y, **extra):
    return {"position": [x, y], "role": "follower", "behaviour": "preying",
            "virtual_target": [x + 1.0, y], **extra}


def test_a_one_prey_line_has_one_target_still_hunted():
    line = {"iteration": 3, "target": [5.0, 6.0], "leader": "a",
            "robots": {"a": robot(1.0, 2.0), "b": robot(3.0, 4.0, heading=0.5)}}
    record = TraceRecord.from_line(line)
    assert record.targets == ((5.0, 6.0),) and record.target == (5.0, 6.0)
    assert record.caught == (None,) and record.iteration == 3 and record.leader == "a"
    assert record.robots["a"] == RobotRecord((1.0, 2.0), "follower", "preying", (2.0, 2.0))
    assert record.robots["b"].heading == 0.5 and record.robots["b"].prey == 0
    assert record.positions().tolist() == [[1.0, 2.0], [3.0, 4.0]]


def test_a_line_of_several_prey_says_each_prey_and_its_capture():
    line = {"iteration": 9, "target": [5.0, 6.0], "leader": "a",
            "targets": [[5.0, 6.0], [8.0, 1.0]], "caught": [7, None], "leaders": ["a", None],
            "robots": {"a": robot(1.0, 2.0, prey=1)}}
    record = TraceRecord.from_line(line)
    assert record.targets == ((5.0, 6.0), (8.0, 1.0)) and record.caught == (7, None)
    assert record.robots["a"].prey == 1


def test_a_line_without_a_field_is_refused_by_name():
    with pytest.raises(ValueError, match="a trace line has no 'leader'"):
        TraceRecord.from_line({"iteration": 0, "target": [0.0, 0.0], "robots": {}})


def test_a_one_prey_trace_is_caught_at_its_last_line_when_the_rule_says_so():
    result = run(PAPER, 0)  # the paper's scenario, seed 0: captured
    assert result.summary["captured"]
    records = read_trace(result.trace, PAPER)
    assert records[-1].caught == (result.summary["capture_iteration"],)
    assert all(r.caught == (None,) for r in records[:-1])
    limited = run(dataclasses.replace(PAPER, max_iterations=3), 0)
    assert not limited.summary["captured"]
    assert read_trace(limited.trace, PAPER)[-1].caught == (None,)
