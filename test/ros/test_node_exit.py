"""``run_demo.sh --on-node-exit``: a hunt that survives losing a node, as a user runs it.

Each test starts a lockstep demo that cannot end in capture and SIGKILLs one node's
process mid-hunt (its pid from the run's ``logs/pids.json``). A test of the node's absence
lets the hunt run to its iteration limit; a test of its return waits until the node is
back, lets the hunt go on a few iterations, and interrupts it, so that a slow restart makes
the test slower, never red. Every wait is bounded.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from ros_testing import reserved_domain_id, stop_demo
from wolfhunt_ros.bag import read_bag
from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.launcher import RECORDER, RESPAWN_LIMIT, ExitPolicy
from wolfhunt_ros.topics import ROLES

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scripts" / "run_demo.sh"
#: Bounded waits, generous for a loaded 2-core machine.
WAIT_SEC = 300
#: No capture (radius 1 cm); long enough that the kill lands mid-hunt.
ENDLESS = "capture: {radius: 0.01}\n"
#: Iterations a hunt goes on once the node it lost is back.
AFTER_RETURN = 5


def processes_mentioning(text: str) -> list[str]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and entry.name != str(os.getpid()):
            try:
                cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            if text in cmdline:
                found.append(cmdline)
    return found


def trace_lines(out: Path) -> int:
    """The iterations the world has traced so far."""
    trace = out / "trace.jsonl.partial"
    return len(trace.read_text().splitlines()) if trace.is_file() else 0


def wait_for(condition: Callable[[], bool], demo: subprocess.Popen, deadline: float,
             what: str) -> None:
    """Wait until ``condition()`` holds, the demo running; fail at ``deadline``."""
    while not condition():
        assert demo.poll() is None, f"the demo ended before {what}: {demo.communicate()[0]}"
        assert time.monotonic() < deadline, f"no {what} in {WAIT_SEC} s"
        time.sleep(0.05)


def hunt_with_a_kill(tmp_path: Path, victim: str, policy: str,
                     back: Callable[[Path], bool] | None = None
                     ) -> tuple[int, str, Path, int]:
    """Run a demo, SIGKILL ``victim`` once the hunt is past iteration 2; its result.

    With ``back`` (the run folder to whether the victim is back), the hunt has no iteration
    limit: once ``back`` holds it goes on for :data:`AFTER_RETURN` more iterations and is
    interrupted with SIGINT. Without, it runs to its limit. Returns the exit code, the
    output, the run folder and the iterations traced when ``back`` held (0 without).
    """
    config = tmp_path / "endless.yaml"
    limit = 100_000 if back else 100
    config.write_text(default_scenario_path().read_text().replace("max_iterations: 200\n", "")
                      + ENDLESS + f"max_iterations: {limit}\n")
    out = tmp_path / "run"
    returned = 0
    with reserved_domain_id() as domain_id:
        demo = subprocess.Popen(
            [str(DEMO), "--config", str(config), "--out", str(out), "--no-plot",
             "--on-node-exit", policy, "--timeout", str(WAIT_SEC)],
            env={**os.environ, "ROS_DOMAIN_ID": str(domain_id)}, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True)
        try:
            deadline = time.monotonic() + WAIT_SEC
            wait_for(lambda: trace_lines(out) >= 3, demo, deadline, "third iteration")
            pids = json.loads((out / "logs" / "pids.json").read_text())
            os.kill(pids[victim], signal.SIGKILL)
            if back is not None:
                wait_for(lambda: back(out), demo, deadline, f"return of {victim}")
                returned = trace_lines(out)
                wait_for(lambda: trace_lines(out) >= returned + AFTER_RETURN, demo, deadline,
                         f"{AFTER_RETURN} iterations after the return of {victim}")
                demo.send_signal(signal.SIGINT)
            output, _ = demo.communicate(timeout=WAIT_SEC)
        finally:
            stop_demo(demo)
    assert processes_mentioning(str(tmp_path)) == []
    return demo.returncode, output, out, returned


def log_count(out: Path, label: str, text: str) -> int:
    """How often ``text`` is in the run's log of ``label``."""
    log = out / "logs" / f"{label}.log"
    return log.read_text().count(text) if log.is_file() else 0


