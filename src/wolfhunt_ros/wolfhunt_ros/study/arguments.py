"""The command line of ``wolfhunt-experiments``: its options, and the sets they ask for.

:func:`argument_parser` is the argument parser; :func:`specs_from_args` turns its arguments into
sets (:class:`~wolfhunt_ros.study.presets.SetSpec`) or a :class:`ConfigError` that names
the option; :func:`check_out` and :func:`make_folders` check and make the output folders
before any run, so that no run is made to be lost.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..cli import PREY_MOTIONS, add_engine_option, add_sensing_options, sensing_overrides
from ..core.config import ConfigError, default_scenario_path, option_name
from ..core.io import unwritable_reason
from ..core.strategy import STRATEGIES
from .presets import PRESETS, SetSpec
from .sweep import parse_sweep

_SPEC_DEFAULTS = {f.name: f.default for f in dataclasses.fields(SetSpec)}
RANDOM_DEFAULTS: dict[str, Any] = {
    "robots": [4, 6, 8],
    **{name: _SPEC_DEFAULTS[name] for name in ("obstacles", "obstacle_radius", "size",
                                               "prey_count")}}
"""The random scenes' options (``--robots`` ...) and their defaults (a set's, but for the
robot counts: one set each); only with ``--random``."""


def _words(values: Sequence[float]) -> str:
    return " ".join(f"{v:g}" for v in values)


def argument_parser() -> argparse.ArgumentParser:
    """``wolfhunt-experiments``'s argument parser (docs/experiments.md has every option)."""
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="wolfhunt-experiments", description="Run many headless hunts "
        "with several strategies side by side; write runs.csv, summary.json and figures.")
    parser.add_argument("--out", required=True, help="output folder (new or empty)")
    parser.add_argument("--preset", metavar="NAME", help="a predefined set of "
                        "experiments (results: the measurement of docs/results.md; "
                        "sensitivity: the parameter sweeps of docs/sensitivity.md; "
                        "robustness: noisy, late and lost poses on both engines, "
                        "docs/robustness_results.md; open: encirclement in the open field, "
                        "docs/open.md); replaces the set options but --seeds and --first-seed")
    parser.add_argument("--sets", nargs="+", metavar="NAME", help="with --preset: run only "
                        "these of its sets (by name)")
    sets = parser.add_argument_group("sets (without --preset)")
    sets.add_argument("--config", nargs="+", default=[], help="scenario files, one set each")
    sets.add_argument("--random", type=int, metavar="N", help="N random scenes per robot "
                      "count, one run each (seed = the scene's)")
    sets.add_argument("--robots", type=int, nargs="+",
                      help="with --random: robot counts of the random scenes (default "
                      f"{_words(RANDOM_DEFAULTS['robots'])})")
    sets.add_argument("--obstacles", type=int, nargs=2, metavar=("LOW", "HIGH"),
                      help="with --random: obstacle count range of the random scenes "
                      f"(default {_words(RANDOM_DEFAULTS['obstacles'])})")
    sets.add_argument("--obstacle-radius", type=float, nargs=2, metavar=("LOW", "HIGH"),
                      help="with --random: obstacle radius range (default "
                      f"{_words(RANDOM_DEFAULTS['obstacle_radius'])})")
    sets.add_argument("--size", type=float,
                      help="with --random: side of the random scenes' square workspace "
                      f"(default {RANDOM_DEFAULTS['size']:g})")
    sets.add_argument("--prey-count", type=int, help="with --random: prey per random scene "
                      f"(default {RANDOM_DEFAULTS['prey_count']})")
    sets.add_argument("--seeds", type=int,
                      help="seeds per scenario file (default 100; refused with --random alone); "
                      "with --preset, the seeds (or random scenes) of every set of the "
                      "preset instead of its own")
    sets.add_argument("--first-seed", type=int, help="first seed (default 0); with --preset, "
                      "the first seed (or random scene) of every set of the preset")
    sets.add_argument("--prey", metavar="MOTION", help="prey motion override: "
                      f"{', '.join(PREY_MOTIONS)}")
    sets.add_argument("--prey-speed-ratio", type=float, nargs="+", default=[],
                      help="speed ratios of a prey that flees (--prey evasive, maxmin, "
                      "voronoi or gap), one set each")
    sets.add_argument("--max-iterations", type=int, help="iteration limit override")
    sets.add_argument("--sweep", nargs="+", default=[], metavar="FIELD=VALUES",
                      help="run every set at every point of the grid of these fields, each "
                      "FIELD=START:STOP:COUNT (COUNT values, both ends included) or "
                      "FIELD=V1,V2,...; a field is a parameter of the scenario file, e.g. "
                      "wsa.step_factor or apf.repulsion")
    add_engine_option(sets)
    add_sensing_options(parser)
    parser.add_argument("--strategies", nargs="+",
                        help=f"strategies to compare (default all: {' '.join(STRATEGIES)})")
    parser.add_argument("--jobs", type=int, help="worker processes (default: the number of "
                        "cores)")
    parser.add_argument("--cluster", metavar="ADDRESS", help="run on the Dask distributed "
                        "cluster whose scheduler is at ADDRESS (e.g. tcp://host:8786) "
                        "instead of local processes")
    parser.add_argument("--doc", help="also write the results page (Markdown; with a "
                        "preset, the preset's page) here, its figures beside it in <name>/")
    return parser


