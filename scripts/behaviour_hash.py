#!/usr/bin/env python3
"""The behaviour hash: one SHA-256 of the traces and summaries of 80 headless hunts.

A refactoring that claims to change no behaviour keeps this hash. The 80 runs cover every
strategy, every prey motion and both drives: seeds 0-47 are the 48 combinations on the
paper's scenario, seeds 48-79 the first 32 of them on random scenes (``random_scenario``
with 2-8 obstacles; two prey and 7-8 robots at odd seeds, one prey and 4-8
robots at even ones). Each run is hashed as its JSON
(sorted keys; Python's float repr, which round-trips every bit), in seed order.

Prints the hash (and, with ``--runs``, one hash per run, to find the first that differs).
``--expect HASH`` exits 1 when the hash differs. ``--seeds N`` hashes the first N runs only.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import sys
from collections.abc import Iterator

from wolfhunt_ros.core.config import (
    default_scenario_path,
    load_scenario,
    with_drive,
    with_hunt_overrides,
)
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.scenario import Scenario

RUNS = 80
#: The strategies, prey motions and drives hashed: those of the hash's first version, named
#: here so that a strategy or prey added later changes no run of the 80 (and so no hash).
HASHED_STRATEGIES = ("paper", "no-antagonists", "pursuit", "no-apf", "encircle", "voronoi")
HASHED_MOTIONS = ("random", "evasive", "maxmin", "voronoi")
HASHED_DRIVES = ("holonomic", "diff_drive")
COMBINATIONS = list(itertools.product(HASHED_STRATEGIES, HASHED_MOTIONS, HASHED_DRIVES))


def scenarios(count: int) -> Iterator[tuple[int, Scenario]]:
    """The first ``count`` of the hashed runs: each seed with its scenario."""
    paper = load_scenario(default_scenario_path())
    for seed in range(count):
        strategy, motion, drive = COMBINATIONS[seed % len(COMBINATIONS)]
        n_prey = 1 + seed % 2
        base = paper if seed < len(COMBINATIONS) else random_scenario(
            seed, (3 * n_prey + 1, 8), (2, 8), base=paper, n_prey=n_prey)
        scenario = with_hunt_overrides(with_drive(base, drive), strategy, motion, None)
        yield seed, scenario


def run_digest(scenario: Scenario, seed: int) -> str:
    """The SHA-256 of one run's trace and summary."""
    result = run(scenario, seed)
    text = json.dumps({"trace": result.trace, "summary": result.summary}, sort_keys=True,
                      allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def main() -> int:
    """Hash the runs, print the hash; exit 1 when it is not the one ``--expect`` names."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--seeds", type=int, default=RUNS, metavar="N",
                        help=f"hash the first N runs (default {RUNS})")
    parser.add_argument("--runs", action="store_true", help="print each run's hash too")
    parser.add_argument("--expect", metavar="HASH", help="exit 1 unless the hash is HASH")
    args = parser.parse_args()
    if not 1 <= args.seeds <= RUNS:
        parser.error(f"--seeds: {args.seeds} is out of range: 1 to {RUNS}")
    total = hashlib.sha256()
    for seed, scenario in scenarios(args.seeds):
        digest = run_digest(scenario, seed)
        total.update(digest.encode())
        if args.runs:
            print(f"  seed {seed:2d} {scenario.strategy:<14} {scenario.prey.motion:<8} "
                  f"{scenario.robot.drive:<10} {digest[:16]}")
    print(f"behaviour hash of {args.seeds} runs: {total.hexdigest()}")
    if args.expect and args.expect != total.hexdigest():
        print(f"behaviour_hash.py: the hash differs from {args.expect}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
