#!/usr/bin/env python3
"""The core's quality bar: many seeds of one scenario, capture rate and safety.

Prints a table beside the paper's single run (capture at iteration 16) and writes JSON.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import multiprocessing
import os
import time

import numpy as np

from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.engine import run

PAPER_CAPTURE_ITERATION = 16


def _summary(job: tuple[str, int, int]) -> dict:
    config, seed, max_iterations = job
    scenario = dataclasses.replace(load_scenario(config), max_iterations=max_iterations)
    return run(scenario, seed).summary


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a proportion."""
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (centre - half, centre + half)


def main() -> None:
    """Run the evaluation and print its table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config", default=str(default_scenario_path()))
    parser.add_argument("--seeds", type=int, default=1000)
    parser.add_argument("--max-iterations", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", default="quality.json")
    args = parser.parse_args()
    jobs = [(args.config, seed, args.max_iterations) for seed in range(args.seeds)]
    start = time.perf_counter()
    with multiprocessing.Pool(args.jobs) as pool:
        summaries = pool.map(_summary, jobs, chunksize=16)
    elapsed = time.perf_counter() - start
    captured = [s for s in summaries if s["captured"]]
    iterations = np.array([s["capture_iteration"] for s in captured])
    low, high = wilson(len(captured), len(summaries))
    result = {
        "config": args.config, "seeds": args.seeds, "max_iterations": args.max_iterations,
        "capture_rate": len(captured) / len(summaries), "capture_rate_ci95": [low, high],
        "median_capture_iteration": float(np.median(iterations)) if captured else None,
        "p90_capture_iteration": float(np.percentile(iterations, 90)) if captured else None,
        "max_capture_iteration": int(iterations.max()) if captured else None,
        "paper_capture_iteration": PAPER_CAPTURE_ITERATION,
        "collisions": sum(s["collisions"] for s in summaries),
        "runs_with_collisions": sum(s["collisions"] > 0 for s in summaries),
        "min_obstacle_clearance": min(s["min_obstacle_clearance"] for s in summaries),
        "min_robot_separation": min(s["min_robot_separation"] for s in summaries),
        "uncaptured_seeds": [s["seed"] for s in summaries if not s["captured"]],
        "wall_time_s": elapsed, "jobs": args.jobs,
    }
    print(f"{args.seeds} seeds of {os.path.basename(args.config)}, at most "
          f"{args.max_iterations} iterations, {elapsed:.1f} s on {args.jobs} processes")
    print(f"  capture rate          {100 * result['capture_rate']:.1f}% "
          f"(95% CI {100 * low:.1f}-{100 * high:.1f}%)")
    print(f"  capture iteration     median {result['median_capture_iteration']}, "
          f"p90 {result['p90_capture_iteration']}, max {result['max_capture_iteration']} "
          f"(paper's single run: {PAPER_CAPTURE_ITERATION})")
    print(f"  collisions            {result['collisions']} "
          f"(in {result['runs_with_collisions']} runs)")
    print(f"  min obstacle clearance {result['min_obstacle_clearance']:.3f}, "
          f"min robot separation {result['min_robot_separation']:.3f} (body to body)")
    with open(args.out, "w", encoding="utf-8") as stream:
        json.dump(result, stream, indent=2)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
