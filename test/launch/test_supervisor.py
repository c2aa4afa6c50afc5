"""The launcher's forked processes: each starts as ``python -m module`` would start it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ros_testing import reserved_domain_id
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import write_jsonl
from wolfhunt_ros.launch.picture import Picture
from wolfhunt_ros.launch.processes import ForkedProcess, may_fork
from wolfhunt_ros.launch.supervisor import PIDS_FILE, LogTail, Supervisor

#: A stand-in node module: says what it was started with, then does what its arguments say.
NODE = """
import os, signal, sys, threading, time

def main():
    print("argv", sys.argv[1:])
    print("env", os.environ.get("WOLFHUNT_TEST"), os.environ.get("HOME", "no HOME"))
    print("own session", os.getsid(0) == os.getpid())
    print("SIGINT raises", signal.getsignal(signal.SIGINT) is signal.default_int_handler)
    print("SIGTERM default", signal.getsignal(signal.SIGTERM) == signal.SIG_DFL)
    print("stdin empty", sys.stdin.read() == "")
    print("batch scheduled", os.sched_getscheduler(0) == os.SCHED_BATCH)
    thread = threading.Thread(target=lambda: print(
        "its thread batch scheduled", os.sched_getscheduler(0) == os.SCHED_BATCH))
    thread.start()
    thread.join()
    sys.stdout.flush()
    print("to stderr", file=sys.stderr)
    what = sys.argv[1]
    if what == "exit":
        sys.exit(int(sys.argv[2]))
    if what == "text":
        sys.exit("a message on the way out")
    if what == "raise":
        raise RuntimeError("boom")
    if what == "wait":
        time.sleep(600)
    return int(sys.argv[2])

if __name__ == "__main__":
    sys.exit(main())
"""
WAIT_SEC = 60.0


@pytest.fixture
def node(tmp_path, monkeypatch) -> str:
    """The stand-in node's module name (importable for the test)."""
    (tmp_path / "fake_wolfhunt_node.py").write_text(NODE)
    monkeypatch.syspath_prepend(str(tmp_path))
    return "fake_wolfhunt_node"


def started(node: str, tmp_path: Path, *args: str) -> tuple[ForkedProcess, Path]:
    log = tmp_path / "node.log"
    return ForkedProcess.start(node, list(args), log, {"WOLFHUNT_TEST": "given"}), log


def test_a_forked_node_runs_as_a_new_process_with_its_arguments_env_and_log(node, tmp_path):
    print("the parent's pending output", end="")  # must not reach the child's log
    proc, log = started(node, tmp_path, "return", "3")
    assert proc.wait(WAIT_SEC) == 3
    assert proc.returncode == proc.poll() == 3
    text = log.read_text()
    assert "argv ['return', '3']" in text
    assert "env given no HOME" in text  # exactly the environment given
    for line in ("own session True", "SIGINT raises True", "SIGTERM default True",
                 "stdin empty True", "to stderr"):
        assert line in text
    assert "pending" not in text


@pytest.mark.parametrize(("args", "code", "said"), [
    (("exit", "2"), 2, None),
    (("text",), 1, "a message on the way out"),
    (("raise",), 1, "RuntimeError: boom"),
], ids=["sys.exit(2)", "sys.exit(text)", "exception"])
def test_a_forked_node_ends_with_the_code_an_interpreter_would(node, tmp_path, args, code,
                                                                said):
    proc, log = started(node, tmp_path, *args)
    assert proc.wait(WAIT_SEC) == code
    if said is not None:
        assert said in log.read_text()


def test_a_forked_node_is_stopped_by_a_signal_to_its_group(node, tmp_path):
    proc, log = started(node, tmp_path, "wait")
    deadline = time.monotonic() + WAIT_SEC
    while not (log.is_file() and "to stderr" in log.read_text()) \
            and time.monotonic() < deadline:
        time.sleep(0.01)
    assert proc.poll() is None
    with pytest.raises(subprocess.TimeoutExpired):
        proc.wait(0.05)
    os.killpg(proc.pid, signal.SIGTERM)
    assert proc.wait(WAIT_SEC) == -signal.SIGTERM


def test_a_forking_supervisor_lists_and_restarts_its_processes(node, tmp_path):
    supervisor = Supervisor(tmp_path, {}, fork=True)
    supervisor.start("one", node, ["return", "0"])
    first = supervisor.procs["one"].pid
    assert supervisor.procs["one"].wait(WAIT_SEC) == 0
    assert supervisor.ended() == ["one"]
    again = supervisor.restart("one")
    assert again != first
    assert json.loads((tmp_path / PIDS_FILE).read_text()) == {"one": again}
    assert supervisor.procs["one"].wait(WAIT_SEC) == 0
    assert (tmp_path / "one.log").read_text().count("argv ['return', '0']") == 2


@pytest.fixture
def default_policy() -> None:
    """This thread runs under the default policy (else the tests below cannot tell)."""
    if os.sched_getscheduler(0) != os.SCHED_OTHER:
        pytest.skip("this thread does not run under SCHED_OTHER")


