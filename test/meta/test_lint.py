"""Lint: ruff (pycodestyle, pyflakes, isort, pep257 docstrings, bugbear, pyupgrade, quotes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_ruff_check() -> None:
    """``ruff check`` finds nothing in src/, test/, scripts/, examples/ (config: ruff.toml)."""
    ruff = Path(sys.executable).parent / "ruff"
    assert ruff.is_file(), f"ruff not found next to {sys.executable}: run scripts/setup.sh"
    result = subprocess.run(
        [str(ruff), "check", "--no-cache", "--output-format=concise", "src", "test", "scripts",
         "examples"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, f"ruff check failed:\n{result.stdout}{result.stderr}"
