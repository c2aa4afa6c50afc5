"""Our brains against another world: ``run_demo.sh --no-world`` and a stand-in world.

The stand-in (``examples/standin_world.py``) imports nothing of wolfhunt: it is written
from the README's topic contract alone, integrates ``cmd_vel``, walks the prey and judges
the capture itself.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ros_testing import ISOLATION_ENV, processes_mentioning, reserved_domain_id, stop_demo
from wolfhunt_ros.core.config import default_scenario_path

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scripts" / "run_demo.sh"
STANDIN = REPO / "examples" / "standin_world.py"
#: Bounded waits, generous for a loaded 2-core machine.
HUNT_SECONDS = 200
WAIT_SEC = HUNT_SECONDS + 120


def test_the_stand_in_world_imports_nothing_of_wolfhunt():
    source = STANDIN.read_text(encoding="utf-8")
    assert "wolfhunt_ros" not in source and "wolfhunt_msgs" not in source


def test_our_brains_capture_in_a_world_written_from_the_readme(tmp_path):
    config = tmp_path / "paper.yaml"
    config.write_text(default_scenario_path().read_text(encoding="utf-8"), encoding="utf-8")
    result, out = tmp_path / "result.json", tmp_path / "brains"
    with reserved_domain_id() as domain_id:
        env = {**os.environ, **ISOLATION_ENV, "ROS_DOMAIN_ID": str(domain_id)}
        world = subprocess.Popen(
            [sys.executable, str(STANDIN), "--config", str(config), "--seed", "3",
             "--max-seconds", str(HUNT_SECONDS), "--result", str(result)],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        brains = subprocess.Popen(
            [str(DEMO), "--no-world", "--config", str(config), "--no-record", "--out",
             str(out), "--timeout", str(WAIT_SEC)],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            world_output, _ = world.communicate(timeout=WAIT_SEC)
            brains_output, _ = brains.communicate(timeout=WAIT_SEC)  # they end by themselves
        finally:
            stop_demo(brains)
            if world.poll() is None:
                world.kill()
    assert world.returncode == 0, world_output
    assert brains.returncode == 0, brains_output
    outcome = json.loads(result.read_text())
    assert outcome["captured"], (outcome, world_output)
    assert outcome["collisions"] == 0, outcome
    # The brains saw the capture in their own poses, and said so.
    end = json.loads((out / "end.json").read_text())
    assert end["state"] == "captured" and end["caught"] == [True]
    assert f"the hunt is over: captured at iteration {end['iteration']}" in brains_output
    assert "timeout" not in brains_output and "no pose" not in brains_output
    assert "foreign publisher" not in brains_output  # the other world is not a stranger
    assert processes_mentioning(str(tmp_path)) == []


def test_no_world_names_the_topics_no_pose_came_on_and_counts_its_own_cpu(tmp_path):
    # Twelve seconds of CPU spent before the launcher (as run_demo.sh's set-up does, in
    # the process the launcher replaces) are not the run's.
    burn = f"{sys.executable} -c 'import time; t = time.process_time(); " \
           "exec(\"while time.process_time() - t < 12: pass\")'"
    out = tmp_path / "brains"
    with reserved_domain_id() as domain_id:
        env = {**os.environ, **ISOLATION_ENV, "ROS_DOMAIN_ID": str(domain_id)}
        brains = subprocess.Popen(
            ["bash", "-c", f"{burn}; exec {DEMO} --no-world --no-record --out {out} "
             f"--timeout {WAIT_SEC}"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        lines = []
        try:
            for line in brains.stdout:  # bounded: --timeout ends the run
                lines.append(line)
                if "no pose in" in line:
                    brains.send_signal(signal.SIGINT)
            brains.wait(timeout=60)
        finally:
            stop_demo(brains)
    output = "".join(lines)
    warning = next(line for line in lines if "no pose in" in line)
    assert warning.startswith("run_demo: coordinator: no pose in 5 s on /robot_1/pose, "
                              "/robot_2/pose, /robot_3/pose, /robot_4/pose, "
                              "/target/pose: "), output
    assert f"ROS_DOMAIN_ID {domain_id}" in warning
    assert brains.returncode == 0 and "SIGINT: stopping" in output
    cpu = float(re.search(r"wall, ([0-9.]+) s CPU", output).group(1))
    assert cpu < 12.0, output


def test_no_world_refuses_the_prey_options(tmp_path):
    result = subprocess.run([str(DEMO), "--no-world", "--prey", "evasive", "--out",
                             str(tmp_path / "run")], capture_output=True, text=True,
                            timeout=WAIT_SEC)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert "--prey: with --no-world the prey is the other world's" in result.stderr


@pytest.mark.parametrize(("argv", "words"), [
    (["--config", "{no_walls}"], "--config {no_walls}: workspace: missing or not as "
     "docs/parameters.md says (KeyError: 'workspace')"),
    (["--config", "{binary}"], "--config {binary}: cannot be read ("),
    (["--robot-topic", "/{{name}}/pose"], "--robot-topic: '/{{name}}/pose' is not a topic "
     "name (topic name must not contain characters other than"),
    (["--prey-topic", "prey pose"], "--prey-topic: 'prey pose' is not a topic name"),
    (["--result", "{tmp}"], "--result: '{tmp}' is not a file in an existing folder"),
    (["--rate", "inf"], "--rate must be a finite number > 0"),
])
def test_the_stand_in_world_refuses_bad_input_in_one_line(tmp_path, argv, words):
    no_walls = tmp_path / "no_walls.yaml"
    no_walls.write_text("robots: []\n")
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xd0\xff\x00")
    names = {"no_walls": no_walls, "binary": binary, "tmp": tmp_path}
    argv = [a.format(**names) for a in argv]
    if "--config" not in argv:
        argv += ["--config", str(default_scenario_path())]
    result = subprocess.run([sys.executable, str(STANDIN), *argv], capture_output=True,
                            text=True, timeout=WAIT_SEC, env={**os.environ, **ISOLATION_ENV})
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"standin_world: error: {words.format(**names)}")
    assert result.stderr.count("\n") == 1
