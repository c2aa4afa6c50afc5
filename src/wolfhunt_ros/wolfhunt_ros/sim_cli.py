"""``wolfhunt-sim``: run one hunt headless, without ROS."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence
from typing import NoReturn

from .core.config import (
    ConfigError,
    PreyParams,
    default_scenario_path,
    load_scenario,
    with_hunt_overrides,
    with_overrides,
)
from .core.engine import run
from .core.io import write_json, write_jsonl
from .core.strategy import STRATEGIES

EXIT_BAD_INPUT = 2


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit with code 2 and a one-line message."""

    def error(self, message: str) -> NoReturn:  # noqa: D102 - argparse's own contract
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = Parser(prog="wolfhunt-sim", description="Run one multi-robot hunt headless "
                     "(wolf swarm roles + artificial potential field) and print its result.")
    parser.add_argument("--config", help="scenario YAML (default: the paper's scenario, "
                        "config/paper.yaml)")
    parser.add_argument("--seed", type=int, help="random seed (overrides the file's seed)")
    parser.add_argument("--max-iterations", type=int,
                        help="iteration limit (overrides the file's max_iterations; it is "
                        "also the max_iteration of eq. 7)")
    add_hunt_options(parser)
    parser.add_argument("--summary", help="write the run's summary here (JSON)")
    parser.add_argument("--trace", help="write one line per iteration here (JSON Lines)")
    return parser


def add_hunt_options(parser: argparse.ArgumentParser) -> None:
    """``--strategy``, ``--prey`` and ``--prey-speed-ratio``: overrides of the config's."""
    prey_field = {f.name: f for f in dataclasses.fields(PreyParams)}
    parser.add_argument("--strategy", help="hunting strategy (overrides the file's "
                        f"strategy): {', '.join(STRATEGIES)}")
    parser.add_argument("--prey", help="the prey's motion (overrides the file's "
                        f"prey.motion): {', '.join(prey_field['motion'].metadata['choices'])}")
    parser.add_argument("--prey-speed-ratio", type=float, help="evasive prey's speed as a "
                        "fraction of robot.max_speed (overrides the file's prey.speed_ratio)")


def _number(value: object) -> str:
    return f"{value:.3f}" if isinstance(value, float) else "n/a"


def result_line(summary: dict[str, object]) -> str:
    """The one-line result printed at the end of a run."""
    if summary["captured"]:
        pos = summary["capture_position"]
        assert isinstance(pos, list)
        outcome = (f"captured at iteration {summary['capture_iteration']} at "
                   f"({pos[0]:.4f}, {pos[1]:.4f})")
    else:
        outcome = f"not captured after {summary['iterations']} iterations"
    return (f"seed {summary['seed']}: {outcome}; collisions {summary['collisions']}, "
            f"min obstacle clearance {_number(summary['min_obstacle_clearance'])}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (0 run completed, 2 bad input)."""
    args = _parser().parse_args(argv)
    try:
        scenario = with_hunt_overrides(
            with_overrides(load_scenario(args.config or default_scenario_path()), args.seed,
                           args.max_iterations),
            args.strategy, args.prey, args.prey_speed_ratio)
    except ConfigError as exc:
        print(f"wolfhunt-sim: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    result = run(scenario)
    outputs = [("--trace", args.trace, write_jsonl, result.trace),
               ("--summary", args.summary, write_json, result.summary)]
    for option, path, write, data in outputs:
        if path:
            try:
                write(path, data)
            except OSError as exc:
                print(f"wolfhunt-sim: error: {option} {path}: cannot be written "
                      f"({exc.strerror})", file=sys.stderr)
                return EXIT_BAD_INPUT
    print(result_line(result.summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
