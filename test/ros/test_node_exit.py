"""``run_demo.sh --on-node-exit``: a hunt that survives losing a node, as a user runs it.

Each test starts a lockstep demo that cannot end in capture, SIGKILLs one node's process
mid-hunt (its pid from the run's ``logs/pids.json``), and lets the hunt run to its
iteration limit. Every wait is bounded.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from ros_testing import reserved_domain_id
from wolfhunt_ros.bag import read_bag
from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.launcher import RECORDER, RESPAWN_LIMIT, ExitPolicy
from wolfhunt_ros.topics import ROLES

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scripts" / "run_demo.sh"
#: Bounded waits, generous for a loaded 2-core machine.
WAIT_SEC = 300
#: No capture (radius 1 cm); long enough that the kill lands mid-hunt.
ENDLESS = "capture: {radius: 0.01}\nmax_iterations: 100\n"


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


def hunt_with_a_kill(tmp_path: Path, victim: str, policy: str) -> tuple[int, str, Path]:
    """Run a demo, SIGKILL ``victim`` once the hunt is past iteration 2; its result."""
    config = tmp_path / "endless.yaml"
    config.write_text(default_scenario_path().read_text().replace("max_iterations: 200\n", "")
                      + ENDLESS)
    out = tmp_path / "run"
    trace = out / "trace.jsonl.partial"
    with reserved_domain_id() as domain_id:
        demo = subprocess.Popen(
            [str(DEMO), "--config", str(config), "--out", str(out), "--no-plot",
             "--on-node-exit", policy, "--timeout", str(WAIT_SEC)],
            env={**os.environ, "ROS_DOMAIN_ID": str(domain_id)}, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True)
        try:
            deadline = time.monotonic() + WAIT_SEC
            while time.monotonic() < deadline and demo.poll() is None and (
                    not trace.is_file() or len(trace.read_text().splitlines()) < 3):
                time.sleep(0.05)
            assert demo.poll() is None, demo.communicate()[0]
            pids = json.loads((out / "logs" / "pids.json").read_text())
            os.kill(pids[victim], signal.SIGKILL)
            output, _ = demo.communicate(timeout=WAIT_SEC)
        finally:
            if demo.poll() is None:
                demo.kill()
    assert processes_mentioning(str(tmp_path)) == []
    return demo.returncode, output, out


def summary_of(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def test_a_killed_hunter_is_left_behind_and_the_hunt_ends_normally(tmp_path):
    code, output, out = hunt_with_a_kill(tmp_path, "robot_3", "continue")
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
    code, output, out = hunt_with_a_kill(tmp_path, "robot_3", "respawn")
    assert code == 0, output
    assert "robot_3 respawned (pid" in output
    assert (out / "logs" / "robot_3.log").read_text().count("hunter robot_3 ready") == 2
    summary = summary_of(out)
    assert summary["complete"]
    assert all(o["to_iteration"] is not None for o in summary["outages"]), summary["outages"]
    last = roles(out)[-1]
    assert "robot_3" in {a.robot for a in last.assignments}
    assert last.iteration == summary["iterations"]


def test_a_respawned_coordinator_assigns_roles_again(tmp_path):
    code, output, out = hunt_with_a_kill(tmp_path, "coordinator", "respawn")
    assert code == 0, output
    assert "coordinator respawned (pid" in output
    assert (out / "logs" / "coordinator.log").read_text().count("coordinator ready") == 2
    summary = summary_of(out)
    assert summary["complete"]
    assert roles(out)[-1].iteration == summary["iterations"]  # roles to the end


def test_under_stop_a_killed_hunter_stops_the_run(tmp_path):
    code, output, out = hunt_with_a_kill(tmp_path, "robot_3", "stop")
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
