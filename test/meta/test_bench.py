"""The benchmarks cannot rot: ``scripts/bench.sh --quick`` runs every one of them.

Nothing it measures is asserted (a slow machine makes it slower, never red): it must run
every benchmark to its end and say, for every target, what it measured.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from ros_testing import reserved_domain_id

REPO = Path(__file__).resolve().parents[2]
#: Generous for a loaded 2-core machine (about a minute when idle).
TIMEOUT_SEC = 900


def test_every_benchmark_runs_in_its_quick_mode(tmp_path):
    with reserved_domain_id() as domain_id:
        result = subprocess.run(
            [str(REPO / "scripts" / "bench.sh"), "--quick", "--out", str(tmp_path)],
            env={**os.environ, "ROS_DOMAIN_ID": str(domain_id)}, capture_output=True,
            text=True, timeout=TIMEOUT_SEC)
    assert result.returncode == 0, result.stdout + result.stderr
    for name in ("core", "graph", "demo", "worlds", "crowd"):
        assert (tmp_path / f"{name}.json").is_file(), name
    assert (tmp_path / "play" / "play.json").is_file()
    assert (tmp_path / "soak" / "soak.json").is_file()
    verdicts = [line for line in result.stdout.splitlines() if line.startswith("  [")]
    assert len(verdicts) == 10 and not any("not run" in v for v in verdicts), verdicts
