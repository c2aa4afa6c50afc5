"""``wolfhunt-demo``: run the node graph as separate processes and stop them all.

Starts a world, a coordinator and one hunter per robot of the config, each in its own
process (hunters in their robot's namespace), in the domain ``ROS_DOMAIN_ID`` names. It
waits for the world to end the hunt, prints the outcome, and stops every process it
started: SIGINT, then SIGTERM, then SIGKILL, each after a grace period, also when it is
interrupted itself (Ctrl-C, SIGTERM) or when the run exceeds ``--timeout``.

Exit codes: 0 the run completed (captured or not), 1 it did not (timeout, a node failed,
interrupted), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from types import FrameType

from .core.config import ConfigError, default_scenario_path, load_scenario, with_overrides
from .sim_cli import result_line

EXIT_INCOMPLETE = 1
EXIT_BAD_INPUT = 2
GRACE_SEC = 5.0
DEFAULT_ENV = {
    # Only this machine's participants; a user's own setting wins.
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    # Fast DDS's shared-memory transport can freeze processes at exit; UDP cannot.
    "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4",
}


class Interrupted(Exception):
    """The launcher received SIGINT or SIGTERM."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="run_demo.sh", description="Run a hunt as a ROS 2 node graph of separate "
        "processes (world, coordinator, one hunter per robot).")
    parser.add_argument("--config", help="scenario YAML (default: the paper's scenario)")
    parser.add_argument("--seed", type=int, help="random seed (overrides the file's)")
    parser.add_argument("--max-iterations", type=int, help="iteration limit")
    parser.add_argument("--out", help="run folder (default: a new folder under runs/)")
    parser.add_argument("--realtime", action="store_true",
                        help="fixed control rate instead of lockstep")
    parser.add_argument("--prey", choices=("random", "teleop"), default="random",
                        help="teleop: the prey obeys a Twist on /target/cmd_vel")
    parser.add_argument("--timeout", type=float, default=600.0,
                        help="wall-clock limit of the whole run in seconds (default 600)")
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


class Supervisor:
    """The processes of one run, each in its own process group."""

    def __init__(self, log_dir: Path, env: dict[str, str]) -> None:
        self.log_dir = log_dir
        self.env = env
        self.procs: dict[str, subprocess.Popen[bytes]] = {}

    def start(self, label: str, module: str, ros_args: Sequence[str]) -> None:
        """Start ``python -m module --ros-args ...``, logging to ``logs/<label>.log``."""
        log = (self.log_dir / f"{label}.log").open("wb")
        self.procs[label] = subprocess.Popen(
            [sys.executable, "-m", module, "--ros-args", *ros_args],
            stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=self.env,
            start_new_session=True)
        log.close()

    def failed(self) -> list[str]:
        """Labels of processes that ended with an error."""
        return [label for label, p in self.procs.items() if p.poll() not in (None, 0)]

    def stop_all(self) -> list[str]:
        """Stop every process still running; return the ones that needed SIGKILL."""
        killed = []
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            running = [(label, p) for label, p in self.procs.items() if p.poll() is None]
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
                time.sleep(0.05)
        for p in self.procs.values():
            p.wait()
        return killed


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        config = Path(args.config).resolve() if args.config else default_scenario_path()
        scenario = with_overrides(load_scenario(config), args.seed, args.max_iterations)
        if not args.timeout > 0:
            raise ConfigError("--timeout", f"{args.timeout} is not positive", "seconds > 0")
        out = Path(args.out).resolve() if args.out else _default_out(scenario.seed)
        if out.exists() and any(out.iterdir()):
            raise ConfigError("--out", f"{out} is not empty (it holds an earlier run?)",
                              "a new or empty folder")
        logs = out / "logs"
        try:
            logs.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError("--out", f"{out} cannot be created ({exc.strerror})",
                              "a writable folder") from None
    except ConfigError as exc:
        print(f"run_demo: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    summary_path, trace_path = out / "summary.json", out / "trace.jsonl"
    env = {**DEFAULT_ENV, **os.environ, "ROS_LOG_DIR": str(logs / "ros")}
    common = ["-p", f"config:={config}", "-p", f"seed:={scenario.seed}"]
    common += ["-p", f"max_iterations:={scenario.max_iterations}"]
    supervisor = Supervisor(logs, env)

    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise Interrupted(signal.Signals(signum).name)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    outcome = EXIT_INCOMPLETE
    domain = env.get("ROS_DOMAIN_ID", "0")
    print(f"run_demo: {len(scenario.robots)} robots, seed {scenario.seed}, "
          f"{'realtime' if args.realtime else 'lockstep'}, ROS_DOMAIN_ID={domain}, "
          f"run folder {out}", flush=True)
    started = time.monotonic()
    try:
        supervisor.start("world", "wolfhunt_ros.nodes.world", [
            *common, "-p", f"mode:={'realtime' if args.realtime else 'lockstep'}",
            "-p", f"prey:={args.prey}", "-p", f"summary_path:={summary_path}",
            "-p", f"trace_path:={trace_path}"])
        supervisor.start("coordinator", "wolfhunt_ros.nodes.coordinator", common)
        for robot in scenario.robot_names:
            supervisor.start(robot, "wolfhunt_ros.nodes.hunter",
                             [*common, "-r", f"__ns:=/{robot}"])
        world = supervisor.procs["world"]
        while world.poll() is None:
            if time.monotonic() - started > args.timeout:
                print(f"run_demo: timeout after {args.timeout:g} s", file=sys.stderr)
                break
            failed = supervisor.failed()
            if failed:
                print(f"run_demo: {', '.join(failed)} failed; see {logs}", file=sys.stderr)
                break
            time.sleep(0.1)
        if world.poll() == 0 and summary_path.is_file():
            outcome = 0
    except Interrupted as exc:
        print(f"run_demo: {exc}: stopping", file=sys.stderr)
    finally:
        # A second Ctrl-C must not cut the clean-up short.
        for s in previous:
            signal.signal(s, signal.SIG_IGN)
        killed = supervisor.stop_all()
        for s, handler in previous.items():
            signal.signal(s, handler)
    if killed:
        print(f"run_demo: {', '.join(killed)} did not stop and were killed", file=sys.stderr)
    elapsed = time.monotonic() - started
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = usage.ru_utime + usage.ru_stime
    print(f"run_demo: {len(supervisor.procs)} processes, {elapsed:.1f} s wall, {cpu:.1f} s CPU "
          f"({100 * cpu / max(elapsed, 1e-9):.0f}% of one core)")
    if summary_path.is_file():
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        if not summary.get("complete", False):
            outcome = EXIT_INCOMPLETE
            print("run_demo: the run was stopped early: summary.json is marked incomplete")
        print(f"run_demo: {result_line(summary)}")
    else:
        print(f"run_demo: no summary was written; see {logs}", file=sys.stderr)
    print(f"run_demo: results in {out}")
    return outcome


if __name__ == "__main__":
    sys.exit(main())
