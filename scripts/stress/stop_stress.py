#!/usr/bin/env python3
"""Lockstep graphs stopped at once, as the tests stop theirs: tracebacks and hangs at exit.

Each graph is a lockstep hunt that cannot end (the world, the coordinator and 4 hunters,
each started with ``python -m`` as the tests' graphs are: not forked), stopped by the
launcher's supervisor (SIGINT to all at once; SIGTERM, then SIGKILL, 5 s apart) once the
world has traced ``--iterations`` iterations. Per graph it counts the processes that did
not end on the SIGINT with exit code 0 (ended by the SIGTERM or the SIGKILL: a hang at
exit, or a failure), those that needed SIGKILL, and the node logs with a traceback or a
"context is invalid" error. ``--busy N``
runs N busy loops beside (the hang at exit of issue 33 showed on a loaded machine);
``--quick``: 2 graphs and no busy loop (what the test suite runs). ``ROS_DOMAIN_ID`` picks
the domain. Not a test: the figures are measured, never asserted (docs/graph.md, "How a
node stops").
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.graph.topics import brain_args, hunter_remap_args
from wolfhunt_ros.launch.demo import DEFAULT_ENV
from wolfhunt_ros.launch.supervisor import Supervisor

ROBOTS = ("robot_1", "robot_2", "robot_3", "robot_4")
#: No capture (radius 1 cm), no iteration limit within the run.
ENDLESS = "capture: {radius: 0.01}\nmax_iterations: 100000\n"
#: How long a graph may take to reach its iterations (a loaded machine is slow).
START_SEC = 120.0
PROBLEMS = ("Traceback", "context is invalid")


def one_graph(folder: Path, iterations: int) -> dict[str, Any]:
    """Start a graph in ``folder``, stop it after ``iterations``; what its stop left."""
    config = folder / "scenario.yaml"
    text = default_scenario_path().read_text(encoding="utf-8")
    config.write_text(text.replace("max_iterations: 200\n", "") + ENDLESS, encoding="utf-8")
    logs = folder / "logs"
    logs.mkdir()
    env = {**DEFAULT_ENV, **os.environ, "ROS_LOG_DIR": str(folder / "ros")}
    supervisor = Supervisor(logs, env)
    common = ["--ros-args", "-p", f"config:={config}"]
    brains = [*common, *brain_args(True)]
    trace = folder / "trace.jsonl"
    supervisor.start("world", "wolfhunt_ros.nodes.world", [
        *common, "-p", "mode:=lockstep", "-p", f"trace_path:={trace}"])
    supervisor.start("coordinator", "wolfhunt_ros.nodes.coordinator", brains)
    for robot in ROBOTS:
        supervisor.start(robot, "wolfhunt_ros.nodes.hunter",
                         [*brains, "-r", f"__ns:=/{robot}", *hunter_remap_args(True)])
    partial = trace.with_name(trace.name + ".partial")
    deadline = time.monotonic() + START_SEC
    started = False
    try:
        while time.monotonic() < deadline and not supervisor.ended():
            if partial.is_file() and len(partial.read_text().splitlines()) >= iterations:
                started = True
                break
            time.sleep(0.05)
    finally:
        stop_at = time.monotonic()
        killed = supervisor.stop_all()
        stop_sec = time.monotonic() - stop_at
    # A node ends on the SIGINT with its own exit code (0 here); one that did not was ended
    # by the SIGTERM 5 s later (-15) or the SIGKILL after it (-9).
    unclean = {label: proc.returncode for label, proc in sorted(supervisor.procs.items())
               if proc.returncode}
    problems = sorted(log.stem for log in logs.glob("*.log")
                      if any(p in log.read_text(errors="replace") for p in PROBLEMS))
    return {"started": started, "killed": killed, "unclean": unclean, "problems": problems,
            "stop_sec": round(stop_sec, 3)}


def busy() -> None:  # pragma: no cover - a load, killed at the end
    """Burn a core until killed."""
    while True:
        pass


def main() -> int:
    """Run the graphs and print one line each, then the totals."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--graphs", type=int, default=100, help="graphs (default 100)")
    parser.add_argument("--iterations", type=int, default=3,
                        help="iterations each runs before the stop (default 3)")
    parser.add_argument("--busy", type=int, default=0, help="busy loops beside (default 0)")
    parser.add_argument("--quick", action="store_true", help="2 graphs, no busy loop (the tests)")
    parser.add_argument("--out", help="also write the figures here (JSON)")
    args = parser.parse_args()
    for name in ("graphs", "iterations"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be at least 1, got {getattr(args, name)}")
    if args.busy < 0:
        parser.error(f"--busy must be 0 or more, got {args.busy}")
    graphs = 2 if args.quick else args.graphs
    loads = [multiprocessing.Process(target=busy, daemon=True)
             for _ in range(0 if args.quick else args.busy)]
    for load in loads:
        load.start()
    rows = []
    try:
        for k in range(graphs):
            folder = Path(tempfile.mkdtemp(prefix="wolfhunt-stop-"))
            try:
                row = one_graph(folder, args.iterations)
            finally:
                shutil.rmtree(folder, ignore_errors=True)
            rows.append(row)
            print(f"graph {k}: started {row['started']}, not ended on SIGINT "
                  f"{row['unclean'] or 'none'}, killed {row['killed'] or 'none'}, "
                  f"problems in {row['problems'] or 'no log'}, stop {row['stop_sec']} s",
                  flush=True)
    finally:
        for load in loads:
            load.kill()
    killed = sum(len(r["killed"]) for r in rows)
    unclean = sum(len(r["unclean"]) for r in rows)
    problems = sum(bool(r["problems"]) for r in rows)
    unstarted = sum(not r["started"] for r in rows)
    print(f"{graphs} lockstep graphs stopped at once: {unclean} processes that did not end "
          f"on SIGINT with 0, {killed} of them killed, "
          f"{problems} graphs with a traceback or 'context is invalid' in a log, "
          f"{unstarted} that did not reach {args.iterations} iterations; the longest stop "
          f"{max((r['stop_sec'] for r in rows), default=0):.2f} s")
    if args.out:
        Path(args.out).write_text(json.dumps({"quick": args.quick, "graphs": graphs,
                                              "busy": len(loads), "unclean": unclean,
                                              "killed": killed,
                                              "problems": problems, "unstarted": unstarted,
                                              "rows": rows}, indent=2) + "\n",
                                  encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
