#!/usr/bin/env python3
"""Real-time crowd with late poses: the node graph, as separate processes, counts contacts.

Issue 28's target: in real time, with every pose 0.1 s late (``sensing.pose_delay``), a
crowd of 16 hunters has no contact. For each crowd size (``--robots``, default 16 and 32)
the core benchmark's converging scene (:func:`~wolfhunt_ros.core.generate.crowd_scene`, 16
obstacles) runs through ``run_demo.sh --realtime`` (a world, a coordinator and one hunter
process per robot) for ``--iterations`` iterations with capture switched off (as in
``crowd_stress.py``: a capture radius of half a body's radius), under ``--delay`` seconds of
pose delay. Prints per crowd the contacts (a body entering an obstacle or another body,
judged on the true poses), the smallest clearances and the share of late commands; writes
them with ``--out``. ``--quick`` (what the test suite runs): 16 hunters, 4 iterations. Exit
0 when every run completed, 1 if one did not (its contacts are reported either way).
Runs in the ROS domain ROS_DOMAIN_ID names.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from wolfhunt_ros.core.config import scenario_to_dict
from wolfhunt_ros.core.fidelity import SensingParams
from wolfhunt_ros.core.generate import crowd_scene
from wolfhunt_ros.core.io import write_text
from wolfhunt_ros.core.scenario import CaptureParams

LATE = re.compile(r"realtime: (\d+) of (\d+) commands late or missing")


def crowd(n_robots: int, iterations: int, delay: float, folder: Path) -> dict[str, object]:
    """One real-time crowd hunt through run_demo.sh; its counts."""
    scene = crowd_scene(n_robots, 16)
    scene = dataclasses.replace(scene, max_iterations=iterations,
                                capture=CaptureParams(min_hunters=3,
                                                      radius=0.5 * scene.robot.radius),
                                sensing=SensingParams(pose_delay=delay))
    config, out = folder / f"crowd-{n_robots}.yaml", folder / f"crowd-{n_robots}"
    write_text(config, yaml.safe_dump(scenario_to_dict(scene), sort_keys=False))
    command = [sys.executable, "-m", "wolfhunt_ros.launch.demo", "--config", str(config),
               "--realtime", "--out", str(out), "--no-record", "--no-plot", "--timeout",
               str(60 + 10 * iterations)]
    start = time.monotonic()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    summary_path = out / "summary.json"
    if done.returncode != 0 or not summary_path.is_file():
        print(done.stdout + done.stderr, file=sys.stderr)
        return {"robots": n_robots, "complete": False}
    summary = json.loads(summary_path.read_text())
    late = LATE.search((out / "logs" / "world.log").read_text())
    return {"robots": n_robots, "complete": bool(summary["complete"]),
            "iterations": summary["iterations"], "contacts": summary["collisions"],
            "min_robot_separation": summary["min_robot_separation"],
            "min_obstacle_clearance": summary["min_obstacle_clearance"],
            "late_share": int(late.group(1)) / int(late.group(2)) if late else None,
            "wall_sec": time.monotonic() - start}


def main() -> int:
    """Run every crowd and print its counts; 1 if a run did not complete."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[16, 32],
                        help="crowd sizes (default 16 32)")
    parser.add_argument("--iterations", type=int, default=30,
                        help="iterations per hunt (default 30)")
    parser.add_argument("--delay", type=float, default=0.1,
                        help="sensing.pose_delay in seconds (default 0.1)")
    parser.add_argument("--quick", action="store_true", help="16 hunters, 4 iterations")
    parser.add_argument("--out", help="also write the counts here (JSON)")
    args = parser.parse_args()
    robots, iterations = ([16], 4) if args.quick else (args.robots, args.iterations)
    with tempfile.TemporaryDirectory(prefix="crowd-realtime-") as tmp:
        rows = [crowd(n, iterations, args.delay, Path(tmp)) for n in robots]
    print(f"real time, pose delay {args.delay:g} s, {iterations} iterations:")
    print(f"{'hunters':>7} {'contacts':>8} {'min robot separation':>21} "
          f"{'min obstacle clearance':>23} {'late commands':>14}")
    for row in rows:
        if not row["complete"]:
            print(f"{row['robots']:>7} did not complete")
            continue
        late = "-" if row["late_share"] is None else f"{100 * row['late_share']:.1f}%"
        print(f"{row['robots']:>7} {row['contacts']:>8} {row['min_robot_separation']:>21.3f} "
              f"{row['min_obstacle_clearance']:>23.3f} {late:>14}")
    if args.out:
        Path(args.out).write_text(json.dumps({
            "quick": args.quick, "delay": args.delay, "iterations": iterations,
            "crowds": rows}, indent=2) + "\n", encoding="utf-8")
    return 0 if all(row["complete"] for row in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
