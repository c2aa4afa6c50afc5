"""Bags without ROS: written, read back, summarised; incomplete ones refused or read as such."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from wolfhunt_ros.graph.support import CLOCK_QOS, LATCHED_QOS, STREAM_QOS
from wolfhunt_ros.tools import bag as bag_tool
from wolfhunt_ros.tools.bagfile import (
    BagError,
    BagIncompleteError,
    BagWriter,
    NoHuntError,
    RawMessage,
    TopicSummary,
    bag_counts,
    ensure_type,
    make_typestore,
    open_bag,
    raw_messages,
    read_bag,
    summarise_bag,
)
from wolfhunt_ros.tools.bagtrace import trace_from_bag
from wolfhunt_ros.tools.record import qos_offer

STEP = "wolfhunt_msgs/msg/Step"


def step_msg(store, step: int):
    header = store.types["std_msgs/msg/Header"](
        stamp=store.types["builtin_interfaces/msg/Time"](sec=step, nanosec=0), frame_id="map")
    return store.types[STEP](header=header, step=step, iteration=0, decision=step == 0,
                             lockstep=True, active=["robot_1"], hunted=np.array([True]))


def write_states(path, steps: int):
    bag = BagWriter(path)
    assert bag.add_topic("/wolfhunt/step", STEP)
    for step in range(steps):
        bag.write("/wolfhunt/step", 1_000 + step,
                  bytes(bag.store.serialize_cdr(step_msg(bag.store, step), STEP)))
    return bag


def test_a_closed_bag_reads_back_every_message_in_order(tmp_path):
    write_states(tmp_path / "bag", 5).close()
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
    assert bag_counts(tmp_path / "bag") == {"/wolfhunt/step": 5}
    messages = list(read_bag(tmp_path / "bag"))
    assert [m.msg.step for m in messages] == [0, 1, 2, 3, 4]
    assert [m.timestamp_ns for m in messages] == [1_000, 1_001, 1_002, 1_003, 1_004]
    assert messages[3].msg.header.stamp.sec == 3
    assert list(messages[3].msg.active) == ["robot_1"]
    assert {m.msgtype for m in messages} == {STEP}


def test_a_topic_the_bag_does_not_hold_has_no_message(tmp_path):
    # rosbags reads every connection when given none: asking for a missing topic must not.
    write_states(tmp_path / "bag", 3).close()
    assert list(read_bag(tmp_path / "bag", ["/wolfhunt/scenario"])) == []
    assert list(raw_messages(tmp_path / "bag", ["/wolfhunt/scenario"])) == []
    assert len(list(read_bag(tmp_path / "bag", ["/wolfhunt/step", "/nothing"]))) == 3


def test_a_bag_without_a_scenario_is_no_recording_of_a_hunt(tmp_path):
    write_states(tmp_path / "bag", 3).close()
    with pytest.raises(NoHuntError, match="holds no scenario on /wolfhunt/scenario: it is no "
                       "recording of a wolfhunt world's hunt"):
        trace_from_bag(tmp_path / "bag")


def test_a_bag_never_closed_is_reported_incomplete(tmp_path):
    write_states(tmp_path / "bag", 5)  # as if the recorder were killed: never closed
    with pytest.raises(BagIncompleteError, match="incomplete.*metadata.yaml"):
        open_bag(tmp_path / "bag")


def test_a_folder_without_a_bag_is_no_bag(tmp_path):
    with pytest.raises(BagError, match="not a rosbag2 bag") as info:
        open_bag(tmp_path)
    assert not isinstance(info.value, BagIncompleteError)
    with pytest.raises(BagError, match="not a bag folder"):
        open_bag(tmp_path / "missing")


def test_the_writer_never_overwrites(tmp_path):
    write_states(tmp_path / "bag", 1).close()
    with pytest.raises(BagError, match="exists already"):
        BagWriter(tmp_path / "bag")


def test_types_are_known_from_the_standard_set_and_wolfhunt_msgs_only():
    store = make_typestore()
    assert ensure_type(store, "geometry_msgs/msg/Pose")
    assert ensure_type(store, STEP)
    assert ensure_type(store, "wolfhunt_msgs/msg/HuntStatus")
    assert not ensure_type(store, "nobody_msgs/msg/Nothing")


def test_a_bag_whose_scenario_is_not_yaml_is_refused_with_the_reason(tmp_path):
    bag = BagWriter(tmp_path / "bag")
    assert bag.add_topic("/wolfhunt/scenario", "std_msgs/msg/String")
    text = bag.store.types["std_msgs/msg/String"](data="workspace: [1, 2\n")
    bag.write("/wolfhunt/scenario", 1, bytes(bag.store.serialize_cdr(text,
                                                                     "std_msgs/msg/String")))
    bag.close()
    with pytest.raises(BagError, match="/wolfhunt/scenario: is not valid YAML at line"):
        trace_from_bag(tmp_path / "bag")


#: Offers as the recorder stores those of remote publishers (their depth is not seen: 0).
RELIABLE_LATCHED = qos_offer(LATCHED_QOS)._replace(depth=0)
BEST_EFFORT = qos_offer(CLOCK_QOS)._replace(depth=0)
STRING = "std_msgs/msg/String"


def write_strings(path, count: int, size: int = 10, closed: bool = True):
    """A bag of ``count`` strings of ``size`` characters on /a (latched) and /b, 1 ms apart."""
    bag = BagWriter(path)
    assert bag.add_topic("/a", STRING, [RELIABLE_LATCHED])
    assert bag.add_topic("/b", STRING, [BEST_EFFORT])
    sent = []
    for i in range(count):
        topic = "/a" if i % 3 == 0 else "/b"
        data = bytes(bag.store.serialize_cdr(bag.store.types[STRING](data=f"{i:0{size}d}"),
                                             STRING))
        bag.write(topic, 5_000_000_000 + i * 1_000_000, data)
        sent.append(RawMessage(topic, 5_000_000_000 + i * 1_000_000, data))
    if closed:
        bag.close()
    return bag, sent


def test_a_summary_tells_topics_types_counts_offers_and_times(tmp_path):
    write_strings(tmp_path / "bag", 7)
    summary = summarise_bag(tmp_path / "bag")
    assert summary.complete and summary.storage == "mcap" and summary.files == ("bag.mcap",)
    assert summary.size == (tmp_path / "bag" / "bag.mcap").stat().st_size
    assert summary.topics == {"/a": TopicSummary(STRING, 3, "cdr", (RELIABLE_LATCHED,)),
                              "/b": TopicSummary(STRING, 4, "cdr", (BEST_EFFORT,))}
    assert (summary.start_ns, summary.end_ns) == (5_000_000_000, 5_006_000_000)
    assert summary.message_count == 7 and summary.duration_ns == 6_000_000


def test_an_incomplete_bag_is_read_from_its_mcap_file_up_to_the_cut(tmp_path):
    # 1 KiB messages: the first MiB goes to the file, the rest dies in the recorder
    bag, sent = write_strings(tmp_path / "bag", 1500, size=1000, closed=False)
    with pytest.raises(BagIncompleteError):
        open_bag(tmp_path / "bag")
    summary = summarise_bag(tmp_path / "bag")
    read = list(raw_messages(tmp_path / "bag"))
    assert not summary.complete
    assert 0 < len(read) < len(sent) and read == sent[:len(read)]
    assert summary.message_count == len(read)
    assert summary.topics["/a"].qos == (RELIABLE_LATCHED,)
    assert [m.topic for m in raw_messages(tmp_path / "bag", ["/a"])] == \
        ["/a"] * summary.topics["/a"].count
    bag.close()


def test_bag_info_reports_a_bag_and_exits_by_its_completeness(tmp_path, capsys):
    write_strings(tmp_path / "whole", 7)
    write_strings(tmp_path / "cut", 1500, size=1000, closed=False)
    assert bag_tool.main(["info", str(tmp_path / "whole")]) == 0
    whole = capsys.readouterr().out
    assert "Storage id:        mcap\nComplete:          yes\nDuration:          0.006000000s" \
        in whole
    assert "Messages:          7\n" in whole
    assert ("Topic information: Topic: /a | Type: std_msgs/msg/String | Count: 3 | "
            "Serialization Format: cdr | Offered QoS: reliable, transient local\n"
            "                   Topic: /b | Type: std_msgs/msg/String | Count: 4 | "
            "Serialization Format: cdr | Offered QoS: best effort, volatile") in whole
    assert bag_tool.main(["info", str(tmp_path / "cut")]) == 1
    assert "Complete:          no (no metadata.yaml" in capsys.readouterr().out


def test_bag_info_into_a_pipe_its_reader_closed_is_no_error(tmp_path):
    # `wolfhunt-bag info BAG | head -1`: head is gone before the text is written.
    write_strings(tmp_path / "whole", 3)
    read, write = os.pipe()
    os.close(read)
    try:
        result = subprocess.run([sys.executable, "-m", "wolfhunt_ros.tools.bag", "info",
                                 str(tmp_path / "whole")], stdout=write, stderr=subprocess.PIPE,
                                text=True, timeout=60)
    finally:
        os.close(write)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""


def test_bag_info_takes_a_run_folder_for_its_bag(tmp_path, capsys):
    write_strings(tmp_path / "run" / "bag", 7)
    (tmp_path / "run" / "logs").mkdir()
    assert bag_tool.main(["info", str(tmp_path / "run")]) == 0
    assert "Messages:          7\n" in capsys.readouterr().out
    assert bag_tool.main(["info", str(tmp_path / "run" / "logs")]) == 2
    assert "nor a run folder with a bag/" in capsys.readouterr().err


@pytest.mark.parametrize("make", ["missing", "file", "not mcap", "bad metadata"])
def test_the_bag_tools_refuse_what_is_not_a_bag_in_one_line(tmp_path, capsys, make):
    path = tmp_path / "bag"
    if make == "file":
        path.write_bytes(bytes(range(256)) * 8)
    elif make == "not mcap":
        path.mkdir()
        (path / "bag.mcap").write_bytes(bytes(range(256)) * 8)
    elif make == "bad metadata":
        path.mkdir()
        (path / "metadata.yaml").write_bytes(bytes(range(256)) * 8)
    for command in (["info", str(path)], ["play", str(path)]):
        assert bag_tool.main(command) == 2
        err = capsys.readouterr().err
        assert err.startswith("wolfhunt-bag: error: ") and err.count("\n") == 1, err


@pytest.mark.parametrize("option", [["--rate", "0"], ["--rate", "-1"], ["--rate", "nan"],
                                    ["--rate", "inf"], ["--topics", "/a", "/nope"]])
def test_play_refuses_a_bad_rate_or_topic_in_one_line(tmp_path, capsys, option):
    write_strings(tmp_path / "bag", 3)
    assert bag_tool.main(["play", str(tmp_path / "bag"), *option]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert ("--rate must be a number > 0" if option[0] == "--rate"
            else "--topics /nope: not in the bag (it holds /a, /b)") in err


def test_a_topic_is_played_with_the_reliability_and_durability_recorded():
    assert bag_tool.qos_label([RELIABLE_LATCHED]) == "reliable, transient local"
    latched = bag_tool.recorded_qos([RELIABLE_LATCHED, RELIABLE_LATCHED])
    assert (latched.reliability, latched.durability, latched.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 1)
    mixed = bag_tool.recorded_qos([RELIABLE_LATCHED, BEST_EFFORT])
    assert (mixed.reliability, mixed.durability, mixed.depth) == (
        ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE, bag_tool.PLAY_DEPTH)
    known = bag_tool.recorded_qos([qos_offer(STREAM_QOS)])  # a depth the offer tells
    assert (known.reliability, known.durability, known.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE, STREAM_QOS.depth)
    unknown = bag_tool.recorded_qos([])
    assert (unknown.reliability, unknown.durability) == (ReliabilityPolicy.RELIABLE,
                                                         DurabilityPolicy.VOLATILE)
