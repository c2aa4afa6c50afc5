#!/usr/bin/env python3
"""Our brains in real time, in our world and in a stand-in world, side by side.

Each run is a paper-scenario hunt in real time with the prey seed of the run: through
``run_demo.sh --realtime`` (our world judges the capture), and through
``examples/standin_world.py`` with ``run_demo.sh --no-world`` (the stand-in, written from
the README's topic contract alone, judges it). Prints per world the capture rate (with its
95% Wilson interval), the median and p90 capture iteration (seconds, in the stand-in), and the
collisions; writes the runs to ``--out`` (JSON). ``--jobs`` runs that many hunts at once,
each on its own ROS domain (``--first-domain`` and up). ``--quick``: one run per world.

Not a test: 30 runs per world take about 10 minutes with ``--jobs 3``.
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import signal
import statistics
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.study.outcomes import wilson

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scripts" / "run_demo.sh"
STANDIN = REPO / "examples" / "standin_world.py"
MAX_SECONDS = 200  # the paper scenario's iteration limit, one iteration a second
WAIT_SEC = MAX_SECONDS + 120


def environment(domain: int) -> dict[str, str]:
    """A run's environment: its own domain, localhost only."""
    return {**os.environ, "ROS_DOMAIN_ID": str(domain),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}


def ours(seed: int, domain: int, folder: Path) -> dict[str, Any]:
    """One real-time hunt in our world."""
    out = folder / f"ours-{seed}"
    result = subprocess.run(
        [str(DEMO), "--realtime", "--seed", str(seed), "--out", str(out), "--no-record",
         "--no-plot", "--timeout", str(WAIT_SEC)],
        env=environment(domain), capture_output=True, text=True, timeout=WAIT_SEC + 60)
    if result.returncode != 0:
        raise RuntimeError(f"run_demo.sh --realtime --seed {seed} exited "
                           f"{result.returncode}:\n{result.stdout}{result.stderr}")
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return {"seed": seed, "captured": summary["captured"],
            "iteration": summary["capture_iteration"], "collisions": summary["collisions"]}


def standin(seed: int, domain: int, folder: Path) -> dict[str, Any]:
    """One real-time hunt in the stand-in world, with our brains through --no-world."""
    result_file = folder / f"standin-{seed}.json"
    env = environment(domain)
    world = subprocess.Popen(
        [sys.executable, str(STANDIN), "--config", str(default_scenario_path()), "--seed",
         str(seed), "--max-seconds", str(MAX_SECONDS), "--result", str(result_file)],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    brains = subprocess.Popen(
        [str(DEMO), "--no-world", "--seed", str(seed), "--out", str(folder / f"brains-{seed}"),
         "--no-record", "--timeout", str(WAIT_SEC)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        world.wait(timeout=WAIT_SEC)
        brains.send_signal(signal.SIGINT)
        output, _ = brains.communicate(timeout=60)
    finally:
        for proc in (world, brains):
            if proc.poll() is None:
                proc.kill()
    if world.returncode != 0 or brains.returncode != 0:
        raise RuntimeError(f"stand-in run {seed}: world exited {world.returncode}, brains "
                           f"{brains.returncode}:\n{output}")
    outcome = json.loads(result_file.read_text(encoding="utf-8"))
    return {"seed": seed, "captured": outcome["captured"],
            "iteration": outcome["iterations"] if outcome["captured"] else None,
            "collisions": outcome["collisions"]}


def figures(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Capture rate with its interval, median and p90 capture iteration, collisions."""
    caught = sorted(r["iteration"] for r in runs if r["captured"])
    low, high = wilson(len(caught), len(runs))
    return {"runs": len(runs), "captured": len(caught), "rate": len(caught) / len(runs),
            "rate_ci": [low, high],
            "median": statistics.median(caught) if caught else None,
            "p90": caught[int(0.9 * (len(caught) - 1))] if caught else None,
            "collisions": sum(r["collisions"] for r in runs),
            "runs_with_collisions": sum(r["collisions"] > 0 for r in runs)}


def main() -> None:
    """Run both worlds and print their figures side by side."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=30, help="runs per world (default 30)")
    parser.add_argument("--jobs", type=int, default=3, help="hunts at once (default 3)")
    parser.add_argument("--first-domain", type=int, default=60,
                        help="ROS domain of the first job (default 60)")
    parser.add_argument("--quick", action="store_true", help="one run per world")
    parser.add_argument("--out", default="bench_worlds.json", help="JSON results file")
    args = parser.parse_args()
    runs = 1 if args.quick else args.runs
    if runs < 1 or args.jobs < 1:
        parser.error("--runs and --jobs must be at least 1")
    tasks = [(world, seed) for seed in range(runs) for world in ("ours", "standin")]
    results: dict[str, list[dict[str, Any]]] = {"ours": [], "standin": []}
    domains: queue.Queue[int] = queue.Queue()
    for domain in range(args.first_domain, args.first_domain + args.jobs):
        domains.put(domain)  # a job holds a domain of its own while it runs

    def one(world: str, seed: int, folder: Path) -> dict[str, Any]:
        domain = domains.get()
        try:
            return (ours if world == "ours" else standin)(seed, domain, folder)
        finally:
            domains.put(domain)

    with tempfile.TemporaryDirectory(prefix="wolfhunt-worlds-") as tmp, \
            ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [(world, pool.submit(one, world, seed, Path(tmp))) for world, seed in tasks]
        for world, future in futures:
            results[world].append(future.result())
    table = {world: figures(rs) for world, rs in results.items()}
    print(f"real time, paper scenario, {runs} runs per world (prey seeds 0-{runs - 1})")
    print(f"{'world':>8} {'captured':>9} {'95% CI':>13} {'median':>7} {'p90':>5} "
          f"{'collisions':>10}")
    for world, f in table.items():
        ci = f"{100 * f['rate_ci'][0]:.0f}-{100 * f['rate_ci'][1]:.0f}%"
        print(f"{world:>8} {100 * f['rate']:>8.1f}% {ci:>13} {f['median'] or '-':>7} "
              f"{f['p90'] or '-':>5} {f['collisions']:>10}")
    Path(args.out).write_text(json.dumps({"figures": table, "runs": results}, indent=2)
                              + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
