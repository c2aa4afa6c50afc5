"""Helpers for launch-free ROS 2 tests: isolated contexts and bounded spinning.

Every test graph gets its own ``rclpy`` :class:`~rclpy.context.Context` on a ROS domain of
its own, with localhost-only discovery, so tests can run side by side with each other (in
several pytest processes) and with a demo. Use them through the fixtures of ``conftest.py``
(``ros_context``, ``ros_executor``, ``ros_node``); import :func:`spin_until` from here::

    from ros_testing import spin_until
"""

from __future__ import annotations

import dataclasses
import fcntl
import itertools
import os
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

import rclpy
import yaml
from rclpy.context import Context
from rclpy.executors import Executor

from wolfhunt_ros.core.config import scenario_to_dict
from wolfhunt_ros.core.generate import random_scenario

#: ROS domain ids the tests take their domains from (inclusive bounds). Override with
#: WOLFHUNT_TEST_DOMAIN_IDS="FIRST-LAST".
DEFAULT_DOMAIN_IDS = (100, 199)

#: Where the per-domain lock files live: a domain is in use while its file is locked.
LOCK_DIR = Path(tempfile.gettempdir()) / "wolfhunt-ros-domains"

#: The longest a single ``spin_once`` blocks inside :func:`spin_until`.
SPIN_STEP_SEC = 0.05

#: Discovery and transport settings of every test graph (read by the RMW at node creation).
ISOLATION_ENV = {
    # Only participants on this machine are discovered.
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    # Fast DDS's shared-memory transport can freeze processes at exit; UDP has no such issue.
    "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4",
    # Quicker discovery and acknowledgements, as run_demo.sh has them.
    "FASTRTPS_DEFAULT_PROFILES_FILE": str(Path(__file__).resolve().parents[1] / "config"
                                          / "fastdds.xml"),
}


def apply_isolation_env() -> None:
    """Set the process environment every test graph needs, before any context is made."""
    os.environ.update(ISOLATION_ENV)
    # The deprecated switch would conflict with ROS_AUTOMATIC_DISCOVERY_RANGE.
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    # Keep ROS log files out of the home directory.
    if "ROS_LOG_DIR" not in os.environ:
        os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="wolfhunt-ros-log-")


def domain_id_range() -> tuple[int, int]:
    """Return the inclusive range of ROS domain ids the tests may use."""
    spec = os.environ.get("WOLFHUNT_TEST_DOMAIN_IDS")
    if not spec:
        return DEFAULT_DOMAIN_IDS
    first, _, last = spec.partition("-")
    low, high = int(first), int(last or first)
    if not 0 <= low <= high <= 232:
        raise ValueError(f"WOLFHUNT_TEST_DOMAIN_IDS={spec!r} is not a range within 0-232")
    return low, high


#: Reservations made by this process so far (:func:`reserved_domain_id`).
_RESERVATIONS = itertools.count()


@contextmanager
def reserved_domain_id() -> Iterator[int]:
    """Reserve a ROS domain id no other test on this machine uses while the block runs.

    The search starts at an offset derived from the process id and the pytest-xdist worker,
    and each id is claimed with an exclusive lock on a file in :data:`LOCK_DIR`, so
    concurrent test processes never share a domain. Each reservation of a process starts
    one id further than its last, so that a test does not take the domain the test before
    it used: a participant of a process that test killed lingers there for its lease (20 s).
    """
    low, high = domain_id_range()
    span = high - low + 1
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0").lstrip("gw")
    start = (os.getpid() * 7 + (int(worker) if worker.isdigit() else 0) * 13
             + next(_RESERVATIONS)) % span
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    for offset in range(span):
        domain_id = low + (start + offset) % span
        handle: IO[str] = open(LOCK_DIR / f"{domain_id}.lock", "a")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        try:
            yield domain_id
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()
        return
    raise RuntimeError(f"all ROS domain ids {low}-{high} are in use by other tests")


@contextmanager
def isolated_context(domain_id: int) -> Iterator[Context]:
    """Yield a fresh, initialised rclpy context on ``domain_id``; shut it down afterwards."""
    apply_isolation_env()
    context = Context()
    rclpy.init(args=[], context=context, domain_id=domain_id)
    try:
        yield context
    finally:
        context.try_shutdown()


