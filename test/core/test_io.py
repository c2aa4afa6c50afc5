"""Result files: a streamed trace is in ``.partial`` line by line until it is closed."""

from __future__ import annotations

import os
import stat

import pytest

from wolfhunt_ros.core.io import JsonlStream, read_jsonl, unwritable_reason, write_json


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


def test_a_destination_that_is_not_a_file_is_written_in_place_never_replaced(tmp_path):
    # A FIFO stands for a device (/dev/stdout): renaming a file over it would replace it.
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        write_json(fifo, {"a": 1})
        stream = JsonlStream(fifo)
        stream.write({"b": 2})
        stream.close()
        assert stat.S_ISFIFO(fifo.stat().st_mode)
        assert os.read(reader, 100) == b'{\n  "a": 1\n}\n{"b": 2}\n'
    finally:
        os.close(reader)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo"]  # no .partial


def test_a_folder_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(IsADirectoryError):
        write_json(tmp_path, {"a": 1})
    with pytest.raises(IsADirectoryError):
        JsonlStream(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_a_line_that_is_not_json_is_named_by_its_line_in_the_file(tmp_path):
    path = tmp_path / "trace.jsonl"
    path.write_text('{"iteration": 0}\n\n{"iteration": 1}\n{"iteration": 2, "tar\n')
    with pytest.raises(ValueError, match=r"^line 4, column 22: Invalid control character at"):
        read_jsonl(path)


def test_an_unwritable_path_is_explained_by_the_file_on_its_way(tmp_path):
    (tmp_path / "afile").write_text("")
    with pytest.raises(OSError) as info:
        write_json(tmp_path / "afile" / "deeper" / "x.json", {})
    assert unwritable_reason(tmp_path / "afile" / "deeper" / "x.json", info.value) == \
        f"{tmp_path / 'afile'} is a file, not a folder"
    # a folder asked for that is a file; else the OS's reason
    assert unwritable_reason(tmp_path / "afile", info.value, folder=True) == \
        f"{tmp_path / 'afile'} is a file, not a folder"
    denied = PermissionError(13, "Permission denied")
    assert unwritable_reason(tmp_path / "x.json", denied) == "Permission denied"
