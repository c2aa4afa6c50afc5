"""The set-up's long steps say how far they are (``scripts/setup_steps.sh``)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from ros_testing import process_alive

STEPS = Path(__file__).resolve().parents[2] / "scripts" / "setup_steps.sh"


def step_script(tmp_path, command):
    return (f'set -euo pipefail; REPO={tmp_path}; LOGS={tmp_path}/logs; mkdir -p "$LOGS"; '
            f'WOLFHUNT_SETUP_PROGRESS_SEC=1; source {STEPS}; run_logged step {command}')


def with_default_sigint(argv):
    """``argv`` started with SIGINT at its default, as a terminal's shell has it.

    A process that ignores SIGINT (a suite started in the background of a shell without job
    control) passes that on, and bash can then neither trap nor take it.
    """
    return [sys.executable, "-c", "import os, signal, sys; "
            "signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])",
            *argv]


def run_step(tmp_path, command):
    return subprocess.run(["bash", "-c", step_script(tmp_path, command)], capture_output=True,
                          text=True, timeout=60)


def test_a_long_step_says_how_long_it_has_run_and_what_it_does(tmp_path):
    result = run_step(tmp_path, "bash -c 'echo Collecting numpy; sleep 2.5'")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "setup: step (log: logs/step.log) ..."
    assert any(re.fullmatch(r"setup: step: \d+ s so far: Collecting numpy", line)
               for line in lines[1:-1]), lines
    assert re.fullmatch(r"setup: step done in \d+ s", lines[-1])


def test_a_failed_step_shows_its_log_and_stops(tmp_path):
    result = run_step(tmp_path, "bash -c 'echo the reason; exit 3'")
    assert result.returncode == 1
    assert 'step "step" failed' in result.stderr and "    the reason" in result.stderr


def test_ctrl_c_stops_the_step_with_the_set_up(tmp_path):
    marker = tmp_path / "step.pid"
    setup = subprocess.Popen(
        with_default_sigint(["bash", "-c", step_script(
            tmp_path, f"bash -c 'echo $$ > {marker}; exec sleep 300'")]),
        stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        assert setup.stdout.readline().startswith("setup: step (log: ")
        deadline = time.monotonic() + 60
        while not marker.is_file() or not marker.read_text().strip():
            assert time.monotonic() < deadline, "the step never started"
            time.sleep(0.05)
        step = int(marker.read_text())
        os.killpg(setup.pid, signal.SIGINT)  # Ctrl-C: the terminal's whole process group
        assert setup.wait(timeout=60) == 130
        assert "setup: step stopped" in setup.stdout.read()
        deadline = time.monotonic() + 60
        while process_alive(step):
            assert time.monotonic() < deadline, "the step outlived the set-up"
            time.sleep(0.05)
    finally:
        if setup.poll() is None:
            setup.kill()

