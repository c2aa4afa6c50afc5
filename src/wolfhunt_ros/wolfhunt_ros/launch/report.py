"""What ``run_demo`` says of a finished run: its result, outages, traffic, bag and timing.

Each line starts with ``run_demo:``; the summary's fields are those of
:mod:`~wolfhunt_ros.core.summary`.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..cli import EXIT_INCOMPLETE, counted, result_line
from ..core.io import read_jsonl
from ..core.sensing import exact_poses
from ..core.summary import Summary
from ..core.trace import TraceLine
from ..graph.watch import full_name
from ..tools.bagfile import BagError, counts_in, opened_bag
from ..tools.bagtrace import bag_scenario, trace_in
from .picture import Picture
from .supervisor import ExitPolicy


@dataclass
class RunTimes:
    """When a run started (monotonic and epoch seconds) and when its processes stopped."""

    started: float = field(default_factory=time.monotonic)
    epoch: float = field(default_factory=time.time)
    stopped: float = 0.0


def report_hunt(args: argparse.Namespace, out: Path, policy: ExitPolicy,
                 picture: Picture | None, clock: RunTimes, outcome: int) -> int:
    """Report a hunt of our world: its result, outages, bag, picture and timing.

    Return the outcome, made :data:`EXIT_INCOMPLETE` when the summary is missing or
    incomplete or the bag does not hold the run.
    """
    summary_path = out / "summary.json"
    if summary_path.is_file():
        summary: Summary = json.loads(summary_path.read_text(encoding="utf-8"))
        if not summary.get("complete", False):
            outcome = EXIT_INCOMPLETE
            print("run_demo: the run was stopped early: summary.json is marked incomplete")
        print(f"run_demo: {result_line(summary)}")
        report_outages(summary["outages"], policy)
        report_traffic(summary)
    else:
        outcome = EXIT_INCOMPLETE
        print(f"run_demo: no summary was written; see {out / 'logs'}", file=sys.stderr)
    trace_path = out / "trace.jsonl"
    # A completed lockstep run's bag must rebuild its trace: else messages were lost.
    whole = trace_path if outcome == 0 and not args.realtime else None
    if not args.no_record and not report_bag(out / "bag", whole):
        outcome = EXIT_INCOMPLETE
    checked = time.monotonic()
    if picture is not None and trace_path.is_file():
        picture.finish()
    done = time.monotonic()
    hunt = hunt_times(out / "logs" / "world.log", clock.epoch)
    if hunt is not None:
        stop = clock.stopped - clock.started - hunt[1]
        print(f"run_demo: timing: start {hunt[0]:.2f} s, hunt {hunt[1] - hunt[0]:.2f} s, "
              f"stop {stop:.2f} s, bag check {checked - clock.stopped:.2f} s, "
              f"picture {done - checked:.2f} s; total {done - clock.started:.2f} s")
    return outcome


def report_traffic(summary: Summary) -> None:
    """The publishers the design does not expect, and what each node rejected."""
    for found in summary["foreign_publishers"]:
        name = full_name(found["node"], found["namespace"])
        print(f"run_demo: foreign publisher on {found['topic']}: {name} (docs/security.md)")
    for entry in summary["rejected"]:
        print(f"run_demo: {entry['node']} rejected {counted(entry['count'], 'message')} on "
              f"{entry['topic']} (the last: {entry['last']})")


def report_outages(outages: list[dict[str, Any]], policy: ExitPolicy) -> None:
    """The nodes that ended before the hunt, and the iterations the hunt went without them."""
    for event in policy.exits:
        back = (f"respawned after {event.respawned_after_sec:.1f} s"
                if event.respawned_after_sec is not None else "not restarted")
        print(f"run_demo: {event.label}: ended after {event.after_sec:.1f} s "
              f"({event.describe()}), {back}")
    for outage in outages:
        if outage["to_iteration"] is None:
            print(f"run_demo: {outage['node']} missed the hunt from iteration "
                  f"{outage['from_iteration']} to its end ({outage['iterations']} iterations)")
        else:
            print(f"run_demo: {outage['node']} missed iterations {outage['from_iteration']}-"
                  f"{outage['to_iteration'] - 1} ({outage['iterations']}), then took part "
                  "again")


def report_bag(path: Path, trace_path: Path | None) -> bool:
    """Say whether the run's bag is complete and what it holds; tell whether it is.

    With ``trace_path``, the bag must also rebuild that trace: exactly, or, when the
    scenario's sensing is on, but for the poses (the bag holds those the team was sent, the
    trace the truth), every step and decision.
    """
    whole = ""
    try:
        with opened_bag(path) as reader:  # opening a bag takes long: once for both
            counts = counts_in(reader)
            if trace_path is not None:
                scenario = bag_scenario(reader)
                exact = exact_poses(scenario)
                rebuilt, written = trace_in(reader, scenario), read_jsonl(trace_path)
                if not exact:
                    rebuilt, written = _without_poses(rebuilt), _without_poses(written)
                if rebuilt != written:
                    raise BagError(f"{path} does not hold the whole run: the trace it "
                                   f"rebuilds differs from {trace_path.name} (messages were "
                                   "lost)")
                whole = ", the whole run" + ("" if exact else " (with the poses the team was "
                                             "sent: sensing is on)")
    except BagError as exc:
        print(f"run_demo: bag: {exc}", file=sys.stderr)
        return False
    print(f"run_demo: bag: {counted(sum(counts.values()), 'message')} on "
          f"{counted(len(counts), 'topic')} in {path}{whole}")
    return True


def _without_poses(trace: list[TraceLine]) -> list[TraceLine]:
    """A trace's lines without the poses: every robot's position and heading, every prey's."""
    lines = []
    for line in trace:
        bare = {key: value for key, value in line.items() if key not in ("target", "targets")}
        bare["robots"] = {name: {key: value for key, value in robot.items()
                                 if key not in ("position", "heading")}
                          for name, robot in line["robots"].items()}
        lines.append(bare)
    return lines


#: A ROS log line's wall-clock stamp and text: ``[INFO] [1797371906.37] [world]: ...``.
LOG_LINE = re.compile(r"^\[\w+\] \[(\d+\.\d+)\] \[[^\]]*\]: (.*)$")


def hunt_times(world_log: Path, started_epoch: float) -> tuple[float, float] | None:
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
