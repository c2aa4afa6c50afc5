#!/usr/bin/env python3
"""Benchmark the headless core: cost of one iteration vs robots and obstacles, runs/s.

Prints tables and writes JSON (``--out``). One iteration is one decision period: role
assignment, every robot's virtual target, and ``steps_per_iteration`` (10) control steps
of the APF and the physics. Also where the time of one iteration goes (16 robots, 16
obstacles), and the cost of one APF call with 1 robot and 1 obstacle next to the cost of
one NumPy call: the floor that per-call overhead puts under a NumPy implementation.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np

from wolfhunt_ros.core.apf import apf_velocity
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.coordinator import Coordinator
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import crowd_scene
from wolfhunt_ros.core.hunter import HunterBrain
from wolfhunt_ros.core.world import World

ROBOTS = (4, 8, 16, 32, 64)
OBSTACLES = (6, 16, 64)


def iteration_phases(n_robots: int, n_obstacles: int, iterations: int) -> dict[str, float]:
    """Median seconds per iteration, and of its phases, over ``iterations`` iterations."""
    scenario = crowd_scene(n_robots, n_obstacles)
    world = World(scenario, 0)
    coordinator = Coordinator(scenario)
    hunters = [HunterBrain(scenario, name, 0) for name in world.names]
    indices = np.arange(n_robots)
    samples: dict[str, list[float]] = {"iteration": [], "decision": [], "apf": [],
                                       "physics": []}
    for _ in range(iterations):
        start = time.perf_counter()
        roles = coordinator.assign(world.names, world.positions, world.target)
        targets = np.array([h.decide(world.iteration, world.positions, world.target,
                                     roles).virtual_target for h in hunters])
        decided = time.perf_counter()
        apf = physics = 0.0
        for _ in range(scenario.steps_per_iteration):
            t0 = time.perf_counter()
            velocities = apf_velocity(
                world.positions, targets, indices, world.positions, world.obstacles,
                scenario.apf, scenario.robot.radius, scenario.robot.max_speed,
                scenario.control_period)
            t1 = time.perf_counter()
            world.apply_velocities(velocities)
            physics += time.perf_counter() - t1
            apf += t1 - t0
        world.end_iteration()
        samples["iteration"].append(time.perf_counter() - start)
        samples["decision"].append(decided - start)
        samples["apf"].append(apf)
        samples["physics"].append(physics)
    return {k: statistics.median(v) for k, v in samples.items()}


def median_call(call: Callable[[], object], repeat: int = 2000) -> float:
    """Median seconds of ``call()``, timed in batches of 10 calls."""
    samples = []
    for _ in range(repeat // 10):
        start = time.perf_counter()
        for _ in range(10):
            call()
        samples.append((time.perf_counter() - start) / 10)
    return statistics.median(samples)


def overhead_floor() -> dict[str, float]:
    """One APF call for 1 robot among 1 obstacle, and for 16 among 16; one NumPy call."""
    costs = {}
    for n_robots, n_obstacles in ((1, 1), (16, 16)):
        scenario = crowd_scene(max(n_robots, 3), n_obstacles)
        world = World(scenario, 0)
        positions = world.positions[:n_robots]
        targets = positions + 1.0
        indices = np.arange(n_robots)
        arguments = (positions, targets, indices, positions, world.obstacles, scenario.apf,
                     scenario.robot.radius, scenario.robot.max_speed, scenario.control_period)
        costs[f"apf_{n_robots}x{n_obstacles}_seconds"] = median_call(
            lambda arguments=arguments: apf_velocity(*arguments))
    a, b = np.ones((16, 33)), np.ones((16, 33))
    costs["numpy_call_seconds"] = median_call(lambda: np.subtract(a, b))
    return costs


def main() -> None:
    """Run the benchmark and print its tables."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--iterations", type=int, default=50,
                        help="iterations timed per cell (default 50)")
    parser.add_argument("--runs", type=int, default=100,
                        help="paper-scenario runs timed (default 100)")
    parser.add_argument("--out", default="bench_core.json", help="JSON results file")
    args = parser.parse_args()
    rows = []
    print("median time of one iteration (10 control steps), microseconds")
    print(f"{'robots':>6} " + " ".join(f"{f'{m} obstacles':>13}" for m in OBSTACLES))
    for n_robots in ROBOTS:
        cells = []
        for n_obstacles in OBSTACLES:
            phases = iteration_phases(n_robots, n_obstacles, args.iterations)
            rows.append({"robots": n_robots, "obstacles": n_obstacles,
                         "seconds_per_iteration": phases["iteration"],
                         "phases_seconds": phases})
            cells.append(f"{phases['iteration'] * 1e6:>13.0f}")
        print(f"{n_robots:>6} " + " ".join(cells))
    target = next(r for r in rows if r["robots"] == 16 and r["obstacles"] == 16)
    phases = target["phases_seconds"]
    print("16 robots, 16 obstacles, per iteration: "
          + ", ".join(f"{k} {v * 1e6:.0f} us" for k, v in phases.items()))
    floor = overhead_floor()
    print(f"one APF call: {floor['apf_1x1_seconds'] * 1e6:.1f} us for 1 robot and 1 "
          f"obstacle, {floor['apf_16x16_seconds'] * 1e6:.1f} us for 16 and 16; one NumPy "
          f"call {floor['numpy_call_seconds'] * 1e6:.2f} us")
    paper = load_scenario(default_scenario_path())
    start = time.perf_counter()
    iterations = sum(run(paper, seed).summary["iterations"] for seed in range(args.runs))
    elapsed = time.perf_counter() - start
    print(f"paper scenario: {args.runs / elapsed:.1f} runs/s on one core "
          f"({iterations / elapsed:.0f} iterations/s)")
    with open(args.out, "w", encoding="utf-8") as stream:
        json.dump({"machine": platform.processor() or platform.machine(),
                   "python": platform.python_version(), "numpy": np.__version__,
                   "iteration_cost": rows, "overhead": floor,
                   "paper_runs_per_second": args.runs / elapsed,
                   "paper_iterations_per_second": iterations / elapsed}, stream, indent=2)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
