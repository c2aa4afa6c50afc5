#!/usr/bin/env python3
"""Crowd stress: many hunters converge on one prey, and dense random scenes; count contacts.

Two kinds of scenes, each run with every strategy that has the APF's repulsion (``paper``,
``no-antagonists``, ``pursuit``, ``encircle``) on both drives (``holonomic``,
``diff_drive``), for a fixed number of iterations with capture switched off:

* **converge**: the core benchmark's scenes (:func:`~wolfhunt_ros.core.generate.crowd_scene`)
  with 16, 32 and 64 hunters among 6, 16 and 64 obstacles, 100 iterations;
* **dense**: random 10 x 10 scenes with 16-32 hunters among 6-10 obstacles of radius
  0.5-1 (:func:`~wolfhunt_ros.core.generate.random_scenario`, seeds 0-19), 100 iterations.

Capture is switched off by a capture radius of half the robot's radius: three robot
centres that near the prey would be closer than a body's diameter to each other, i.e. a
contact, so no run can end early without a contact counted.

Prints, per kind of scene and drive, the runs, their contact events (a body entering an
obstacle or another body) and the smallest clearances, then the total. Exit 0 when no
run had a contact, 1 otherwise. ``--quick`` (what the test suite runs) takes 16 hunters
among 16 obstacles and two dense scenes, for 30 iterations.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from wolfhunt_ros.core.config import with_drive
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import crowd_scene, random_scenario
from wolfhunt_ros.core.scenario import DRIVES, CaptureParams, Scenario
from wolfhunt_ros.core.strategy import STRATEGIES

STRATEGY_NAMES = tuple(name for name, s in STRATEGIES.items() if s.repulsion)


def scenes(quick: bool) -> Iterator[tuple[str, Scenario]]:
    """Every scene of the stress, with the name of its group."""
    crowds, obstacles = ((16,), (16,)) if quick else ((16, 32, 64), (6, 16, 64))
    for n_robots in crowds:
        for n_obstacles in obstacles:
            yield f"converge {n_robots}", crowd_scene(n_robots, n_obstacles)
    for seed in range(2 if quick else 20):
        yield "dense 16-32", random_scenario(seed, (16, 32), (6, 10), size=10.0)


def stress(quick: bool) -> dict[tuple[str, str], dict[str, float]]:
    """Run every scene, strategy and drive; per (group, drive) the runs and their safety."""
    iterations = 30 if quick else 100
    totals: dict[tuple[str, str], dict[str, float]] = {}
    for group, scene in scenes(quick):
        capture = CaptureParams(min_hunters=3, radius=0.5 * scene.robot.radius)
        for drive in DRIVES:
            for strategy in STRATEGY_NAMES:
                scenario = dataclasses.replace(with_drive(scene, drive), strategy=strategy,
                                               max_iterations=iterations, capture=capture)
                summary = run(scenario, 0).summary
                total = totals.setdefault((group, drive), {
                    "runs": 0, "contacts": 0, "captured": 0,
                    "min_robot_separation": math.inf, "min_obstacle_clearance": math.inf})
                total["runs"] += 1
                total["contacts"] += summary["collisions"]
                total["captured"] += summary["captured"]
                for key in ("min_robot_separation", "min_obstacle_clearance"):
                    if summary[key] is not None:
                        total[key] = min(total[key], summary[key])
    return totals


def main() -> int:
    """Run the stress and print its counts; 1 if any run had a contact."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="16 hunters and two dense scenes, 30 iterations (the tests)")
    parser.add_argument("--out", help="also write the counts here (JSON)")
    args = parser.parse_args()
    start = time.perf_counter()
    totals = stress(args.quick)
    print(f"{'scenes, hunters':<16} {'drive':<11} {'runs':>5} {'contacts':>8} "
          f"{'min robot separation':>21} {'min obstacle clearance':>23}")
    for (group, drive), t in totals.items():
        print(f"{group:<16} {drive:<11} {t['runs']:>5} {t['contacts']:>8} "
              f"{t['min_robot_separation']:>21.3f} {t['min_obstacle_clearance']:>23.3f}")
    contacts = sum(t["contacts"] for t in totals.values())
    runs = sum(t["runs"] for t in totals.values())
    captured = sum(t["captured"] for t in totals.values())
    print(f"{contacts} contacts in {runs} runs ({captured} ended by a capture), "
          f"{time.perf_counter() - start:.1f} s")
    if args.out:
        Path(args.out).write_text(json.dumps({
            "quick": args.quick, "runs": runs, "contacts": contacts, "captured": captured,
            "groups": [{"scenes": group, "drive": drive, **t}
                       for (group, drive), t in totals.items()]}, indent=2) + "\n",
            encoding="utf-8")
    return 1 if contacts or captured else 0


if __name__ == "__main__":
    sys.exit(main())