def summary_of(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def test_a_killed_hunter_is_left_behind_and_the_hunt_ends_normally(tmp_path):
    code, output, out, _ = hunt_with_a_kill(tmp_path, "robot_3", "continue")
    assert code == 0, output
    summary = summary_of(out)
    assert summary["complete"] and summary["iterations"] == 100
    outage = next(o for o in summary["outages"] if o["node"] == "robot_3")
    assert outage["to_iteration"] is None and outage["iterations"] > 0
    assert "robot_3 ended before the hunt did (killed by SIGKILL" in output
    assert "the hunt goes on without it" in output
    assert f"robot_3 missed the hunt from iteration {outage['from_iteration']}" in output
    assert "the whole run" in output  # the bag still rebuilds the world's trace


def roles(out: Path) -> list:
    return [m.msg for m in read_bag(out / "bag", [ROLES.name])]


def test_a_respawned_hunter_comes_back_and_gets_a_role_again(tmp_path):
    code, output, out, returned = hunt_with_a_kill(
        tmp_path, "robot_3", "respawn",
        back=lambda out: log_count(out, "robot_3", "hunter robot_3 ready") == 2)
    assert code == 1, output  # interrupted once it was back
    assert "robot_3 respawned (pid" in output
    outages = summary_of(out)["outages"]
    assert all(o["to_iteration"] is not None for o in outages), outages
    last = roles(out)[-1]
    assert last.iteration >= returned
    assert "robot_3" in {a.robot for a in last.assignments}


def test_a_respawned_coordinator_assigns_roles_again(tmp_path):
    code, output, out, returned = hunt_with_a_kill(
        tmp_path, "coordinator", "respawn",
        back=lambda out: log_count(out, "coordinator", "coordinator ready") == 2)
    assert code == 1, output  # interrupted once it was back
    assert "coordinator respawned (pid" in output
    assert roles(out)[-1].iteration >= returned  # roles after its return


def test_under_stop_a_killed_hunter_stops_the_run(tmp_path):
    code, output, out, _ = hunt_with_a_kill(tmp_path, "robot_3", "stop")
    assert code == 1, output
    assert "robot_3 ended before the hunt did (killed by SIGKILL" in output
    assert "--on-node-exit stop: stopping" in output
    assert summary_of(out)["complete"] is False


@pytest.mark.parametrize("policy", ["stop", "continue", "respawn"])
def test_a_world_or_recorder_that_ends_always_stops_the_run(policy):
    for label in ("world", RECORDER):
        assert ExitPolicy(policy).on_exit(label, -9, 3.0).action == "stop"
    assert ExitPolicy(policy).on_exit("robot_1", 2, 1.0).action == "stop"  # its config


def test_respawns_are_bounded_and_back_off():
    policy = ExitPolicy("respawn")
    delays = []
    for _ in range(RESPAWN_LIMIT):
        event = policy.on_exit("robot_2", -9, 10.0)
        assert event.action == "respawn"
        delays.append(event.respawn_at - 10.0)
    assert delays == [1.0, 2.0, 4.0]
    assert policy.on_exit("robot_2", -9, 10.0).action == "gave up"
    assert policy.on_exit("robot_1", 1, 10.0).action == "respawn"  # per node


def test_the_demo_refuses_an_unknown_policy(tmp_path):
    result = subprocess.run([str(DEMO), "--on-node-exit", "ignore", "--out",
                             str(tmp_path / "run")], capture_output=True, text=True,
                            timeout=WAIT_SEC)
    assert result.returncode == 2
    assert "--on-node-exit" in result.stderr and "'ignore'" in result.stderr
    assert not (tmp_path / "run").exists()  # refused before anything was made
