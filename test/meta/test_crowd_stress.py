"""``scripts/stress/crowd_stress.py --quick``: crowds of hunters never touch, on either drive."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from wolfhunt_ros.core.strategy import STRATEGIES

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "stress" / "crowd_stress.py"


def test_the_quick_crowd_stress_counts_no_contact():
    result = subprocess.run([sys.executable, str(SCRIPT), "--quick"], capture_output=True,
                            text=True, timeout=280, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()
    rows = [line.split() for line in lines[1:-1]]
    # converge 16 and dense 16-32, each on both drives; the contacts column is 0.
    assert [(r[0], r[2]) for r in rows] == [("converge", "holonomic"), ("converge", "diff_drive"),
                                            ("dense", "holonomic"), ("dense", "diff_drive")]
    assert all(r[4] == "0" for r in rows)
    # every strategy with the repulsion, both drives, one converge and two dense scenes
    runs = len([s for s in STRATEGIES.values() if s.repulsion]) * 2 * 3
    assert lines[-1].startswith(f"0 contacts in {runs} runs (0 ended by a capture)")
