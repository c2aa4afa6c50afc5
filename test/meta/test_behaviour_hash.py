"""``scripts/behaviour_hash.py``: the hash of the headless runs is one run's, and it can fail."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

from wolfhunt_ros.cli import PREY_MOTIONS
from wolfhunt_ros.core.scenario import DRIVES
from wolfhunt_ros.core.strategy import STRATEGIES

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "behaviour_hash.py"


def run_script(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True,
                          text=True, timeout=120, check=False)


def test_the_hash_is_the_same_twice_and_an_other_expected_hash_fails():
    first, second = run_script("--seeds", "2", "--runs"), run_script("--seeds", "2")
    assert first.returncode == 0, first.stderr
    lines = first.stdout.splitlines()
    assert len(lines) == 3 and lines[0].startswith("  seed  0 paper")
    assert lines[-1] == second.stdout.strip()
    digest = lines[-1].split()[-1]
    assert run_script("--seeds", "2", "--expect", digest).returncode == 0
    wrong = run_script("--seeds", "2", "--expect", "0" * 64)
    assert wrong.returncode == 1 and "differs" in wrong.stderr


def test_the_80_runs_cover_every_strategy_prey_drive_and_both_kinds_of_scene():
    spec = importlib.util.spec_from_file_location("behaviour_hash", SCRIPT)
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    runs = list(module.scenarios(module.RUNS))
    assert [seed for seed, _ in runs] == list(range(80))
    kinds = {(s.strategy, s.prey.motion, s.robot.drive) for _, s in runs}
    assert kinds == set(module.COMBINATIONS)
    # what the hash names exists: a renamed strategy, prey or drive fails here
    assert set(module.HASHED_STRATEGIES) <= set(STRATEGIES)
    assert set(module.HASHED_MOTIONS) <= set(PREY_MOTIONS)
    assert set(module.HASHED_DRIVES) <= set(DRIVES)
    assert {len(s.target.starts) for _, s in runs[48:]} == {1, 2}


def test_a_bad_count_is_refused_with_one_line():
    result = run_script("--seeds", "0")
    assert result.returncode == 2 and "--seeds: 0 is out of range: 1 to 80" in result.stderr
