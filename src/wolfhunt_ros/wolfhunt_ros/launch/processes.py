"""How the demo starts its processes: forked after one import, under ``SCHED_BATCH``.

:class:`ForkedProcess` forks a child that runs a module's ``main()`` as ``python -m`` would,
so that the graph's processes share one import of rclpy, NumPy and the nodes' code;
:func:`may_fork` says whether this process may fork (it runs no DDS);
:func:`batch_scheduled` starts processes under ``SCHED_BATCH``.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import resource
import signal
import subprocess
import sys
import time
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import NoReturn

#: How often the launcher looks at its processes: a user waits up to this for each end.
POLL_SEC = 0.02


@contextlib.contextmanager
def batch_scheduled() -> Iterator[None]:
    """Run the block with this thread under ``SCHED_BATCH``: the processes it starts inherit it.

    On one machine a graph's processes are many, and each message a process publishes
    wakes each process that subscribes to it. Under the default policy a woken process
    preempts the one that publishes, so a world sending a step's poses is taken off the CPU
    after each, and a hunter runs once for each pose. Under ``SCHED_BATCH`` a woken process
    does not preempt: the sender finishes its burst, and the others then take several
    messages at each wake (docs/performance.md, "Benchmarks"). The child inherits the
    policy, and so does every thread it starts.

    Only a thread under the default policy (``SCHED_OTHER``) switches, and it switches back
    after the block (which any user may do); a thread under another policy, or where the
    system refuses the switch, starts its processes under its own policy.
    """
    switched = False
    if os.sched_getscheduler(0) == os.SCHED_OTHER:
        try:
            os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
            switched = True
        except OSError:
            pass
    try:
        yield
    finally:
        if switched:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def may_fork() -> bool:
    """Whether this process may fork the graph's processes: it runs no DDS.

    A fork copies memory, not threads: the child of a process whose DDS threads run could
    find their locks held and hang. Fast DDS names its threads ``dds.*``; the launcher as a
    program runs none, a test or a tool that calls :func:`main` may.
    """
    for task in Path("/proc/self/task").iterdir():
        try:
            if (task / "comm").read_text().startswith("dds."):
                return False
        except OSError:  # the thread ended meanwhile
            continue
    return True


class ForkedProcess:
    """A child forked from this process to run a module, like ``python -m`` would.

    It has the part of :class:`subprocess.Popen`'s interface the supervisor and its users
    need: ``pid``, ``returncode``, ``poll()`` and ``wait()``.
    """

    #: The signals held back while forking: the child must not run the parent's handlers.
    SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM})

    def __init__(self, pid: int) -> None:
        self.pid = pid
        self.returncode: int | None = None

    @classmethod
    def start(cls, module: str, args: list[str], log_path: Path, env: dict[str, str],
              name: str = "") -> ForkedProcess:
        """Import ``module`` here (once), then fork a child that runs its ``main()``.

        The child is like what ``Popen([python, -m, module, *args], start_new_session=True)``
        with stdin from ``/dev/null`` and stdout and stderr appended to ``log_path`` would
        start, in ``env``: in a session of its own, with the default SIGINT and SIGTERM
        handlers, and no other descriptor. Unlike it, its command line is this process's
        (its name, ``/proc/<pid>/comm``, is ``name``; this returns once the session and
        the name are set), and it ends with ``os._exit``: no ``atexit`` handler runs.
        """
        importlib.import_module(module)
        _load_type_support()
        for stream in (sys.stdout, sys.stderr):
            stream.flush()  # else the child would write the parent's pending output again
        ready, told = os.pipe()  # the child says it has its own session
        held = signal.pthread_sigmask(signal.SIG_BLOCK, cls.SIGNALS)
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child; its end is os._exit
            os.close(ready)
            _run_forked(module, args, log_path, env, name, told, held)
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        os.close(told)
        os.read(ready, 1)  # nothing (EOF) if the child ended first
        os.close(ready)
        return cls(pid)

    def poll(self) -> int | None:
        """The exit code (negative: killed by that signal) once it ended, else ``None``."""
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait until it ends (at most ``timeout`` s: then :class:`subprocess.TimeoutExpired`)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while (code := self.poll()) is None:
            if deadline is not None and time.monotonic() > deadline:
                raise subprocess.TimeoutExpired(f"pid {self.pid}", timeout or 0.0)
            time.sleep(POLL_SEC)
        return code


def _load_type_support() -> None:
    """Load the C type support of every ROS message and service type imported so far.

    rclpy loads it when a node first uses a type (a few tens of milliseconds for the first
    type of a package); loaded here, before a fork, it is loaded once for every child.
    """
    from rclpy.type_support import check_for_type_support  # noqa: PLC0415 - fork path only

    for name, module in list(sys.modules.items()):
        if "._" in name and name.split(".")[-2] in ("msg", "srv"):
            for value in vars(module).values():
                if type(value).__name__.startswith("Metaclass_"):
                    check_for_type_support(value)


def _run_forked(module: str, args: list[str], log_path: Path, env: dict[str, str],
                name: str, told: int, held: set[int | signal.Signals]
                ) -> NoReturn:  # pragma: no cover - runs in the forked child
    """The child of :meth:`ForkedProcess.start`: set up as a new process would be, run.

    It comes with SIGINT and SIGTERM blocked; a signal the parent's process group got since
    the fork is dropped (``SIG_IGN``), not handled by the parent's handlers.
    """
    code = 1
    try:
        os.setsid()
        for sig in ForkedProcess.SIGNALS:
            signal.signal(sig, signal.SIG_IGN)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        if name:
            Path("/proc/self/comm").write_text(name[:15], encoding="utf-8")
        os.write(told, b"s")
        log = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(log, 1)
        os.dup2(log, 2)
        os.closerange(3, resource.getrlimit(resource.RLIMIT_NOFILE)[0])
        # New streams on the new descriptors: the parent's may be anything (a test's capture).
        sys.stdin = open(0, closefd=False)  # noqa: SIM115 - the process's own, never closed
        sys.stdout = open(1, "w", buffering=1, closefd=False)  # noqa: SIM115
        sys.stderr = open(2, "w", buffering=1, closefd=False)  # noqa: SIM115
        os.environ.clear()
        os.environ.update(env)
        sys.argv = [str(Path(sys.modules[module].__file__ or module)), *args]
        try:
            status: object = sys.modules[module].main()
        except SystemExit as exc:
            status = exc.code
        # As the interpreter ends on sys.exit(status): None is 0, a text is printed and 1.
        if status is not None and not isinstance(status, int):
            print(status, file=sys.stderr)
        code = status if isinstance(status, int) else int(status is not None)
    except BaseException:
        traceback.print_exc()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