SET_OPTIONS = ("config", "random", "prey", "max_iterations", "sweep", "engine")


def _nearest_set(name: str, names: Sequence[str]) -> str | None:
    """The set ``name`` most likely meant, or ``None``.

    Its numbers written as the names write them (``%g``: ``1.0`` is ``1``), else the
    closest spelling (:mod:`difflib`).
    """

    def number(word: str) -> str:
        try:
            return f"{float(word):g}"
        except ValueError:
            return word
    written = "-".join(number(word) for word in name.split("-"))
    if written in names:
        return written
    close = difflib.get_close_matches(name, names, n=1)
    return close[0] if close else None


def specs_from_args(args: argparse.Namespace) -> list[SetSpec]:
    """The sets the command line asks for; :class:`ConfigError` on a bad combination."""
    if args.preset is not None and args.preset not in PRESETS:
        raise ConfigError("--preset", f"{args.preset!r} is not a known preset",
                          ", ".join(sorted(PRESETS)))
    if args.prey is not None and args.prey not in PREY_MOTIONS:
        raise ConfigError("--prey", f"{args.prey!r} is not a known choice",
                          ", ".join(PREY_MOTIONS))
    if args.sets and not args.preset:
        raise ConfigError("--sets", "given without --preset", "--preset NAME --sets SET ...")
    if args.preset:
        given = [option_name(o) for o in (*SET_OPTIONS, *RANDOM_DEFAULTS,
                                       *sensing_overrides(args))
                 if getattr(args, o) is not None and getattr(args, o) != []]
        specs = PRESETS[args.preset].sets()
        fixed = all(spec.strategies for spec in specs)  # no --strategies to choose from
        if given or args.prey_speed_ratio:
            raise ConfigError("--preset", f"it sets the experiments itself, but "
                              f"{', '.join(given) or '--prey-speed-ratio'} was given",
                              "--preset with only --sets, --seeds, --first-seed, --out, "
                              f"{'' if fixed else '--strategies, '}--jobs, --cluster, --doc")
        for option, value, low in (("--seeds", args.seeds, 1),
                                   ("--first-seed", args.first_seed, 0)):
            if value is not None and value < low:
                raise ConfigError(option, f"{value} is too small", f"an integer >= {low}")
        if args.seeds is not None:
            specs = [dataclasses.replace(spec, seeds=args.seeds) for spec in specs]
        if args.first_seed is not None:
            specs = [dataclasses.replace(spec, first_seed=args.first_seed) for spec in specs]
        if args.strategies and fixed:
            raise ConfigError("--strategies", f"the {args.preset} preset sets the strategies "
                              "of each of its sets", f"--preset {args.preset} without "
                              "--strategies")
        if args.sets:
            names = [spec.name for spec in specs]
            unknown = [name for name in args.sets if name not in names]
            if unknown:
                near = _nearest_set(unknown[0], names)
                hint = f" (did you mean {near}?)" if near else ""
                raise ConfigError("--sets", f"{', '.join(unknown)}: not a set of the preset "
                                  f"{args.preset}{hint}", ", ".join(names))
            specs = [spec for spec in specs if spec.name in args.sets]
        return specs
    seeds = 100 if args.seeds is None else args.seeds
    first_seed = 0 if args.first_seed is None else args.first_seed
    checks = [("--seeds", seeds, 1), ("--first-seed", first_seed, 0)]
    if args.random is not None:
        checks.append(("--random", args.random, 1))
    for option, value, low in checks:
        if value < low:
            raise ConfigError(option, f"{value} is too small", f"an integer >= {low}")
    scenes = _random_scenes(args)
    if args.seeds is not None and args.random and not args.config:
        raise ConfigError("--seeds", "given with --random alone: a random scene runs once, "
                          "with the scene's seed", "--random N for N scenes per robot "
                          "count, or --seeds with --config FILE ...")
    if args.prey_speed_ratio and args.prey in (None, "random"):
        raise ConfigError("--prey-speed-ratio", "given without a prey that flees",
                          "--prey evasive|maxmin|voronoi|gap --prey-speed-ratio R [R ...]")
    common = {"prey": args.prey, "max_iterations": args.max_iterations,
              "first_seed": first_seed, "sweep": parse_sweep(args.sweep),
              "sensing": tuple(sensing_overrides(args).items()), "engine": args.engine}
    specs = [SetSpec(Path(c).stem, c, seeds=seeds, **common) for c in args.config]
    if args.random:
        prey_count = scenes["prey_count"]
        suffix = f"-{prey_count}prey" if prey_count > 1 else ""
        specs += [SetSpec(f"random-{n}{suffix}", robots=n, seeds=args.random,
                          obstacles=tuple(scenes["obstacles"]), size=scenes["size"],
                          obstacle_radius=tuple(scenes["obstacle_radius"]),
                          prey_count=prey_count, **common) for n in scenes["robots"]]
    if not specs:
        specs = [SetSpec("paper", str(default_scenario_path()), seeds=seeds, **common)]
    if args.prey_speed_ratio:
        specs = [dataclasses.replace(s, name=f"{s.name}-{args.prey}-{r:g}", speed_ratio=r)
                 for s in specs for r in args.prey_speed_ratio]
    if len({s.name for s in specs}) < len(specs):
        raise ConfigError("--config", "two sets have the same name (file stem)",
                          "scenario files with different names")
    return specs


