"""``wolfhunt-demo``: run the node graph as separate processes and stop them all.

Starts a live view (``wolfhunt-view``, with ``--view``; the rest starts once it serves), a
recorder (``wolfhunt-record`` into ``bag/``, unless ``--no-record``), a world, a
coordinator and one hunter per robot of the config, each in its own process (hunters in
their robot's namespace), in the domain ``ROS_DOMAIN_ID`` names. It waits for the world to
end the hunt, prints the outcome, and stops every process it started, the recorder last:
SIGINT, then SIGTERM, then SIGKILL, each after a grace period, also when it is interrupted
itself (Ctrl-C, SIGTERM) or when the run exceeds ``--timeout``. Then it checks the bag and
draws ``hunt.png`` (unless ``--no-plot``).

With ``--no-world`` it starts only the brains, in real time, against whatever world
publishes the robots' and the prey's poses and obeys their ``cmd_vel``: the coordinator,
one hunter per robot of the config and (unless ``--no-record``) a recorder of every topic;
they run until SIGINT, SIGTERM or ``--timeout``.

Exit codes: 0 the run completed (captured or not; with ``--no-world``, a clean stop), 1 it
did not (timeout, a node failed, interrupted) or its bag is incomplete, 2 bad input (a view
that cannot serve on its port included).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import multiprocessing
import os
import re
import resource
import signal
import subprocess
import sys
import textwrap
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from multiprocessing.connection import Connection
from pathlib import Path
from types import FrameType
from typing import Any, NoReturn

import yaml

from ..cli import (
    EXIT_BAD_INPUT,
    EXIT_INCOMPLETE,
    HELP_WIDTH,
    PREY_MOTIONS,
    add_hunt_options,
    result_line,
    strategies_help,
)
from ..core.config import (
    ConfigError,
    Scenario,
    config_file,
    default_scenario_path,
    load_with_overrides,
    scenario_to_dict,
)
from ..core.io import read_jsonl, write_json
from ..graph.topics import TARGET_CMD_VEL, brain_params, graph_topics, hunter_remaps
from ..tools.bagfile import BagError, counts_in, opened_bag, trace_in
from ..tools.view import SERVING

GRACE_SEC = 5.0
#: How often the launcher looks at its processes: a user waits up to this for each end.
POLL_SEC = 0.02
RECORDER = "recorder"
VIEW = "view"
#: The layout of the live view, for Foxglove and Lichtblick.
VIEW_LAYOUT = "docs/wolfhunt_layout.json"
#: What ``--on-node-exit`` does when a hunter or the coordinator ends before the hunt.
ON_NODE_EXIT = ("stop", "continue", "respawn")
DEFAULT_ON_NODE_EXIT = "continue"
#: ``respawn``: restarts of one node at most, the first this long after it ended, each
#: next one twice as long after.
RESPAWN_LIMIT = 3
RESPAWN_DELAY_SEC = 1.0
#: ``--prey teleop``: the prey obeys a Twist on /target/cmd_vel (the world's prey:=teleop).
TELEOP = "teleop"
DEFAULT_ENV = {
    # Only this machine's participants; a user's own setting wins.
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    # Fast DDS's shared-memory transport can freeze processes at exit; UDP cannot. (The
    # wheels' Fast DDS keeps shared memory open all the same: docs/performance.md.)
    "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4",
    # Quicker discovery and acknowledgements (config/fastdds.xml says how and why).
    "FASTRTPS_DEFAULT_PROFILES_FILE": str(config_file("fastdds.xml")),
}


class Interrupted(Exception):
    """The launcher received SIGINT or SIGTERM."""


class ViewFailed(Exception):
    """The live view ended before it served: its one-line error."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="run_demo.sh", description=textwrap.fill(
            "Run a hunt as a ROS 2 node graph of separate processes (world, coordinator, "
            "one hunter per robot).", HELP_WIDTH),
        epilog=strategies_help(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", help="scenario YAML (default: the paper's scenario)")
    parser.add_argument("--seed", type=int, help="random seed (overrides the file's)")
    parser.add_argument("--max-iterations", type=int, help="iteration limit")
    parser.add_argument("--out", help="run folder (default: a new folder under runs/)")
    parser.add_argument("--realtime", action="store_true",
                        help="fixed control rate instead of lockstep")
    add_hunt_options(parser, f", or {TELEOP}: the prey obeys a Twist on /target/cmd_vel")
    parser.add_argument("--timeout", type=float, default=600.0,
                        help="wall-clock limit of the whole run in seconds (default 600)")
    parser.add_argument("--no-record", action="store_true",
                        help="do not record the run's topics to bag/")
    parser.add_argument("--no-plot", action="store_true",
                        help="do not draw the summary picture hunt.png")
    parser.add_argument("--view", action="store_true", help="serve the hunt live to "
                        "Foxglove or Lichtblick (wolfhunt-view, on 127.0.0.1)")
    parser.add_argument("--view-port", type=int, help="the view's TCP port (default "
                        "wolfhunt-view's, 8765; 0: any free port)")
    parser.add_argument("--no-world", action="store_true",
                        help="start only the coordinator and the hunters, in real time, "
                        "against another world that publishes /<robot>/pose and each "
                        "prey's /<prey>/pose (/target/pose, /target_2/pose, ...; "
                        "geometry_msgs/Pose) and obeys /<robot>/cmd_vel "
                        "(geometry_msgs/Twist); they run until SIGINT, SIGTERM or "
                        "--timeout")
    parser.add_argument("--on-node-exit", choices=ON_NODE_EXIT, default=DEFAULT_ON_NODE_EXIT,
                        help="when a hunter or the coordinator ends before the hunt: stop "
                        "the run, continue without it, or respawn it (at most "
                        f"{RESPAWN_LIMIT} times, {RESPAWN_DELAY_SEC:g} s after, doubling); "
                        f"default {DEFAULT_ON_NODE_EXIT}. A world or recorder that ends "
                        "stops the run")
    return parser


def _default_out(seed: int) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    base = Path.cwd() / "runs"
    candidate = base / f"{stamp}-seed{seed}"
    n = 1
    while candidate.exists():
        n += 1
        candidate = base / f"{stamp}-seed{seed}-{n}"
    return candidate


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


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        scenario, out = _settings(args)
    except ConfigError as exc:
        print(f"run_demo: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    write_scenario(out / "scenario.yaml", scenario)
    env = {**DEFAULT_ENV, **os.environ, "ROS_LOG_DIR": str(out / "logs" / "ros")}
    supervisor = Supervisor(out / "logs", env, fork=may_fork())
    print(_banner(args, scenario, out, env.get("ROS_DOMAIN_ID", "0")), flush=True)
    picture = Picture(out / "trace.jsonl", scenario, out / "hunt.png")
    plot = not (args.no_plot or args.no_world)
    if plot:  # drawn while the other processes stop and the bag is checked
        picture.prepare()
    try:
        return _run(args, scenario, out, supervisor, picture if plot else None)
    finally:
        picture.cancel()


def _run(args: argparse.Namespace, scenario: Scenario, out: Path, supervisor: Supervisor,
         picture: Picture | None) -> int:
    """Run the graph, stop it and report; return the exit code."""
    clock = RunTimes()
    policy = ExitPolicy(args.on_node_exit)
    draw = picture.start if picture is not None else (lambda: None)
    outcome, killed = _supervise(supervisor, args, scenario, out, policy, draw)
    clock.stopped = time.monotonic()
    if killed:
        print(f"run_demo: {', '.join(killed)} did not stop and were killed", file=sys.stderr)
    if outcome == EXIT_BAD_INPUT:
        return outcome
    elapsed = clock.stopped - clock.started
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = usage.ru_utime + usage.ru_stime
    print(f"run_demo: {len(supervisor.procs)} processes, {elapsed:.1f} s wall, {cpu:.1f} s CPU "
          f"({100 * cpu / max(elapsed, 1e-9):.0f}% of one core)")
    if args.no_world:
        _report_outages({}, policy)
        if not args.no_record and not _report_bag(out / "bag", None):
            outcome = EXIT_INCOMPLETE
    else:
        outcome = _report_hunt(args, out, policy, picture, clock, outcome)
    print(f"run_demo: results in {out}")
    return outcome


def _banner(args: argparse.Namespace, scenario: Scenario, out: Path, domain: str) -> str:
    """The first line of a run: what runs, on which domain, into which folder."""
    if args.no_world:
        return (f"run_demo: the brains of {len(scenario.robots)} robots, seed {scenario.seed}, "
                f"strategy {scenario.strategy}, realtime, against another world, "
                f"ROS_DOMAIN_ID={domain}, run folder {out}")
    prey = TELEOP if args.prey == TELEOP else scenario.prey.motion
    if prey == "evasive":
        prey += f" at {scenario.prey.speed_ratio:g} x v_max"
    count = len(scenario.target.starts)
    return (f"run_demo: {len(scenario.robots)} robots, "
            + (f"{count} prey, " if count > 1 else "") + f"seed {scenario.seed}, strategy "
            f"{scenario.strategy}, prey {prey}, {'realtime' if args.realtime else 'lockstep'}, "
            f"ROS_DOMAIN_ID={domain}, run folder {out}")


@dataclass
class RunTimes:
    """When a run started (monotonic and epoch seconds) and when its processes stopped."""

    started: float = field(default_factory=time.monotonic)
    epoch: float = field(default_factory=time.time)
    stopped: float = 0.0


def _report_hunt(args: argparse.Namespace, out: Path, policy: ExitPolicy,
                 picture: Picture | None, clock: RunTimes, outcome: int) -> int:
    """Report a hunt of our world: its result, outages, bag, picture and timing.

    Return the outcome, made :data:`EXIT_INCOMPLETE` when the summary is missing or
    incomplete or the bag does not hold the run.
    """
    summary_path = out / "summary.json"
    if summary_path.is_file():
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        if not summary.get("complete", False):
            outcome = EXIT_INCOMPLETE
            print("run_demo: the run was stopped early: summary.json is marked incomplete")
        print(f"run_demo: {result_line(summary)}")
        _report_outages(summary, policy)
    else:
        outcome = EXIT_INCOMPLETE
        print(f"run_demo: no summary was written; see {out / 'logs'}", file=sys.stderr)
    trace_path = out / "trace.jsonl"
    # A completed lockstep run's bag must rebuild its trace: else messages were lost.
    whole = trace_path if outcome == 0 and not args.realtime else None
    if not args.no_record and not _report_bag(out / "bag", whole):
        outcome = EXIT_INCOMPLETE
    checked = time.monotonic()
    if picture is not None and trace_path.is_file():
        picture.finish()
    done = time.monotonic()
    hunt = _hunt_times(out / "logs" / "world.log", clock.epoch)
    if hunt is not None:
        stop = clock.stopped - clock.started - hunt[1]
        print(f"run_demo: timing: start {hunt[0]:.2f} s, hunt {hunt[1] - hunt[0]:.2f} s, "
              f"stop {stop:.2f} s, bag check {checked - clock.stopped:.2f} s, "
              f"picture {done - checked:.2f} s; total {done - clock.started:.2f} s")
    return outcome


def _settings(args: argparse.Namespace) -> tuple[Scenario, Path]:
    """The run's scenario (the config with the command line's overrides) and its folder.

    :raises ConfigError: a bad option or configuration; the folder is made here.
    """
    config = Path(args.config).resolve() if args.config else default_scenario_path()
    if args.prey not in (None, *PREY_MOTIONS, TELEOP):
        raise ConfigError("--prey", f"{args.prey!r} is not a known choice",
                          ", ".join((*PREY_MOTIONS, TELEOP)))
    if args.no_world:
        for option in ("prey", "prey_speed_ratio"):
            if getattr(args, option) is not None:
                flag = "--" + option.replace("_", "-")
                raise ConfigError(flag, "with --no-world the prey is the other world's",
                                  f"--no-world without {flag}")
    scenario = load_with_overrides(
        config, seed=args.seed, max_iterations=args.max_iterations, strategy=args.strategy,
        motion=None if args.prey == TELEOP else args.prey, speed_ratio=args.prey_speed_ratio)
    if args.prey == TELEOP and len(scenario.target.starts) > 1:
        raise ConfigError("--prey", f"{TELEOP} drives one prey, and the config has "
                          f"{len(scenario.target.starts)}", ", ".join(PREY_MOTIONS))
    if not args.timeout > 0:
        raise ConfigError("--timeout", f"{args.timeout} is not positive", "seconds > 0")
    if args.view_port is not None and not args.view:
        raise ConfigError("--view-port", "given without --view", "--view --view-port P")
    if args.view_port is not None and not 0 <= args.view_port <= 65535:
        raise ConfigError("--view-port", f"{args.view_port} is not a TCP port", "0-65535")
    out = Path(args.out).resolve() if args.out else _default_out(scenario.seed)
    if out.exists() and any(out.iterdir()):
        raise ConfigError("--out", f"{out} is not empty (it holds an earlier run?)",
                          "a new or empty folder")
    try:
        (out / "logs").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError("--out", f"{out} cannot be created ({exc.strerror})",
                          "a writable folder") from None
    return scenario, out


def _supervise(supervisor: Supervisor, args: argparse.Namespace, scenario: Scenario,
               out: Path, policy: ExitPolicy,
               world_done: Callable[[], None] = lambda: None) -> tuple[int, list[str]]:
    """Start the graph, watch it until it ends, and stop it; return the outcome.

    The outcome is 0 when the world ended the hunt and wrote its summary (with
    ``--no-world``: when the run was stopped cleanly, by a signal or ``--timeout``, or
    every brain ended by itself), else 1. A node that ends before the hunt is handled by
    ``policy`` (``--on-node-exit``). ``world_done`` is called as soon as the world has
    ended the hunt, before the other processes are stopped. Also return the processes
    that had to be killed.
    """
    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise Interrupted(signal.Signals(signum).name)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    outcome = EXIT_INCOMPLETE
    started = time.monotonic()
    exits = Exits(supervisor, policy)
    try:
        if args.view:
            url = _start_view(supervisor, args.view_port, started + args.timeout)
            print(f"run_demo: live view on {url} (Foxglove or Lichtblick; layout "
                  f"{VIEW_LAYOUT})", flush=True)
        _start_graph(supervisor, args, scenario, out)
        world = supervisor.procs.get("world")
        while world is None or world.poll() is None:
            now = time.monotonic() - started
            if now > args.timeout:
                if args.no_world:
                    print(f"run_demo: {args.timeout:g} s are over: stopping")
                    outcome = 0
                else:
                    print(f"run_demo: timeout after {args.timeout:g} s", file=sys.stderr)
                break
            if exits.handle(now):
                break
            exits.respawn_due(now)
            if args.no_world and all(supervisor.procs[label].poll() == 0
                                     for label in supervisor.procs if label != RECORDER):
                print("run_demo: every node ended its run: the hunt is over")
                outcome = 0
                break
            time.sleep(POLL_SEC)
        if world is not None and world.poll() == 0:
            outcome = 0
            world_done()
    except Interrupted as exc:
        print(f"run_demo: {exc}: stopping", file=sys.stderr)
        if args.no_world:
            outcome = 0
    except ViewFailed as exc:
        print(f"run_demo: error: --view-port: {exc}", file=sys.stderr)
        outcome = EXIT_BAD_INPUT
    finally:
        # A second Ctrl-C must not cut the clean-up short.
        for s in previous:
            signal.signal(s, signal.SIG_IGN)
        # The recorder goes last, so that it still hears the others' final messages.
        killed = supervisor.stop_all(last=(RECORDER,))
        for s, handler in previous.items():
            signal.signal(s, handler)
    return outcome, killed


class Exits:
    """The nodes' ends during a run, handled as the ``--on-node-exit`` policy says."""

    def __init__(self, supervisor: Supervisor, policy: ExitPolicy) -> None:
        self.supervisor = supervisor
        self.policy = policy
        self.handled: set[int] = set()  # pids whose end was dealt with
        self.respawns: list[NodeExit] = []

    def handle(self, now: float) -> bool:
        """Deal with the nodes that ended since the last call; tell whether to stop.

        Nodes end by themselves (code 0) once they hear the hunt is over; any other end,
        or a recorder gone before the world, goes to the policy. ``now``: seconds into
        the run.
        """
        procs = self.supervisor.procs
        stop = False
        for label in self.supervisor.ended():
            proc = procs[label]
            code = proc.poll()
            if label == "world" or proc.pid in self.handled or code is None:
                continue
            self.handled.add(proc.pid)
            if code == 0 and label != RECORDER:
                continue
            event = self.policy.on_exit(label, code, now)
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


def _report_outages(summary: dict[str, Any], policy: ExitPolicy) -> None:
    """The nodes that ended before the hunt, and the iterations the hunt went without them."""
    for event in policy.exits:
        back = (f"respawned after {event.respawned_after_sec:.1f} s"
                if event.respawned_after_sec is not None else "not restarted")
        print(f"run_demo: {event.label}: ended after {event.after_sec:.1f} s "
              f"({event.describe()}), {back}")
    for outage in summary.get("outages", []):
        if outage["to_iteration"] is None:
            print(f"run_demo: {outage['node']} missed the hunt from iteration "
                  f"{outage['from_iteration']} to its end ({outage['iterations']} iterations)")
        else:
            print(f"run_demo: {outage['node']} missed iterations {outage['from_iteration']}-"
                  f"{outage['to_iteration'] - 1} ({outage['iterations']}), then took part "
                  "again")


def write_scenario(path: Path, scenario: Scenario) -> None:
    """Write the run's effective scenario (overrides applied), for its nodes, replots, reruns."""
    text = yaml.safe_dump(scenario_to_dict(scenario), sort_keys=False)
    path.write_text(text, encoding="utf-8")


def _start_view(supervisor: Supervisor, port: int | None, deadline: float) -> str:
    """Start ``wolfhunt-view`` and wait (until ``deadline``) until it serves; return its URL.

    :raises ViewFailed: it ended first (its port in use, ...), or the deadline passed.
    """
    supervisor.start(VIEW, "wolfhunt_ros.tools.view",
                     [] if port is None else ["--port", str(port)])
    log = supervisor.log_dir / f"{VIEW}.log"
    while time.monotonic() < deadline:
        lines = log.read_text(encoding="utf-8", errors="replace").splitlines()
        url = next((line.split()[-1] for line in lines if line.startswith(SERVING)), None)
        if url is not None:
            return url
        if supervisor.procs[VIEW].poll() is not None:
            errors = [line.split("error: ", 1)[1] for line in lines if "error: " in line]
            raise ViewFailed(errors[-1] if errors else f"the view ended; see {log}")
        time.sleep(0.05)
    raise ViewFailed("the view did not start serving within --timeout")


def _start_graph(supervisor: Supervisor, args: argparse.Namespace, scenario: Scenario,
                 out: Path) -> None:
    """Start the recorder, the world, the coordinator and the hunters.

    No recorder with ``--no-record``, no world with ``--no-world``. Every node reads the
    run's ``scenario.yaml``: the config with the command line's overrides, the same for all.
    """
    common = ["--ros-args", "-p", f"config:={out / 'scenario.yaml'}"]
    lockstep = not (args.realtime or args.no_world)
    brains = [*common, *(a for name, value in brain_params(lockstep).items()
                         for a in ("-p", f"{name}:={value}"))]
    teleop = args.prey == TELEOP
    record = not args.no_record
    if record and args.no_world:
        supervisor.start(RECORDER, "wolfhunt_ros.tools.record", ["-o", str(out / "bag"), "-a"])
    elif record:
        topics = graph_topics(scenario.robot_names, len(scenario.target.starts))
        extra = [TARGET_CMD_VEL.name] if teleop else []
        supervisor.start(RECORDER, "wolfhunt_ros.tools.record",
                         ["-o", str(out / "bag"), *topics, *extra, "--require", *topics])
    if not args.no_world:
        wait = ["-p", f"wait_for_recorder:={out / 'bag'}"] if record else []
        supervisor.start("world", "wolfhunt_ros.nodes.world", [
            *common, "-p", f"mode:={'lockstep' if lockstep else 'realtime'}",
            "-p", f"prey:={TELEOP if teleop else 'scenario'}",
            "-p", f"summary_path:={out / 'summary.json'}",
            "-p", f"trace_path:={out / 'trace.jsonl'}", *wait])
    supervisor.start("coordinator", "wolfhunt_ros.nodes.coordinator", brains)
    remaps = [a for r in hunter_remaps(lockstep) for a in ("-r", r)]
    for robot in scenario.robot_names:
        supervisor.start(robot, "wolfhunt_ros.nodes.hunter",
                         [*brains, "-r", f"__ns:=/{robot}", *remaps])


def _report_bag(path: Path, trace_path: Path | None) -> bool:
    """Say whether the run's bag is complete and what it holds; tell whether it is.

    With ``trace_path``, the bag must also rebuild that trace exactly.
    """
    try:
        with opened_bag(path) as reader:  # opening a bag takes long: once for both
            counts = counts_in(reader)
            if trace_path is not None and trace_in(reader) != read_jsonl(trace_path):
                raise BagError(f"{path} does not hold the whole run: the trace it rebuilds "
                               f"differs from {trace_path.name} (messages were lost)")
    except BagError as exc:
        print(f"run_demo: bag: {exc}", file=sys.stderr)
        return False
    print(f"run_demo: bag: {sum(counts.values())} messages on {len(counts)} topics in {path}"
          + (", the whole run" if trace_path is not None else ""))
    return True


class Picture:
    """``hunt.png``, drawn in a child process while the launcher goes on.

    :meth:`prepare` forks the child early, at a lower priority, so that it imports
    matplotlib while the hunt runs, mostly on the CPU time the graph leaves; :meth:`start`
    tells it to draw, once the trace is complete; :meth:`finish` waits for it (or draws
    here, if it was never told).
    """

    #: The drawing child's niceness: low enough that its import delays no step of the
    #: hunt, not so low that its drawing, after the hunt, waits for the bag check (with the
    #: idle policy it did, on 2 cores: 0.2-0.3 s longer).
    NICE = 5

    def __init__(self, trace_path: Path, scenario: Scenario, path: Path) -> None:
        self.trace_path, self.scenario, self.path = trace_path, scenario, path
        self._process: multiprocessing.process.BaseProcess | None = None
        self._go: Connection | None = None
        self._told = False

    def prepare(self) -> None:
        """Fork the drawing child; it waits to be told to draw."""
        context = multiprocessing.get_context("fork")
        theirs, self._go = context.Pipe(duplex=False)
        self._process = context.Process(
            target=_draw_when_told,
            args=(theirs, self._go, self.trace_path, self.scenario, self.path), daemon=True)
        self._process.start()
        theirs.close()

    def start(self) -> None:
        """Draw now (the trace must be complete)."""
        if self._process is not None and self._go is not None and self.trace_path.is_file():
            try:
                self._go.send(True)
            except OSError:  # the child is gone (it could not import matplotlib?)
                return  # finish() draws here
            self._told = True

    def finish(self) -> None:
        """Draw now if the child was not told to; wait for it; say where it is."""
        self.cancel()
        if not self._told:
            _draw(self.trace_path, self.scenario, self.path)
        code = 0 if not self._told or self._process is None else self._process.exitcode
        if code == 0:
            print(f"run_demo: summary picture {self.path}")
        else:
            print(f"run_demo: the summary picture could not be drawn (exit code {code})",
                  file=sys.stderr)

    def cancel(self) -> None:
        """Let the child go (drawing if it was told to, else at once) and wait for it."""
        if self._go is not None:
            self._go.close()
            self._go = None
        if self._process is not None:
            if not self._told:
                self._process.terminate()  # it may still be importing
            self._process.join()


def _draw_when_told(go: Connection, parents: Connection, trace_path: Path,
                    scenario: Scenario, path: Path) -> None:
    """The drawing child: import the plotting code, then draw if ``go`` says so.

    ``parents``, the parent's end of the pipe, is closed here, so that the parent's closing
    it without a word ends the child.
    """
    parents.close()
    # The pipe says when to draw and when to end: a Ctrl-C to the launcher's process group
    # is the launcher's to handle (which then closes the pipe).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.nice(Picture.NICE)
    from ..tools import plot  # noqa: F401, PLC0415 - matplotlib, imported while the hunt runs

    try:
        told = go.recv()
    except EOFError:
        return
    if told:
        _draw(trace_path, scenario, path)


def _draw(trace_path: Path, scenario: Scenario, path: Path) -> None:
    from ..tools.plot import Hunt, summary_figure  # noqa: PLC0415 - matplotlib only when drawing

    summary_figure(Hunt.from_trace(read_jsonl(trace_path), scenario), scenario, path,
                   scenario.seed)


#: A ROS log line's wall-clock stamp and text: ``[INFO] [1797371906.37] [world]: ...``.
LOG_LINE = re.compile(r"^\[\w+\] \[(\d+\.\d+)\] \[[^\]]*\]: (.*)$")


def _hunt_times(world_log: Path, started_epoch: float) -> tuple[float, float] | None:
    """When the world's hunt started and ended, in seconds after ``started_epoch``."""
    times: dict[str, float] = {}
    try:
        lines = world_log.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return None
    for line in lines:
        match = LOG_LINE.match(line)
        if match is not None:
            for event in ("hunt started", "hunt over"):
                if match.group(2).startswith(event):
                    times.setdefault(event, float(match.group(1)) - started_epoch)
    if len(times) < 2:
        return None
    return times["hunt started"], times["hunt over"]


if __name__ == "__main__":
    sys.exit(main())
