"""The demo's processes: started, watched, stopped, and what is done when one ends early.

:class:`Supervisor` starts each process in its own process group (forked or ``python -m``)
and stops them all; :class:`ExitPolicy` decides what ``--on-node-exit`` does with a node
that ends before the hunt, and :class:`Exits` applies it while the run goes on.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..cli import EXIT_BAD_INPUT
from ..core.io import write_json
from .processes import POLL_SEC, ForkedProcess, batch_scheduled

GRACE_SEC = 5.0
RECORDER = "recorder"
#: What ``--on-node-exit`` does when a hunter or the coordinator ends before the hunt.
ON_NODE_EXIT = ("stop", "continue", "respawn")
DEFAULT_ON_NODE_EXIT = "continue"
#: ``respawn``: restarts of one node at most, the first this long after it ended, each
#: next one twice as long after.
RESPAWN_LIMIT = 3
RESPAWN_DELAY_SEC = 1.0

#: The run's processes, ``{label: pid}``, in its ``logs/`` (for tools that watch them).
PIDS_FILE = "pids.json"


class Supervisor:
    """The processes of one run, each in its own process group.

    Each start rewrites ``logs/pids.json`` with the pid of every process started.

    With ``fork``, a process is forked from this one after its module was imported here,
    so that the graph's processes share one import of rclpy, NumPy and the nodes' code
    instead of each paying for its own (about half a second of CPU each, which seven
    processes on 2 cores wait for at every start); only a process that runs no DDS itself
    may fork (:func:`may_fork`). Without ``fork``, each process is a new interpreter
    (``python -m``).
    """

    def __init__(self, log_dir: Path, env: dict[str, str], fork: bool = False) -> None:
        self.log_dir = log_dir
        self.env = env
        self.fork = fork
        self.procs: dict[str, subprocess.Popen[bytes] | ForkedProcess] = {}
        self._specs: dict[str, tuple[str, list[str]]] = {}

    def start(self, label: str, module: str, args: Sequence[str]) -> None:
        """Start ``python -m module args...``, logging to ``logs/<label>.log``.

        The process runs under ``SCHED_BATCH`` where :func:`batch_scheduled` can set it.
        """
        self._specs[label] = (module, list(args))
        log_path = self.log_dir / f"{label}.log"  # a restart's log follows
        with batch_scheduled():
            if self.fork:
                self.procs[label] = ForkedProcess.start(module, list(args), log_path,
                                                        self.env, label)
            else:
                with log_path.open("ab") as log:
                    self.procs[label] = subprocess.Popen(
                        [sys.executable, "-m", module, *args], stdin=subprocess.DEVNULL,
                        stdout=log, stderr=subprocess.STDOUT, env=self.env,
                        start_new_session=True)
        write_json(self.log_dir / PIDS_FILE, {name: p.pid for name, p in self.procs.items()})

    def restart(self, label: str) -> int:
        """Start ``label`` again with its own arguments; return its new pid."""
        self.start(label, *self._specs[label])
        return self.procs[label].pid

    def ended(self) -> list[str]:
        """Labels of processes that have ended."""
        return [label for label, p in self.procs.items() if p.poll() is not None]

    def stop_all(self, last: Sequence[str] = ()) -> list[str]:
        """Stop every process still running, those named in ``last`` after the others.

        Return the ones that needed SIGKILL.
        """
        first = [label for label in self.procs if label not in last]
        return self._stop(first) + self._stop([label for label in last if label in self.procs])

    def _stop(self, labels: Sequence[str]) -> list[str]:
        killed = []
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            running = [(label, self.procs[label]) for label in labels
                       if self.procs[label].poll() is None]
            if not running:
                break
            for label, p in running:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    continue
                if sig is signal.SIGKILL:
                    killed.append(label)
            deadline = time.monotonic() + GRACE_SEC
            while time.monotonic() < deadline and any(p.poll() is None for _, p in running):
                time.sleep(POLL_SEC)
        for label in labels:
            self.procs[label].wait()
        return killed


@dataclass
class NodeExit:
    """A node's process that ended before the hunt did, and what was done about it."""

    label: str
    code: int
    after_sec: float
    action: str  # "stop", "continue", "respawn" or "gave up" (respawned too often)
    respawn_at: float | None = None
    respawned_after_sec: float | None = None

    def describe(self) -> str:
        """How it ended: ``exit code 1``, ``killed by SIGKILL``."""
        if self.code < 0:
            return f"killed by {signal.Signals(-self.code).name}"
        return f"exit code {self.code}"


class ExitPolicy:
    """What ``--on-node-exit`` does with each node that ends before the hunt.

    A world or recorder that ends, or a node refusing its configuration (exit code 2: it
    would refuse it again), always stops the run; otherwise ``stop`` stops it,
    ``continue`` goes on without the node, and ``respawn`` restarts it
    :data:`RESPAWN_LIMIT` times at most, :data:`RESPAWN_DELAY_SEC` after it ended,
    doubling each time, then goes on without it.
    """

    def __init__(self, policy: str) -> None:
        self.policy = policy
        self.exits: list[NodeExit] = []
        self._restarts: Counter[str] = Counter()

    def on_exit(self, label: str, code: int, after_sec: float) -> NodeExit:
        """Decide about ``label``, which ended with ``code`` ``after_sec`` into the run."""
        if label in ("world", RECORDER) or code == EXIT_BAD_INPUT or self.policy == "stop":
            event = NodeExit(label, code, after_sec, "stop")
        elif self.policy == "continue":
            event = NodeExit(label, code, after_sec, "continue")
        elif self._restarts[label] >= RESPAWN_LIMIT:
            event = NodeExit(label, code, after_sec, "gave up")
        else:
            delay = RESPAWN_DELAY_SEC * 2 ** self._restarts[label]
            self._restarts[label] += 1
            event = NodeExit(label, code, after_sec, "respawn", after_sec + delay)
        self.exits.append(event)
        return event

    def restarts(self, label: str) -> int:
        """How often ``label`` was respawned so far."""
        return self._restarts[label]


