"""The benchmarks cannot rot: ``scripts/bench.sh --quick`` runs every one of them.

No figure of time it measures is asserted (a slow machine makes it slower, never red): it
must run every benchmark to its end and say, for every target, what it measured. What does
not depend on the machine is asserted here, so that the quick runs are made once: the crowd
stress counts no contact (both drives, every strategy with the repulsion), and a played bag
recorded again holds the same messages in the same order.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from ros_testing import reserved_domain_id
from wolfhunt_ros.core.strategy import STRATEGIES

REPO = Path(__file__).resolve().parents[2]
#: Generous for a loaded 2-core machine (about a minute when idle).
TIMEOUT_SEC = 900


@pytest.mark.timeout(TIMEOUT_SEC + 60)  # beyond the suite's 300 s: its run has its own bound
def test_every_benchmark_runs_in_its_quick_mode(tmp_path):
    with reserved_domain_id() as domain_id:
        result = subprocess.run(
            [str(REPO / "scripts" / "bench.sh"), "--quick", "--out", str(tmp_path)],
            env={**os.environ, "ROS_DOMAIN_ID": str(domain_id)}, capture_output=True,
            text=True, timeout=TIMEOUT_SEC)
    assert result.returncode == 0, result.stdout + result.stderr
    for name in ("core", "engines", "graph", "demo", "worlds", "crowd", "crowd_realtime",
                 "foreign", "demos", "stop"):
        assert (tmp_path / f"{name}.json").is_file(), name
    assert (tmp_path / "play" / "play.json").is_file()
    assert (tmp_path / "soak" / "soak.json").is_file()
    verdicts = [line for line in result.stdout.splitlines() if line.startswith("  [")]
    assert len(verdicts) == 15 and not any("not run" in v for v in verdicts), verdicts
    crowd = json.loads((tmp_path / "crowd.json").read_text())
    # converge 16 and dense 16-32, each on both drives, every strategy with the repulsion
    assert [(g["scenes"].split()[0], g["drive"]) for g in crowd["groups"]] == [
        ("converge", "holonomic"), ("converge", "diff_drive"), ("dense", "holonomic"),
        ("dense", "diff_drive")]
    assert crowd["runs"] == len([s for s in STRATEGIES.values() if s.repulsion]) * 2 * 3
    assert crowd["contacts"] == 0 and all(g["contacts"] == 0 for g in crowd["groups"])
    play = json.loads((tmp_path / "play" / "play.json").read_text())
    assert play["same_in_order"] is True
