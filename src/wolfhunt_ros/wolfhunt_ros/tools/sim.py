"""``wolfhunt-sim``: run one hunt headless, without ROS."""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
from collections.abc import Sequence

from ..cli import (
    EXIT_BAD_INPUT,
    HELP_WIDTH,
    add_engine_option,
    add_hunt_options,
    add_sensing_options,
    result_line,
    sensing_overrides,
    strategies_help,
)
from ..core.config import ConfigError, load_with_overrides
from ..core.engine import run
from ..core.io import unwritable_reason, write_json, write_jsonl


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="wolfhunt-sim", description=textwrap.fill(
            "Run one multi-robot hunt headless (wolf swarm roles + artificial potential "
            "field) and print its result.", HELP_WIDTH),
        epilog=strategies_help(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", help="scenario YAML (default: the paper's scenario, "
                        "config/paper.yaml)")
    parser.add_argument("--seed", type=int, help="random seed (overrides the file's seed)")
    parser.add_argument("--max-iterations", type=int,
                        help="iteration limit (overrides the file's max_iterations; it is "
                        "also the max_iteration of eq. 7)")
    add_hunt_options(parser)
    add_engine_option(parser)
    add_sensing_options(parser)
    parser.add_argument("--summary", help="write the run's summary here (JSON)")
    parser.add_argument("--trace", help="write one line per iteration here (JSON Lines)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (0 run completed, 2 bad input)."""
    args = _parser().parse_args(argv)
    try:
        scenario = load_with_overrides(
            args.config, seed=args.seed, max_iterations=args.max_iterations,
            strategy=args.strategy, motion=args.prey, speed_ratio=args.prey_speed_ratio,
            sensing=sensing_overrides(args), engine=args.engine)
    except ConfigError as exc:
        print(f"wolfhunt-sim: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for option, path in (("--trace", args.trace), ("--summary", args.summary)):
        if path == "":
            print(f"wolfhunt-sim: error: {option}: an empty path; allowed: a file path",
                  file=sys.stderr)
            return EXIT_BAD_INPUT
    if args.trace is not None and args.summary is not None and \
            os.path.realpath(args.trace) == os.path.realpath(args.summary):
        print(f"wolfhunt-sim: error: --trace: {args.trace} is also --summary's file; allowed: "
              "two files", file=sys.stderr)
        return EXIT_BAD_INPUT
    result = run(scenario)
    outputs = [("--trace", args.trace, write_jsonl, result.trace),
               ("--summary", args.summary, write_json, result.summary)]
    for option, path, write, data in outputs:
        if path is not None:
            try:
                write(path, data)
            except OSError as exc:
                print(f"wolfhunt-sim: error: {option} {path}: cannot be written "
                      f"({unwritable_reason(path, exc)})", file=sys.stderr)
                return EXIT_BAD_INPUT
    print(result_line(result.summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
