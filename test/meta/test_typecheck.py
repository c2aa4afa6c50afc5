"""The whole package type-checks with mypy: the ROS-free core, the nodes and every tool."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "wolfhunt_ros" / "wolfhunt_ros"


def test_the_package_passes_mypy():
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-error-summary",
         str(PACKAGE)],
        capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
