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
they run until the hunt's end as the coordinator confirms it (``end.json``), SIGINT,
SIGTERM or ``--timeout``.

Exit codes: 0 the run completed (captured or not; with ``--no-world``, a clean stop), 1 it
did not (timeout, a node failed, interrupted) or its bag is incomplete, 2 bad input (a view
that cannot serve on its port included).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import signal
import socket
import sys
import textwrap
import time
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from types import FrameType

import yaml

from ..cli import (
    EXIT_BAD_INPUT,
    EXIT_INCOMPLETE,
    HELP_WIDTH,
    PREY_MOTIONS,
    add_engine_option,
    add_hunt_options,
    add_sensing_options,
    sensing_overrides,
    strategies_help,
)
from ..core.config import (
    ConfigError,
    config_file,
    default_scenario_path,
    load_with_overrides,
    scenario_to_dict,
)
from ..core.io import unwritable_reason, write_json
from ..core.scenario import FOREIGN_POLICIES, GraphParams, Scenario
from ..graph.topics import TARGET_CMD_VEL, brain_args, graph_topics, hunter_remap_args
from ..graph.watch import FOREIGN_ABORT
from ..tools.view import DEFAULT_HOST, SERVING
from ..tools.view_layout import layout
from .picture import Picture
from .processes import POLL_SEC, may_fork
from .report import RunTimes, report_bag, report_hunt, report_outages
from .supervisor import (
    DEFAULT_ON_NODE_EXIT,
    ON_NODE_EXIT,
    RECORDER,
    RESPAWN_DELAY_SEC,
    RESPAWN_LIMIT,
    ExitPolicy,
    Exits,
    LogTail,
    Supervisor,
)

