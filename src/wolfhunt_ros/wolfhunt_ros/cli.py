"""What the command-line tools share: exit codes, help texts, the hunt options, results.

``wolfhunt-sim``, ``wolfhunt-demo`` (the launcher), ``wolfhunt-experiments`` and
``wolfhunt-bag`` use it; argparse's own ``error()`` already exits with
:data:`EXIT_BAD_INPUT` and a one-line message after the usage.
"""

from __future__ import annotations

import argparse
import math
import textwrap

from .core.config import option_name
from .core.fidelity import ENGINES, SensingParams
from .core.prey import prey_name
from .core.scenario import PreyParams
from .core.schema import params_of
from .core.strategy import DEFAULT_STRATEGY, STRATEGIES
from .core.summary import Summary

#: A run that did not complete: a bag or results found incomplete.
EXIT_INCOMPLETE = 1
#: Bad input: an option, a configuration, a file that cannot be read or written.
EXIT_BAD_INPUT = 2
#: Width of the help texts that are wrapped here rather than by argparse.
HELP_WIDTH = 79
#: The prey motions of a scenario (``prey.motion``).
PREY_MOTIONS: tuple[str, ...] = next(
    p.choices or () for p in params_of(PreyParams) if p.name == "motion")


def strategies_help() -> str:
    """The strategies with their one-line descriptions, for a parser's ``--help`` epilog.

    The parser needs ``formatter_class=argparse.RawDescriptionHelpFormatter`` (and its
    description wrapped at :data:`HELP_WIDTH`).
    """
    column = max(len(name) for name in STRATEGIES) + 2
    lines = [f"strategies (--strategy; default {DEFAULT_STRATEGY}):"]
    for name, strategy in STRATEGIES.items():
        lines.append(textwrap.fill(strategy.description, HELP_WIDTH,
                                   initial_indent=f"  {name:<{column}}",
                                   subsequent_indent=" " * (column + 2)))
    return "\n".join(lines)


def add_hunt_options(parser: argparse.ArgumentParser, extra_prey: str = "") -> None:
    """``--strategy``, ``--prey`` and ``--prey-speed-ratio``: overrides of the config's.

    ``extra_prey`` ends the help of ``--prey``: choices the caller adds and handles itself.
    """
    parser.add_argument("--strategy", metavar="NAME", help="hunting strategy (overrides "
                        f"the file's strategy): {', '.join(STRATEGIES)}; see below")
    parser.add_argument("--prey", metavar="MOTION", help="the prey's motion (overrides the "
                        f"file's prey.motion): {', '.join(PREY_MOTIONS)}{extra_prey}")
    parser.add_argument("--prey-speed-ratio", type=float, metavar="R", help="a fleeing prey's "
                        "speed as a fraction of robot.max_speed (overrides the file's "
                        "prey.speed_ratio)")


def add_engine_option(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--engine``: the override of the config's ``world.engine``."""
    parser.add_argument("--engine", metavar="NAME", help="the world's engine (overrides the "
                        f"file's world.engine): {', '.join(ENGINES)} (rigid bodies in MuJoCo; "
                        "docs/physics.md)")


def add_sensing_options(parser: argparse.ArgumentParser) -> None:
    """The overrides of the config's ``sensing`` section: ``--pose-noise`` and the others.

    One option per field (``--yaw-noise``, ``--pose-delay``, ``--pose-drop``);
    :func:`sensing_overrides` reads them back.
    """
    group = parser.add_argument_group("imperfect sensing (overrides of the file's sensing "
                                      "section; default: exact poses)")
    for spec in params_of(SensingParams):
        group.add_argument(option_name(spec.name), type=float, metavar="X",
                           help=f"{spec.description} ({spec.unit}, in {spec.allowed()})")


def sensing_overrides(args: argparse.Namespace) -> dict[str, float]:
    """The sensing options given on the command line, by field name."""
    return {spec.name: getattr(args, spec.name) for spec in params_of(SensingParams)
            if getattr(args, spec.name) is not None}


def period(text: str) -> float:
    """An ``argparse`` type: a period in seconds, a finite number > 0 (a timer's)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"{text!r} is not a period; allowed: a finite "
                                         "number of seconds > 0")
    return value


def counted(count: int, noun: str) -> str:
    """``1 topic``, ``2 topics``: a count with its noun, singular for one."""
    return f"{count} {noun}" if count == 1 else f"{count} {noun}s"


def _number(value: object) -> str:
    return f"{value:.3f}" if isinstance(value, float) else "n/a"


def _capture(captured: bool, iteration: int | None, position: object,
             iterations: int) -> str:
    if not captured:
        return f"not captured after {counted(iterations, 'iteration')}"
    assert isinstance(position, list | tuple)
    return f"captured at iteration {iteration} at ({position[0]:.4f}, {position[1]:.4f})"


def result_line(summary: Summary) -> str:
    """The one-line result printed at the end of a run (with several prey, each one's)."""
    prey = summary.get("prey", [])
    if len(prey) > 1:
        outcome = ", ".join(
            f"{prey_name(k)} " + _capture(p["captured"], p["capture_iteration"],
                                          p["capture_position"], summary["iterations"])
            for k, p in enumerate(prey))
    else:
        outcome = _capture(summary["captured"], summary["capture_iteration"],
                           summary["capture_position"], summary["iterations"])
    return (f"seed {summary['seed']}: {outcome}; collisions {summary['collisions']}, "
            f"min obstacle clearance {_number(summary['min_obstacle_clearance'])}")
