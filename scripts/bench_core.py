#!/usr/bin/env python3
"""Benchmark the headless core: cost of one iteration vs robots and obstacles, runs/s.

Prints a table and writes JSON (``--out``). One iteration is one decision period: role
assignment, every robot's virtual target, and ``steps_per_iteration`` (10) control steps
of the APF and the physics.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

from wolfhunt_ros.core.apf import apf_velocity
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.engine import Coordinator, run
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.hunter import HunterBrain
from wolfhunt_ros.core.world import World


def iteration_cost(n_robots: int, n_obstacles: int, iterations: int) -> float:
    """Median seconds per iteration over ``iterations`` iterations of a random scene."""
    size = 20.0 * max(1.0, (n_robots / 8) ** 0.5)
    scenario = random_scenario(1, n_robots, n_obstacles, size=size, obstacle_radius=(0.3, 0.6))
    world = World(scenario, 0)
    coordinator = Coordinator(scenario)
    hunters = [HunterBrain(scenario, name, 0) for name in world.names]
    indices = np.arange(n_robots)
    samples = []
    for _ in range(iterations):
        start = time.perf_counter()
        roles = coordinator.assign(world.names, world.positions, world.target)
        targets = np.array([h.decide(world.iteration, world.positions, world.target,
                                     roles).virtual_target for h in hunters])
        for _ in range(scenario.steps_per_iteration):
            world.apply_velocities(apf_velocity(
                world.positions, targets, indices, world.positions, world.obstacles,
                scenario.apf, scenario.robot.radius, scenario.robot.max_speed,
                scenario.control_period))
        world.end_iteration()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--iterations", type=int, default=50)
    parser.add_argument("--runs", type=int, default=100, help="paper-scenario runs timed")
    parser.add_argument("--out", default="bench_core.json")
    args = parser.parse_args()
    rows = []
    print(f"{'robots':>6} {'obstacles':>9} {'us/iteration':>13}")
    for n_obstacles in (6, 16, 64):
        for n_robots in (4, 8, 16, 32, 64):
            cost = iteration_cost(n_robots, n_obstacles, args.iterations)
            rows.append({"robots": n_robots, "obstacles": n_obstacles,
                         "seconds_per_iteration": cost})
            print(f"{n_robots:>6} {n_obstacles:>9} {cost * 1e6:>13.0f}")
    paper = load_scenario(default_scenario_path())
    start = time.perf_counter()
    iterations = sum(run(paper, seed).summary["iterations"] for seed in range(args.runs))
    elapsed = time.perf_counter() - start
    print(f"paper scenario: {args.runs / elapsed:.1f} runs/s on one core "
          f"({iterations / elapsed:.0f} iterations/s)")
    with open(args.out, "w", encoding="utf-8") as stream:
        json.dump({"machine": platform.processor() or platform.machine(),
                   "python": platform.python_version(), "numpy": np.__version__,
                   "iteration_cost": rows, "paper_runs_per_second": args.runs / elapsed},
                  stream, indent=2)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