VIEW = "view"
#: The live view's layout of the run's team and prey, in the run folder (``--view``).
VIEW_LAYOUT = "layout.json"
#: The world's log lines the launcher relays as they come (``graph.watch``'s), and the one
#: that means another graph shares the domain.
FOREIGN = "foreign publisher: "
SECOND_WORLD = "a second node named /world publishes"
#: ``--no-world``: how long a brain's clean end waits for the coordinator's end.json before
#: it counts as an end before the hunt's (a hunter may end on the other world's end first).
NO_WORLD_GRACE_SEC = 3.0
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
        allow_abbrev=False, prog="run_demo.sh", description=textwrap.fill(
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
    add_engine_option(parser)
    add_sensing_options(parser)
    parser.add_argument("--timeout", type=float, default=600.0,
                        help="wall-clock limit of the whole run in seconds (default 600; "
                        "inf: none)")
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
                        "(geometry_msgs/Twist); they run until the hunt's end as the "
                        "coordinator confirms it (end.json), SIGINT, SIGTERM or --timeout")
    parser.add_argument("--foreign-publishers", choices=FOREIGN_POLICIES,
                        help="when a node the design does not have there publishes on a "
                        "graph topic (a robot's cmd_vel or pose, the roles, the status, the "
                        "step): warn, or abort the run with exit code 1 (overrides the "
                        "config's graph.foreign_publishers, default warn)")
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


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        scenario, out = _settings(args)
    except ConfigError as exc:
        print(f"run_demo: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ViewFailed as exc:
        print(f"run_demo: error: --view-port: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    write_scenario(out / "scenario.yaml", scenario)
    env = {**DEFAULT_ENV, **os.environ, "ROS_LOG_DIR": str(out / "logs" / "ros")}
    supervisor = Supervisor(out / "logs", env, fork=may_fork())
    print(_banner(args, scenario, out, env.get("ROS_DOMAIN_ID", "0")), flush=True)
    warning = caveat(args)
    if warning:
        print(warning, file=sys.stderr, flush=True)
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
    # The children this process had before (run_demo.sh's set-up: pip, cmake) are not the run's.
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    policy = ExitPolicy(args.on_node_exit)
    draw = picture.start if picture is not None else (lambda: None)
    outcome, killed = _supervise(supervisor, args, scenario, out, policy, draw)
    clock.stopped = time.monotonic()
    if killed:
        print(f"run_demo: {', '.join(killed)} did not stop and "
              f"{'was' if len(killed) == 1 else 'were'} killed", file=sys.stderr)
    if outcome == EXIT_BAD_INPUT:
        return outcome
    elapsed = clock.stopped - clock.started
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = usage.ru_utime + usage.ru_stime - before.ru_utime - before.ru_stime
    print(f"run_demo: {len(supervisor.procs)} processes, {elapsed:.1f} s wall, {cpu:.1f} s CPU "
          f"({100 * cpu / max(elapsed, 1e-9):.0f}% of one core)")
    if args.no_world:
        report_outages([], policy)
        if not args.no_record and not report_bag(out / "bag", None):
            outcome = EXIT_INCOMPLETE
    else:
        outcome = report_hunt(args, out, policy, picture, clock, outcome)
    print(f"run_demo: results in {out}")
    return outcome


def _report_end(path: Path) -> int:
    """Say what the coordinator's end file (``--no-world``) says; the run's outcome.

    0 for a capture or the iteration limit, 1 for a hunt the other world (its status) or
    the coordinator (``graph.foreign_publishers: abort``) aborted.
    """
    end = json.loads(path.read_text(encoding="utf-8"))
    when = f"at iteration {end['iteration']}, {end['seconds']:g} s"
    if end["state"] == "aborted":
        if end["how"].startswith(FOREIGN_ABORT):
            print(f"run_demo: the coordinator aborted the hunt {when} ({end['how']})",
                  file=sys.stderr)
        else:
            print(f"run_demo: the other world aborted the hunt {when}, as its status says",
                  file=sys.stderr)
        return EXIT_INCOMPLETE
    what = "captured" if end["state"] == "captured" else "the iteration limit"
    print(f"run_demo: the hunt is over: {what} {when}, as the coordinator confirmed it")
    return 0


def _relay(tail: LogTail, told_of_another: bool) -> bool:
    """Relay the node's new log lines; say once that another graph shares the domain.

    Return whether that was said (now or before).
    """
    relayed = tail.relay()
    if not told_of_another and any(SECOND_WORLD in m for m in relayed):
        print(f"run_demo: another graph runs on ROS_DOMAIN_ID="
              f"{os.environ.get('ROS_DOMAIN_ID', '0')} (a second /world): give each run a "
              "ROS_DOMAIN_ID of its own", file=sys.stderr, flush=True)
        return True
    return told_of_another


def caveat(args: argparse.Namespace) -> str | None:
    """A warning for options that run but not as their user likely means, else ``None``."""
    if args.prey == TELEOP and not (args.realtime or args.no_world):
        return ("run_demo: warning: --prey teleop in lockstep: the world steps as soon as "
                "the hunters answer, faster than a hand on a keyboard; add --realtime to "
                "drive the prey at the control rate")
    return None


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
    sensing = ", ".join(f"{name} {value:g}"
                        for name, value in dataclasses.asdict(scenario.sensing).items() if value)
    return (f"run_demo: {len(scenario.robots)} robots, "
            + (f"{count} prey, " if count > 1 else "") + f"seed {scenario.seed}, strategy "
            f"{scenario.strategy}, prey {prey}, {'realtime' if args.realtime else 'lockstep'}, "
            f"engine {scenario.world.engine}" + (f", sensing {sensing}" if sensing else "")
            + f", ROS_DOMAIN_ID={domain}, run folder {out}")


def _settings(args: argparse.Namespace) -> tuple[Scenario, Path]:
    """The run's scenario (the config with the command line's overrides) and its folder.

    :raises ConfigError: a bad option or configuration; the folder is made here.
    :raises ViewFailed: ``--view-port`` is taken (said before the folder is made).
    """
    config = Path(args.config).resolve() if args.config else default_scenario_path()
    if args.prey not in (None, *PREY_MOTIONS, TELEOP):
        raise ConfigError("--prey", f"{args.prey!r} is not a known choice",
                          ", ".join((*PREY_MOTIONS, TELEOP)))
    if args.no_world:
        theirs = {"prey": "the prey is", "prey_speed_ratio": "the prey is",
                  "engine": "the physics is",
                  **{name: "the poses are" for name in sensing_overrides(args)}}
        for option, what in theirs.items():
            if getattr(args, option) is not None:
                flag = "--" + option.replace("_", "-")
                raise ConfigError(flag, f"with --no-world {what} the other world's",
                                  f"--no-world without {flag}")
    scenario = load_with_overrides(
        config, seed=args.seed, max_iterations=args.max_iterations, strategy=args.strategy,
        motion=None if args.prey == TELEOP else args.prey, speed_ratio=args.prey_speed_ratio,
        sensing=sensing_overrides(args), engine=args.engine)
    if args.foreign_publishers is not None:
        scenario = dataclasses.replace(scenario, graph=GraphParams(args.foreign_publishers))
    if args.prey == TELEOP and len(scenario.target.starts) > 1:
        raise ConfigError("--prey", f"{TELEOP} drives one prey, and the config has "
                          f"{len(scenario.target.starts)}", ", ".join(PREY_MOTIONS))
    if not args.timeout > 0:
        raise ConfigError("--timeout", f"{args.timeout} is not positive",
                          "seconds > 0, or inf for no limit")
    if args.view_port is not None and not args.view:
        raise ConfigError("--view-port", "given without --view", "--view --view-port P")
    if args.view_port is not None and not 0 <= args.view_port <= 65535:
        raise ConfigError("--view-port", f"{args.view_port} is not a TCP port", "0-65535")
    out = Path(args.out).resolve() if args.out else _default_out(scenario.seed)
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", f"{out} is a file, not a folder", "a new or empty folder")
    if out.exists() and any(out.iterdir()):
        raise ConfigError("--out", f"{out} is not empty (it holds an earlier run?)",
                          "a new or empty folder")
    problem = _view_port_problem(args.view_port) if args.view else None
    if problem:  # before the run folder is made, so that a rerun may use it
        raise ViewFailed(problem)
    try:
        (out / "logs").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError("--out", f"{out} cannot be created "
                          f"({unwritable_reason(out, exc, folder=True)})",
                          "a writable folder") from None
    return scenario, out


def _supervise(supervisor: Supervisor, args: argparse.Namespace, scenario: Scenario,
               out: Path, policy: ExitPolicy,
               world_done: Callable[[], None] = lambda: None) -> tuple[int, list[str]]:
    """Start the graph, watch it until it ends, and stop it; return the outcome.

    The outcome is 0 when the world ended the hunt and wrote its summary (with
    ``--no-world``: when the coordinator wrote the end it confirmed, ``end.json``, or the
    run was stopped cleanly, by a signal or ``--timeout``), else 1. A node that ends
    before the hunt is handled by ``policy`` (``--on-node-exit``). ``world_done`` is
    called as soon as the world has ended the hunt, before the other processes are
    stopped. Also return the processes that had to be killed.
    """
    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise Interrupted(signal.Signals(signum).name)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    outcome = EXIT_INCOMPLETE
    started = time.monotonic()
    # The world writes its summary before the final status that ends the others' runs;
    # with another world, the coordinator writes end.json before it ends its own.
    summary = out / ("end.json" if args.no_world else "summary.json")
    exits = Exits(supervisor, policy, summary.is_file,
                  clean_grace=NO_WORLD_GRACE_SEC if args.no_world else 0.0)
    tail = (LogTail(supervisor.log_dir / "coordinator.log", "coordinator") if args.no_world
            else LogTail(supervisor.log_dir / "world.log", "world",
                         only=(FOREIGN, FOREIGN_ABORT)))
    told_of_another = False
    try:
        if args.view:
            url = _start_view(supervisor, args.view_port, started + args.timeout)
            write_json(out / VIEW_LAYOUT, layout(scenario))
            print(f"run_demo: live view on {url} (Foxglove or Lichtblick; layout "
                  f"{out / VIEW_LAYOUT})", flush=True)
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
            told_of_another = _relay(tail, told_of_another)
            if args.no_world and summary.is_file():
                outcome = _report_end(summary)
                break
            if exits.handle(now):
                break
            exits.respawn_due(now)
            time.sleep(POLL_SEC)
        _relay(tail, told_of_another)  # what the world wrote since the last look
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


def write_scenario(path: Path, scenario: Scenario) -> None:
    """Write the run's effective scenario (overrides applied), for its nodes, replots, reruns."""
    text = yaml.safe_dump(scenario_to_dict(scenario), sort_keys=False)
    path.write_text(text, encoding="utf-8")


def _view_port_problem(port: int | None) -> str | None:
    """Why the view could not serve on ``port``, else ``None`` (a port taken now)."""
    if not port:  # any free port
        return None
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the view's server
        try:
            probe.bind((DEFAULT_HOST, port))
        except OSError as exc:
            return f"cannot serve on {DEFAULT_HOST}:{port}: {exc.strerror or exc}"
    return None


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
    brains = [*common, *brain_args(lockstep)]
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
    end = ["-p", f"end_path:={out / 'end.json'}"] if args.no_world else []
    supervisor.start("coordinator", "wolfhunt_ros.nodes.coordinator", [*brains, *end])
    for robot in scenario.robot_names:
        supervisor.start(robot, "wolfhunt_ros.nodes.hunter",
                         [*brains, "-r", f"__ns:=/{robot}", *hunter_remap_args(lockstep)])


if __name__ == "__main__":
    sys.exit(main())
