"""``run_demo.sh --on-node-exit``: a hunt that survives losing a node, as a user runs it.

Each test starts a lockstep demo that cannot end in capture and SIGKILLs one node's
process mid-hunt (its pid from the run's ``logs/pids.json``). A test of the node's absence
lets the hunt run to its iteration limit; a test of its return waits until the node is
back and a probe in the run's domain hears roles decided since (the roles a respawned node
takes part in), then interrupts the hunt, so that a slow restart makes the test slower,
never red. Every wait is bounded.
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
import rclpy
from rclpy.executors import SingleThreadedExecutor

from ros_testing import (
    SPIN_STEP_SEC,
    isolated_context,
    processes_mentioning,
    reserved_domain_id,
    stop_demo,
)
from wolfhunt_msgs.msg import RoleArray
from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.graph.support import topic_qos
from wolfhunt_ros.graph.topics import ROLES
from wolfhunt_ros.launch.supervisor import RECORDER, RESPAWN_LIMIT, ExitPolicy, Exits

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scripts" / "run_demo.sh"
#: Bounded waits, generous for a loaded 2-core machine.
WAIT_SEC = 300
#: No capture (radius 1 cm); long enough that the kill lands mid-hunt.
ENDLESS = "capture: {radius: 0.01}\n"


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


def wait_for_roles(domain_id: int, demo: subprocess.Popen, deadline: float,
                   joined: Callable[[RoleArray], bool], what: str) -> None:
    """Wait until the coordinator's newest roles satisfy ``joined``, the demo running."""
    newest: list[RoleArray] = []
    with isolated_context(domain_id) as context:
        node = rclpy.create_node("roles_probe", context=context)
        try:
            node.create_subscription(RoleArray, ROLES.name, newest.append, topic_qos(ROLES))
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)

            def heard() -> bool:
                executor.spin_once(timeout_sec=SPIN_STEP_SEC)
                return bool(newest) and joined(newest[-1])

            wait_for(heard, demo, deadline, what)
            executor.shutdown()
        finally:
            node.destroy_node()


def hunt_with_a_kill(tmp_path: Path, victim: str, policy: str,
                     back: Callable[[Path], bool] | None = None) -> tuple[int, str, Path]:
    """Run a demo, SIGKILL ``victim`` once the hunt is past iteration 2; its result.

    With ``back`` (the run folder to whether the victim is back), the hunt has no iteration
    limit: once ``back`` holds, the test waits for roles of a later iteration (with the
    victim among them, if it is a hunter) and interrupts the hunt with SIGINT. Without, it
    runs to its limit. Returns the exit code, the output and the run folder.
    """
    config = tmp_path / "endless.yaml"
    limit = 100_000 if back else 30
    config.write_text(default_scenario_path().read_text().replace("max_iterations: 200\n", "")
                      + ENDLESS + f"max_iterations: {limit}\n")
    out = tmp_path / "run"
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
                wait_for_roles(domain_id, demo, deadline, lambda roles: (
                    roles.iteration >= returned and (victim == "coordinator" or victim in {
                        a.robot for a in roles.assignments})), f"roles after {victim} is back")
                demo.send_signal(signal.SIGINT)
            output, _ = demo.communicate(timeout=WAIT_SEC)
        finally:
            stop_demo(demo)
    assert processes_mentioning(str(tmp_path)) == []
    return demo.returncode, output, out


def log_count(out: Path, label: str, text: str) -> int:
    """How often ``text`` is in the run's log of ``label``."""
    log = out / "logs" / f"{label}.log"
    return log.read_text().count(text) if log.is_file() else 0


def summary_of(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def test_a_killed_hunter_is_left_behind_and_the_hunt_ends_normally(tmp_path):
    code, output, out = hunt_with_a_kill(tmp_path, "robot_3", "continue")
    assert code == 0, output
    summary = summary_of(out)
    assert summary["complete"] and summary["iterations"] == 30
    outage = next(o for o in summary["outages"] if o["node"] == "robot_3")
    assert outage["to_iteration"] is None and outage["iterations"] > 0
    assert "robot_3 ended before the hunt did (killed by SIGKILL" in output
    assert "the hunt goes on without it" in output
    assert f"robot_3 missed the hunt from iteration {outage['from_iteration']}" in output
    assert "the whole run" in output  # the bag still rebuilds the world's trace


class EndedProcess:
    """A process of a fake supervisor that has ended with ``code``."""

    def __init__(self, pid: int, code: int) -> None:
        self.pid, self.code = pid, code

    def poll(self) -> int:
        return self.code


class FakeSupervisor:
    def __init__(self, **codes: int) -> None:
        self.procs = {label: EndedProcess(100 + i, code)
                      for i, (label, code) in enumerate(codes.items())}
        self.log_dir = Path("/nowhere")

    def ended(self) -> list[str]:
        return list(self.procs)


@pytest.mark.parametrize("hunt_over", [False, True])
def test_an_end_with_exit_code_0_before_the_hunt_is_an_end_before_the_hunt(capsys, hunt_over):
    # A SIGTERM ends a node cleanly, with exit code 0 (kill -TERM <pid>): before the hunt
    # is over (the world has written no summary yet), that is an end the policy acts on.
    policy = ExitPolicy("respawn")
    exits = Exits(FakeSupervisor(robot_2=0), policy, lambda: hunt_over)
    assert exits.handle(6.0) is False
    err = capsys.readouterr().err
    if hunt_over:  # it heard the hunt is over: a normal end
        assert err == "" and policy.exits == []
    else:
        assert "robot_2 ended before the hunt did (exit code 0, after 6.0 s); respawning it " \
            "in 1 s" in err
        assert [e.action for e in policy.exits] == ["respawn"]


def test_a_respawned_hunter_comes_back_and_gets_a_role_again(tmp_path):
    # hunt_with_a_kill waits for roles, decided after its return, with robot_3 among them
    code, output, out = hunt_with_a_kill(
        tmp_path, "robot_3", "respawn",
        back=lambda out: log_count(out, "robot_3", "hunter robot_3 ready") == 2)
    assert code == 1, output  # interrupted once it was back
    assert "robot_3 respawned (pid" in output
    outages = summary_of(out)["outages"]
    assert all(o["to_iteration"] is not None for o in outages), outages


def test_a_respawned_coordinator_assigns_roles_again(tmp_path):
    # hunt_with_a_kill waits for roles decided after its return
    code, output, _ = hunt_with_a_kill(
        tmp_path, "coordinator", "respawn",
        back=lambda out: log_count(out, "coordinator", "coordinator ready") == 2)
    assert code == 1, output  # interrupted once it was back
    assert "coordinator respawned (pid" in output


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
