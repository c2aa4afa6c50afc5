"""``scripts/run_demo.sh`` as a user runs it: separate processes, its own domain."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml
from PIL import Image

from ros_testing import (
    DEMO,
    RUN_TIMEOUT_SEC,
    demo_env,
    processes_mentioning,
    reserved_domain_id,
    stop_demo,
    two_prey_config,
)
from wolfhunt_msgs.msg import HuntStatus
from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    with_hunt_overrides,
    with_sensing,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.core.prey import prey_name
from wolfhunt_ros.core.strategy import STRATEGIES
from wolfhunt_ros.graph.topics import STEP
from wolfhunt_ros.launch import demo as launcher
from wolfhunt_ros.launch.report import report_traffic
from wolfhunt_ros.launch.supervisor import PIDS_FILE, RECORDER
from wolfhunt_ros.tools.bagfile import bag_counts
from wolfhunt_ros.tools.bagtrace import trace_from_bag

#: hunt.png: 1.5 times the size of one figure, in pixels.
SUMMARY_SIZE = (1440, 1080)
#: A hunt that cannot end by itself: nobody gets within a capture radius of 1 cm.
ENDLESS = "capture: {radius: 0.01}\nmax_iterations: 100000\n"


def wait_for_log(path: Path, text: str) -> None:
    """Wait (bounded) until the log file at ``path`` says ``text``."""
    deadline = time.monotonic() + RUN_TIMEOUT_SEC
    while time.monotonic() < deadline and (not path.is_file() or text not in path.read_text()):
        time.sleep(0.1)
    assert path.is_file() and text in path.read_text(), f"{path.name} never said {text!r}"


@pytest.fixture
def config(tmp_path):
    """The paper's scenario, copied so that every child's command line names tmp_path."""
    path = tmp_path / "paper.yaml"
    shutil.copy(default_scenario_path(), path)
    return path


def test_demo_captures_reproduces_the_core_and_leaves_no_process(tmp_path, config):
    out = tmp_path / "run"
    with reserved_domain_id() as domain_id:
        result = subprocess.run(
            [str(DEMO), "--config", str(config), "--seed", "3", "--out", str(out),
             "--timeout", str(RUN_TIMEOUT_SEC)],
            env=demo_env(domain_id), capture_output=True, text=True,
            timeout=RUN_TIMEOUT_SEC + 60)
        leftovers = processes_mentioning(str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "captured at iteration" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    expected = run(load_scenario(config), 3)
    assert summary == expected.summary
    assert read_jsonl(out / "trace.jsonl") == expected.trace
    assert leftovers == []
    # the run's bag is complete and holds the whole hunt; the summary picture is drawn
    assert trace_from_bag(out / "bag") == expected.trace
    assert f"bag: {sum(bag_counts(out / 'bag').values())} messages" in result.stdout
    with Image.open(out / "hunt.png") as picture:
        assert picture.size == SUMMARY_SIZE


@pytest.mark.parametrize(("strategy", "scene"), [("paper", 0), ("encircle", 1)])
def test_a_two_prey_demo_reproduces_the_core_and_its_bag_the_whole_run(tmp_path, strategy,
                                                                       scene):
    config = two_prey_config(tmp_path / "two.yaml", scene, strategy)
    out = tmp_path / "run"
    with reserved_domain_id() as domain_id:
        result = subprocess.run(
            [str(DEMO), "--config", str(config), "--out", str(out),
             "--timeout", str(RUN_TIMEOUT_SEC)],
            env=demo_env(domain_id), capture_output=True, text=True,
            timeout=RUN_TIMEOUT_SEC + 60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "6 robots, 2 prey" in result.stdout
    expected = run(load_scenario(config), scene)
    for k, prey in enumerate(expected.summary["prey"]):  # the result line names each
        assert f"{prey_name(k)} captured at iteration {prey['capture_iteration']}" \
            in result.stdout
    assert json.loads((out / "summary.json").read_text()) == expected.summary
    assert read_jsonl(out / "trace.jsonl") == expected.trace
    # the bag rebuilds it (each robot's prey, the captures from the final status)
    assert "the whole run" in result.stdout
    assert trace_from_bag(out / "bag") == expected.trace
    with Image.open(out / "hunt.png") as picture:
        assert picture.size == SUMMARY_SIZE


def test_demo_hunts_with_the_strategy_and_prey_of_its_options(tmp_path, config, monkeypatch,
                                                               capsys):
    out = tmp_path / "run"
    options = ["--strategy", "encircle", "--prey", "evasive", "--prey-speed-ratio", "0.5"]
    with reserved_domain_id() as domain_id:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
        code = launcher.main(["--config", str(config), "--seed", "2", "--out", str(out),
                              "--no-plot", "--timeout", str(RUN_TIMEOUT_SEC), *options])
    output = capsys.readouterr().out
    assert code == 0, output
    assert "strategy encircle, prey evasive at 0.5 x v_max" in output
    # the run's scenario carries the options; the hunt is wolfhunt-sim's with the same ones
    scenario = yaml.safe_load((out / "scenario.yaml").read_text())
    assert scenario["strategy"] == "encircle"
    assert scenario["prey"]["motion"] == "evasive" and scenario["prey"]["speed_ratio"] == 0.5
    expected = run(with_hunt_overrides(load_scenario(config), "encircle", "evasive", 0.5), 2)
    assert read_jsonl(out / "trace.jsonl") == expected.trace
    assert json.loads((out / "summary.json").read_text()) == expected.summary
    assert "the whole run" in output  # the bag, RoleArray rings included, is complete


def test_a_diff_drive_demo_reproduces_the_core_and_its_bag_the_headings(tmp_path, config,
                                                                        monkeypatch, capsys):
    diff = tmp_path / "diff.yaml"
    diff.write_text(config.read_text() + "robot: {drive: diff_drive}\n")
    out = tmp_path / "run"
    with reserved_domain_id() as domain_id:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
        code = launcher.main(["--config", str(diff), "--seed", "4", "--out", str(out),
                              "--timeout", str(RUN_TIMEOUT_SEC)])
    output = capsys.readouterr().out
    assert code == 0, output
    expected = run(load_scenario(diff), 4)
    assert read_jsonl(out / "trace.jsonl") == expected.trace
    assert trace_from_bag(out / "bag") == expected.trace  # headings from the quaternions
    assert "the whole run" in output
    assert (out / "hunt.png").is_file()


def test_a_demo_with_imperfect_poses_passes_its_bag_check(tmp_path, config, monkeypatch,
                                                         capsys):
    # The bag holds the poses the team was sent, the trace the truth: the bag must still
    # rebuild every step and decision, and the run exit 0.
    out = tmp_path / "run"
    sensing = {"pose_noise": 0.05, "pose_delay": 0.1, "pose_drop": 0.1}
    with reserved_domain_id() as domain_id:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
        code = launcher.main(["--config", str(config), "--seed", "1", "--out", str(out),
                              "--no-plot", "--timeout", str(RUN_TIMEOUT_SEC),
                              "--pose-noise", "0.05", "--pose-delay", "0.1",
                              "--pose-drop", "0.1"])
    output = capsys.readouterr().out
    assert code == 0, output
    assert "the whole run (with the poses the team was sent: sensing is on)" in output
    assert ("lockstep, engine kinematic, sensing pose_noise 0.05, pose_delay 0.1, pose_drop "
            "0.1, ROS_DOMAIN_ID=") in output.splitlines()[0]
    # It started on the recorder's handshake, its writers matched, not on its start timeout.
    world_log = (out / "logs" / "world.log").read_text()
    assert "is ready" in world_log and "start timeout" not in world_log
    expected = run(with_sensing(load_scenario(config), sensing), 1)
    assert read_jsonl(out / "trace.jsonl") == expected.trace
    assert trace_from_bag(out / "bag") != expected.trace  # the bag's poses are not the truth


def test_a_real_time_demo_is_recorded_and_drawn_from_its_bag(tmp_path, config, monkeypatch,
                                                              capsys):
    out = tmp_path / "run"
    with reserved_domain_id() as domain_id:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
        code = launcher.main(["--config", str(config), "--realtime", "--max-iterations", "3",
                              "--out", str(out), "--timeout", str(RUN_TIMEOUT_SEC)])
    output = capsys.readouterr().out
    assert code == 0, output
    trace = read_jsonl(out / "trace.jsonl")
    rebuilt = trace_from_bag(out / "bag")
    # the same states (the world's poses, by their stamps); the decisions are each
    # hunter's newest as the recorder, or the world, heard them
    assert [(line["iteration"], line["target"],
             [r["position"] for r in line["robots"].values()]) for line in rebuilt] \
        == [(line["iteration"], line["target"],
             [r["position"] for r in line["robots"].values()]) for line in trace]
    with Image.open(out / "hunt.png") as picture:
        assert picture.size == SUMMARY_SIZE


@pytest.mark.parametrize(("option", "value", "allowed"), [
    ("--strategy", "wolfpack", f"allowed: {', '.join(STRATEGIES)}"),
    ("--prey", "stuck", "allowed: random, evasive, maxmin, voronoi, gap, teleop"),
    ("--prey-speed-ratio", "-0.5", "allowed: a number in (0, inf)"),
])
def test_demo_refuses_bad_hunt_options_in_one_line(tmp_path, capsys, option, value, allowed):
    assert launcher.main([option, value, "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"run_demo: error: {option}: ") and value in err and allowed in err
    assert not (tmp_path / "run").exists()


def test_demo_refuses_a_file_as_its_run_folder(tmp_path, capsys):
    note = tmp_path / "notes.md"
    note.write_text("mine\n")
    assert launcher.main(["--out", str(note)]) == 2
    assert capsys.readouterr().err == (f"run_demo: error: --out: {note} is a file, not a "
                                       "folder; allowed: a new or empty folder\n")
    assert note.read_text() == "mine\n"


def test_demo_refuses_teleop_with_several_prey(tmp_path, capsys):
    config = two_prey_config(tmp_path / "two.yaml", 0)
    assert launcher.main(["--config", str(config), "--prey", "teleop",
                          "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err == ("run_demo: error: --prey: teleop drives one prey, and "
                                       "the config has 2; allowed: random, evasive, maxmin, "
                                       "voronoi, gap\n")


@pytest.mark.parametrize(("prey", "realtime", "no_world", "warned"), [
    ("teleop", False, False, True), ("teleop", True, False, False),
    ("teleop", False, True, False), ("evasive", False, False, False)])
def test_demo_warns_that_a_keyboard_prey_wants_real_time(prey, realtime, no_world, warned):
    args = argparse.Namespace(prey=prey, realtime=realtime, no_world=no_world)
    text = launcher.caveat(args)
    assert (text is not None) == warned
    assert text is None or ("--prey teleop in lockstep" in text and "--realtime" in text)


def test_demo_help_lists_the_strategies_with_their_descriptions(capsys):
    with pytest.raises(SystemExit) as exit_info:
        launcher.main(["--help"])
    assert exit_info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for name, strategy in STRATEGIES.items():
        assert f"{name} {strategy.description}" in text


@contextmanager
def endless_demo(tmp_path: Path, config: Path) -> Iterator[tuple[subprocess.Popen, Path]]:
    """A demo of a hunt that cannot end, started and past its recorder's handshake.

    Yields the ``run_demo.sh`` process and its run folder; kills it if it is still running
    after the block.
    """
    config.write_text(config.read_text().replace("max_iterations: 200\n", "") + ENDLESS)
    out = tmp_path / "run"
    with reserved_domain_id() as domain_id:
        demo = subprocess.Popen(
            [str(DEMO), "--config", str(config), "--out", str(out)],
            env=demo_env(domain_id), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True)
        try:
            wait_for_log(out / "logs" / "world.log", "/bag is ready")
            yield demo, out
        finally:
            stop_demo(demo)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupted_demo_stops_everything_and_marks_results_incomplete(tmp_path, config, sig):
    with endless_demo(tmp_path, config) as (demo, out):
        demo.send_signal(sig)
        output, _ = demo.communicate(timeout=RUN_TIMEOUT_SEC)
    leftovers = processes_mentioning(str(tmp_path))
    assert demo.returncode == 1, output
    assert leftovers == []
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    assert "marked incomplete" in output
    # the recorder was stopped cleanly: its bag is closed (an unclosed one cannot be read)
    assert STEP.name in bag_counts(out / "bag")


def test_another_graph_on_the_domain_is_said_at_once(ros_context, ros_node, tmp_path):
    # A second /world (another run_demo.sh in another terminal, say) on the same domain.
    other = ros_node("world")
    other.create_publisher(HuntStatus, "/wolfhunt/status", 10)
    result = subprocess.run(
        [str(DEMO), "--realtime", "--max-iterations", "5", "--no-record", "--no-plot",
         "--out", str(tmp_path / "run"), "--timeout", str(RUN_TIMEOUT_SEC)],
        env=demo_env(ros_context.get_domain_id()), capture_output=True, text=True,
        timeout=RUN_TIMEOUT_SEC + 60)
    assert ("run_demo: world: foreign publisher: a second node named /world publishes on "
            "/wolfhunt/status") in result.stderr, result.stderr
    assert (f"run_demo: another graph runs on ROS_DOMAIN_ID={ros_context.get_domain_id()} "
            "(a second /world): give each run a ROS_DOMAIN_ID of its own") in result.stderr
    assert result.stderr.count("another graph runs") == 1


def test_demo_refuses_a_run_folder_it_cannot_make_in_one_line(tmp_path, capsys):
    (tmp_path / "afile").write_text("")
    assert launcher.main(["--out", str(tmp_path / "afile" / "run")]) == 2
    assert capsys.readouterr().err == (f"run_demo: error: --out: {tmp_path / 'afile' / 'run'} "
                                       f"cannot be created ({tmp_path / 'afile'} is a "
                                       "file, not a folder); allowed: a "
                                       "writable folder\n")


@pytest.mark.parametrize("value", ["0", "-5", "nan"])
def test_demo_refuses_a_timeout_that_is_not_positive(tmp_path, capsys, value):
    assert launcher.main(["--timeout", value, "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err == (f"run_demo: error: --timeout: {float(value)} is not "
                                       "positive; allowed: seconds > 0, or inf for no "
                                       "limit\n")
    assert not (tmp_path / "run").exists()


def test_demo_refuses_a_run_folder_that_holds_a_run(tmp_path):
    (tmp_path / "summary.json").write_text("{}")
    result = subprocess.run([str(DEMO), "--out", str(tmp_path)], capture_output=True,
                            text=True, timeout=RUN_TIMEOUT_SEC)
    assert result.returncode == 2
    assert "--out" in result.stderr and "not empty" in result.stderr


def test_a_recorder_gone_mid_hunt_fails_the_run(tmp_path, config):
    with endless_demo(tmp_path, config) as (demo, out):
        recorder = json.loads((out / "logs" / PIDS_FILE).read_text())[RECORDER]
        os.kill(recorder, signal.SIGTERM)
        output, _ = demo.communicate(timeout=RUN_TIMEOUT_SEC)
    assert demo.returncode == 1, output
    assert "recorder ended before the hunt did" in output


def test_the_report_names_each_foreign_publisher_and_what_each_node_rejected(capsys):
    report_traffic({"foreign_publishers": [{"topic": "/robot_1/cmd_vel", "node": "teleop",
                                            "namespace": "/lab"}],
                    "rejected": [{"node": "/robot_2/hunter", "topic": "/wolfhunt/status",
                                  "count": 1, "last": "state 9 is none of ..."}]})
    assert capsys.readouterr().out.splitlines() == [
        "run_demo: foreign publisher on /robot_1/cmd_vel: /lab/teleop (docs/security.md)",
        "run_demo: /robot_2/hunter rejected 1 message on /wolfhunt/status (the last: state 9 "
        "is none of ...)"]
