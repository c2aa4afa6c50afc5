"""The tests' ROS domains (each test graph on a domain of its own), and their processes' ends."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from ros_testing import domain_id_range, exit_codes, reserved_domain_id


def test_consecutive_reservations_take_different_domains():
    # A killed participant of one test lingers in its domain: the next test goes elsewhere.
    taken = []
    for _ in range(3):
        with reserved_domain_id() as domain_id:
            taken.append(domain_id)
    assert len(set(taken)) == 3
    low, high = domain_id_range()
    assert all(low <= domain_id <= high for domain_id in taken)


def test_a_held_domain_is_not_given_again():
    with reserved_domain_id() as first, reserved_domain_id() as second:
        assert first != second


def test_a_process_that_does_not_exit_in_time_fails_with_its_stacks(tmp_path):
    log = tmp_path / "sleeper.log"
    with log.open("wb") as out:
        sleeper = subprocess.Popen(
            [sys.executable, "-c", "import time\ndef nap():\n    print('napping', flush=True)"
             "\n    time.sleep(120)\nnap()"],
            env={**os.environ, "PYTHONFAULTHANDLER": "1"}, stdout=out,
            stderr=subprocess.STDOUT)
    quick = subprocess.Popen([sys.executable, "-c", "pass"])
    try:
        limit = time.monotonic() + 60.0  # in its nap, however slow the machine
        while "napping" not in log.read_text() and time.monotonic() < limit:
            time.sleep(0.05)
        assert "napping" in log.read_text(), "the sleeper did not start its nap"
        assert quick.wait(timeout=60.0) == 0
        stacks = r"(?s)sleeper did not exit.*--- sleeper ---.*in nap"
        with pytest.raises(AssertionError, match=stacks):
            exit_codes({"quick": quick, "sleeper": sleeper}, time.monotonic(),  # the grace alone
                       {"quick": tmp_path / "quick.log", "sleeper": log})
    finally:
        sleeper.kill()
        sleeper.wait()