class Exits:
    """The nodes' ends during a run, handled as the ``--on-node-exit`` policy says."""

    def __init__(self, supervisor: Supervisor, policy: ExitPolicy,
                 hunt_over: Callable[[], bool], clean_grace: float = 0.0) -> None:
        self.supervisor = supervisor
        self.policy = policy
        self.hunt_over = hunt_over
        self.clean_grace = clean_grace
        self.handled: set[int] = set()  # pids whose end was dealt with
        self.ended_at: dict[int, float] = {}  # when each end was first seen
        self.respawns: list[NodeExit] = []

    def handle(self, now: float) -> bool:
        """Deal with the nodes that ended since the last call; tell whether to stop.

        Nodes end by themselves (code 0) once they hear the hunt is over; any end before
        ``hunt_over()`` says so, whatever its exit code (a SIGTERM ends a node with 0), or
        a recorder gone before the world, goes to the policy. An end with code 0 is first
        given ``clean_grace`` seconds for ``hunt_over()`` to come true (``--no-world``: a
        hunter may end on the other world's end a moment before the coordinator writes
        it). ``now``: seconds into the run.
        """
        procs = self.supervisor.procs
        stop = False
        for label in self.supervisor.ended():
            proc = procs[label]
            code = proc.poll()
            if label == "world" or proc.pid in self.handled or code is None:
                continue
            if code == 0 and label != RECORDER and self.hunt_over():
                self.handled.add(proc.pid)
                continue
            first = self.ended_at.setdefault(proc.pid, now)
            if code == 0 and label != RECORDER and now - first < self.clean_grace:
                continue  # looked at again at the next call
            self.handled.add(proc.pid)
            event = self.policy.on_exit(label, code, first)
            print(f"run_demo: {_exit_line(event, self.policy, self.supervisor)}",
                  file=sys.stderr)
            stop = stop or event.action == "stop"
            if event.action == "respawn":
                self.respawns.append(event)
        return stop

    def respawn_due(self, now: float) -> None:
        """Restart the nodes whose respawn delay is over at ``now``."""
        for event in [e for e in self.respawns if e.respawn_at is not None
                      and now >= e.respawn_at]:
            self.respawns.remove(event)
            pid = self.supervisor.restart(event.label)
            event.respawned_after_sec = now
            print(f"run_demo: {event.label} respawned (pid {pid}, restart "
                  f"{self.policy.restarts(event.label)} of {RESPAWN_LIMIT})", file=sys.stderr)


def _exit_line(event: NodeExit, policy: ExitPolicy, supervisor: Supervisor) -> str:
    """What ``run_demo`` says when a node ends before the hunt does."""
    what = f"{event.label} ended before the hunt did ({event.describe()}, after " \
           f"{event.after_sec:.1f} s)"
    if event.action == "stop":
        why = ("it refused its configuration" if event.code == EXIT_BAD_INPUT
               else "the run needs it" if event.label in ("world", RECORDER)
               else "--on-node-exit stop")
        return f"{what}; {why}: stopping; see {supervisor.log_dir}"
    if event.action == "continue":
        return f"{what}; the hunt goes on without it"
    if event.action == "gave up":
        return f"{what}; respawned {RESPAWN_LIMIT} times already: the hunt goes on without it"
    assert event.respawn_at is not None
    return (f"{what}; respawning it in {event.respawn_at - event.after_sec:g} s "
            f"(restart {policy.restarts(event.label)} of {RESPAWN_LIMIT})")


class LogTail:
    """The warnings and errors a node writes to its log, as they come.

    ``only``: relay just the lines that hold one of these texts (none: every line).
    """

    def __init__(self, path: Path, label: str, only: tuple[str, ...] = ()) -> None:
        self.path = path
        self.label = label
        self.only = only
        self._offset = 0
        self._rest = b""

    def relay(self) -> list[str]:
        """Print each new ``[WARN]`` or ``[ERROR]`` line, ``run_demo: <label>: <message>``.

        Return the messages printed.
        """
        try:
            with self.path.open("rb") as file:
                file.seek(self._offset)
                data = file.read()
        except OSError:
            return []  # not written yet
        self._offset += len(data)
        *lines, self._rest = (self._rest + data).split(b"\n")
        relayed = []
        for raw in lines:
            line = raw.decode("utf-8", "replace")
            if line.startswith(("[WARN]", "[ERROR]")) and (
                    not self.only or any(text in line for text in self.only)):
                message = line.split("]: ", 1)[-1]
                print(f"run_demo: {self.label}: {message}", file=sys.stderr, flush=True)
                relayed.append(message)
        return relayed
