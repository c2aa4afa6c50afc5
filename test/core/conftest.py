"""The core's tests: a clock that moves only when a test says so."""

from __future__ import annotations

import pytest


class FakeClock:
    """A monotonic clock for the pacing logic: ``now`` is what a test sets."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock() -> FakeClock:
    """A fake clock at 100 s."""
    return FakeClock()