def _random_scenes(args: argparse.Namespace) -> dict[str, Any]:
    """The random scenes' options: those given (only with ``--random``), else the defaults."""
    given = [name for name in RANDOM_DEFAULTS if getattr(args, name) is not None]
    if given and args.random is None:
        raise ConfigError(option_name(given[0]), "given without --random: it shapes the "
                          "random scenes", f"--random N {option_name(given[0])} ...")
    scenes = {name: RANDOM_DEFAULTS[name] if getattr(args, name) is None
              else getattr(args, name) for name in RANDOM_DEFAULTS}
    prey_count = scenes["prey_count"]
    if prey_count < 1:
        raise ConfigError("--prey-count", f"{prey_count} is too small", "an integer >= 1")
    fewest = 3 * prey_count  # capture.min_hunters for each prey
    for n in scenes["robots"]:
        if n < fewest and args.robots is None:
            raise ConfigError("--prey-count", f"{prey_count} prey need at least {fewest} "
                              f"robots a scene, and the default --robots "
                              f"{_words(RANDOM_DEFAULTS['robots'])} has {n}",
                              f"--robots N ... with every N >= {fewest}")
        if n < fewest:
            raise ConfigError("--robots", f"{n} is too small", f"an integer >= {fewest}"
                              + (f" ({prey_count} prey)" if prey_count > 1 else ""))
    low, high = scenes["obstacles"]
    if not 0 <= low <= high:
        raise ConfigError("--obstacles", f"{scenes['obstacles']} is not a range",
                          "0 <= LOW <= HIGH")
    if not (math.isfinite(scenes["size"]) and scenes["size"] > 0):
        raise ConfigError("--size", f"{scenes['size']} is not a side", "a finite number > 0")
    low, high = scenes["obstacle_radius"]
    if not 0 < low <= high:
        raise ConfigError("--obstacle-radius", f"{scenes['obstacle_radius']} is not a range",
                          "0 < LOW <= HIGH")
    return scenes


def check_out(path: Path) -> None:
    """Refuse an ``--out`` that exists and is not an empty folder."""
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise ConfigError("--out", f"{path} exists and is not an empty folder",
                          "a new or empty folder (earlier results are never overwritten)")


def make_folders(out: Path, doc: str | None) -> None:
    """Make ``--out`` and ``--doc``'s folder before any run: no result is made to be lost."""
    if doc is not None and (not doc or Path(doc).is_dir()):
        raise ConfigError("--doc", f"{doc!r} is not a file path", "a Markdown file's path")
    for option, folder in (*((("--doc", Path(doc).parent),) if doc else ()), ("--out", out)):
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(option, f"{folder} cannot be made "
                              f"({unwritable_reason(folder, exc, folder=True)})",
                              "a folder that can be made and written") from exc