def spin_until(
    executor: Executor,
    predicate: Callable[[], bool],
    timeout_sec: float,
) -> bool:
    """Spin ``executor`` until ``predicate()`` holds or ``timeout_sec`` has passed.

    Each ``spin_once`` blocks at most :data:`SPIN_STEP_SEC`, so the wait is bounded. The
    predicate is checked before the first spin and after each one.

    :return: whether the predicate held before the deadline.
    """
    deadline = time.monotonic() + timeout_sec
    while not predicate():
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return predicate()
        executor.spin_once(timeout_sec=min(SPIN_STEP_SEC, remaining))
    return True


def process_state(pid: int) -> str:
    """A process's state letter (``R``, ``S``, ``Z`` for a zombie, ...), ``gone`` if none."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except (OSError, IndexError):
        return "gone"


def process_alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    return process_state(pid) not in ("gone", "Z")


def processes_mentioning(text: str) -> list[tuple[int, str]]:
    """``(pid, command line)`` of live processes whose arguments contain ``text``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if text in cmdline and entry.name != str(os.getpid()):
            found.append((int(entry.name), cmdline))
    return found


#: How long a process that did not exit in time gets to print its threads' stacks.
STACKS_SEC = 5.0
#: How long each process is still waited for once the deadline has passed (the one before
#: may have ended just in time).
EXIT_GRACE_SEC = 5.0


def exit_codes(procs: dict[str, subprocess.Popen], deadline: float,
               logs: dict[str, Path]) -> dict[str, int]:
    """Every process's exit code, once each has ended by ``deadline`` (``time.monotonic``).

    Each is waited for until the deadline, and at least :data:`EXIT_GRACE_SEC`. Those still
    running then fail the test, with their logs: each is first sent SIGABRT, on which
    Python's faulthandler (on in a process started with ``PYTHONFAULTHANDLER=1`` in its
    environment) writes every thread's stack to its log. The failure says where they hung,
    not only that they did.
    """
    codes, hung = {}, []
    for name, proc in procs.items():
        try:
            codes[name] = proc.wait(timeout=max(deadline - time.monotonic(), EXIT_GRACE_SEC))
        except subprocess.TimeoutExpired:
            hung.append(name)
    for name in hung:
        procs[name].send_signal(signal.SIGABRT)
    for name in hung:
        try:
            procs[name].wait(timeout=STACKS_SEC)
        except subprocess.TimeoutExpired:
            pass
    if hung:
        tails = "\n".join(f"--- {name} ---\n{logs[name].read_text(errors='replace')[-20000:]}"
                          for name in hung)
        raise AssertionError(f"{', '.join(hung)} did not exit in time; their logs, with "
                             f"their stacks on SIGABRT:\n{tails}")
    return codes


DEMO = Path(__file__).resolve().parents[1] / "scripts" / "run_demo.sh"
#: Bounded waits for a run of the demo, generous for a loaded 2-core machine.
RUN_TIMEOUT_SEC = 300


def demo_env(domain_id: int) -> dict[str, str]:
    """The environment of a demo run on ``domain_id``."""
    return {**os.environ, "ROS_DOMAIN_ID": str(domain_id)}


#: How long a demo may take to stop its processes after SIGINT (run_demo.sh escalates to
#: SIGTERM and SIGKILL 5 s apart, the recorder last) before a test kills it.
DEMO_STOP_SEC = 60.0


def stop_demo(demo: subprocess.Popen) -> None:
    """Stop a ``run_demo.sh`` still running at the end of a test, its processes with it.

    SIGINT first, so that the launcher stops every process it started (a SIGKILL would leave
    them running without it), then SIGKILL if it has not ended in :data:`DEMO_STOP_SEC`.
    """
    if demo.poll() is not None:
        return
    demo.send_signal(signal.SIGINT)
    try:
        demo.wait(timeout=DEMO_STOP_SEC)
    except subprocess.TimeoutExpired:
        demo.kill()
        demo.wait()


def two_prey_config(path: Path, scene: int, strategy: str = "paper") -> Path:
    """Write a small scene of two prey to ``path`` (YAML) and return it.

    The random scene ``scene`` of :mod:`wolfhunt_ros.core.generate`: 20 x 20, 6 robots, 6
    obstacles, 2 prey; its seed is ``scene``. Scenes 0 and 1 end in 10 to 20 iterations.
    """
    scenario = dataclasses.replace(random_scenario(scene, 6, 6, n_prey=2), strategy=strategy)
    path.write_text(yaml.safe_dump(scenario_to_dict(scenario), sort_keys=False))
    return path