@pytest.mark.parametrize("fork", [True, False], ids=["forked", "python -m"])
def test_a_supervisor_runs_its_processes_batch_scheduled_and_keeps_its_own_policy(
        node, tmp_path, default_policy, fork):
    supervisor = Supervisor(tmp_path, {"PYTHONPATH": str(tmp_path)}, fork=fork)
    supervisor.start("one", node, ["return", "0"])
    assert supervisor.procs["one"].wait(WAIT_SEC) == 0
    text = (tmp_path / "one.log").read_text()
    assert "batch scheduled True" in text
    assert "its thread batch scheduled True" in text
    assert os.sched_getscheduler(0) == os.SCHED_OTHER


def test_a_supervisor_the_system_refuses_batch_scheduling_starts_its_processes_all_the_same(
        node, tmp_path, default_policy, monkeypatch):
    def refuse(*args: object) -> None:
        raise PermissionError("not allowed here")

    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    supervisor = Supervisor(tmp_path, {}, fork=True)
    supervisor.start("one", node, ["return", "0"])
    assert supervisor.procs["one"].wait(WAIT_SEC) == 0
    assert "batch scheduled False" in (tmp_path / "one.log").read_text()
    assert json.loads((tmp_path / PIDS_FILE).read_text()) == {"one": supervisor.procs["one"].pid}


def test_a_process_may_fork_its_nodes_until_it_runs_dds():
    # In a new interpreter: this one may run DDS already (the ROS tests).
    probe = ("from wolfhunt_ros.launch.processes import may_fork; import rclpy; "
             "print(may_fork()); rclpy.init(); node = rclpy.create_node('probe'); "
             "print(may_fork()); node.destroy_node(); rclpy.shutdown()")
    with reserved_domain_id() as domain_id:
        result = subprocess.run([sys.executable, "-c", probe], capture_output=True,
                                text=True, timeout=WAIT_SEC,
                                env={**os.environ, "ROS_DOMAIN_ID": str(domain_id)})
    assert result.stdout.split() == ["True", "False"], result.stderr


def test_this_process_may_not_fork_while_its_dds_runs(ros_context, ros_node):
    ros_node("running")
    assert not may_fork()


def test_a_forked_node_has_its_own_session_and_name_when_start_returns(node, tmp_path):
    proc = ForkedProcess.start(node, ["wait"], tmp_path / "node.log", {}, name="robot_1")
    assert Path(f"/proc/{proc.pid}/comm").read_text().strip() == "robot_1"
    os.killpg(proc.pid, signal.SIGTERM)  # its group exists already: no wait for its start
    assert proc.wait(WAIT_SEC) == -signal.SIGTERM


def test_a_picture_whose_child_died_is_drawn_by_the_launcher(tmp_path):
    scenario = load_scenario(default_scenario_path())
    write_jsonl(tmp_path / "trace.jsonl", run(scenario, 0).trace)
    picture = Picture(tmp_path / "trace.jsonl", scenario, tmp_path / "hunt.png")
    picture.prepare()
    try:
        assert picture._process is not None
        os.kill(picture._process.pid, signal.SIGKILL)
        picture._process.join(WAIT_SEC)
        picture.start()  # told nothing: the pipe is broken
        picture.finish()
    finally:
        picture.cancel()
    assert (tmp_path / "hunt.png").stat().st_size > 0


def test_a_run_stopped_before_its_first_iteration_says_it_has_no_picture(tmp_path, capsys):
    """``--timeout`` before the graph's first step: the trace is empty, nothing to draw."""
    (tmp_path / "trace.jsonl").write_text("")
    picture = Picture(tmp_path / "trace.jsonl", load_scenario(default_scenario_path()),
                      tmp_path / "hunt.png")
    picture.prepare()
    try:
        picture.start()
        picture.finish()
    finally:
        picture.cancel()
    assert not (tmp_path / "hunt.png").exists()
    assert capsys.readouterr().err == ("run_demo: no summary picture: the trace has no "
                                       "iteration (the run ended before its first)\n")


def test_a_log_tail_relays_the_warnings_and_errors_that_hold_its_texts(tmp_path, capsys):
    log = tmp_path / "world.log"
    tail = LogTail(log, "world", only=("foreign publisher: ", "abort"))
    assert tail.relay() == []  # not written yet
    log.write_text("[INFO] [1.0] [world]: world ready\n"
                   "[WARN] [1.1] [world]: foreign publisher: /x publishes on /t, where ...\n"
                   "[WARN] [1.2] [world]: robot_1 silent for 2 s\n"
                   "[ERROR] [1.3] [world]: aborting the hunt (graph.foreign_publishers: ab")
    assert tail.relay() == ["foreign publisher: /x publishes on /t, where ..."]
    with log.open("a") as file:
        file.write("ort): /x publishes on /t\n")  # the rest of a line written in two
    assert tail.relay() == ["aborting the hunt (graph.foreign_publishers: abort): /x "
                            "publishes on /t"]
    assert capsys.readouterr().err.splitlines() == [
        "run_demo: world: foreign publisher: /x publishes on /t, where ...",
        "run_demo: world: aborting the hunt (graph.foreign_publishers: abort): /x publishes "
        "on /t"]
    everything = LogTail(log, "world")
    assert len(everything.relay()) == 3
