"""Result files: a streamed trace is in ``.partial`` line by line until it is closed."""

from __future__ import annotations

import pytest

from wolfhunt_ros.core.io import JsonlStream, read_jsonl, write_json


def test_a_stream_shows_every_line_so_far_and_takes_its_name_when_closed(tmp_path):
    path = tmp_path / "out" / "trace.jsonl"
    stream = JsonlStream(path)
    stream.write({"iteration": 0})
    stream.write({"iteration": 1})
    partial = tmp_path / "out" / "trace.jsonl.partial"
    assert read_jsonl(partial) == [{"iteration": 0}, {"iteration": 1}]  # as if killed now
    assert not path.exists()
    stream.close()
    stream.close()
    assert read_jsonl(path) == [{"iteration": 0}, {"iteration": 1}]
    assert not partial.exists()


def test_non_finite_numbers_are_refused(tmp_path):
    with pytest.raises(ValueError):
        JsonlStream(tmp_path / "t.jsonl").write({"x": float("nan")})
    with pytest.raises(ValueError):
        write_json(tmp_path / "s.json", {"x": float("inf")})
    assert not (tmp_path / "s.json").exists()
