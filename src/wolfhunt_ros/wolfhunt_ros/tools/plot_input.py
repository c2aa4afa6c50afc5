"""What wolfhunt-plot reads: a run (a bag, a trace or a run folder) as arrays, with its scenario.

:func:`load_input` finds the scenario (the bag's, the ``scenario.yaml`` beside a trace, or
``--config``), refuses one the run was not made with, and gives the run's seed; a
:class:`Hunt` holds the trace as arrays, what every figure draws from.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.config import ConfigError, load_scenario
from ..core.io import read_jsonl
from ..core.scenario import Scenario
from ..core.trace import RobotRecord, TraceLine, read_trace
from .bagfile import opened_bag
from .bagtrace import bag_scenario, trace_in

#: A trace's first positions and its scenario's starts agree to this (units; both exact).
START_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Hunt:
    """A hunt's trace as arrays: what every figure draws from."""

    names: tuple[str, ...]
    iterations: np.ndarray
    """Iteration of each trace line, shape ``(T,)``."""
    positions: np.ndarray
    """Robot positions, shape ``(T, N, 2)``."""
    targets: np.ndarray
    """Prey positions, shape ``(T, K, 2)``."""
    prey: np.ndarray
    """Each robot's prey (index), shape ``(T, N)``."""
    virtual_targets: np.ndarray
    """Virtual targets, shape ``(T, N, 2)``."""
    roles: list[dict[str, str]]
    """Each line's role label of every robot."""
    caught: tuple[int | None, ...]
    """The iteration each prey was caught at (``None``: not caught)."""
    headings: np.ndarray | None = None
    """Diff-drive robots' headings (radians), shape ``(T, N)``; ``None``: holonomic."""

    @classmethod
    def from_trace(cls, trace: Sequence[TraceLine], scenario: Scenario) -> Hunt:
        """Read a trace (of one prey or several): :func:`~wolfhunt_ros.core.trace.read_trace`.

        :raises ValueError: it has no line, or a line lacks a field.
        """
        records = read_trace(trace, scenario)
        if not records:
            raise ValueError("it has no line")
        names = records[0].names

        def rows(value: Callable[[RobotRecord], Any]) -> list[list[Any]]:
            return [[value(record.robots[n]) for n in names] for record in records]

        headings = records[0].robots[names[0]].heading is not None
        return cls(
            names=names, iterations=np.array([r.iteration for r in records]),
            positions=np.array(rows(lambda r: r.position), dtype=np.float64),
            targets=np.array([r.targets for r in records], dtype=np.float64),
            prey=np.array(rows(lambda r: r.prey), dtype=np.int64),
            virtual_targets=np.array(rows(lambda r: r.virtual_target), dtype=np.float64),
            roles=[{n: r.robots[n].role for n in names} for r in records],
            caught=records[-1].caught,
            headings=np.array(rows(lambda r: r.heading), dtype=np.float64) if headings
            else None)

    @property
    def captured(self) -> bool:
        """Whether every prey was caught."""
        return all(c is not None for c in self.caught)

    def capture_position(self, prey: int) -> np.ndarray | None:
        """Where prey ``prey`` was caught (``None``: it was not)."""
        iteration = self.caught[prey]
        if iteration is None:
            return None
        return self.targets[int(np.searchsorted(self.iterations, iteration)), prey]

    def distance_to_prey(self) -> np.ndarray:
        """Each robot's distance to its prey, shape ``(T, N)``."""
        own = np.take_along_axis(self.targets, self.prey[:, :, None], axis=1)
        return np.linalg.norm(self.positions - own, axis=2)

    def best_cost(self) -> np.ndarray:
        """Per prey, the distance of the robot closest to it, shape ``(T, K)``."""
        return np.linalg.norm(self.positions[:, :, None, :] - self.targets[:, None, :, :],
                              axis=3).min(axis=1)

    def obstacle_distance(self, scenario: Scenario) -> np.ndarray:
        """Each robot's distance to the nearest obstacle's surface, shape ``(T, N)``."""
        if not scenario.obstacles:
            return np.full(self.positions.shape[:2], np.inf)
        centres = np.array([o.center for o in scenario.obstacles])
        radii = np.array([o.radius for o in scenario.obstacles])
        gaps = np.linalg.norm(self.positions[:, :, None, :] - centres, axis=3) - radii
        return gaps.min(axis=2)


def summary_seed(path: Path) -> int | None:
    """The ``seed`` of the run summary at ``path`` (``None``: no such file, or no seed in it)."""
    try:
        seed = json.loads(path.read_text(encoding="utf-8")).get("seed")
    except (OSError, ValueError, AttributeError):
        return None
    return seed if isinstance(seed, int) else None


def load_input(path: Path, config: str | None) -> tuple[Hunt, Scenario, Path, int | None]:
    """The hunt and scenario of a bag, a trace file or a run folder, where plots go, and its seed.

    The seed is the run's: its summary's (``summary.json`` beside a trace, as in a run
    folder), else that of the scenario the run recorded (the bag's, or the ``scenario.yaml``
    beside a trace); ``None`` when only ``--config`` tells the scenario, whose seed need not
    be the run's (``wolfhunt-sim --seed``).
    """
    if path.is_dir() and (path / "trace.jsonl").is_file():  # a run folder
        path = path / "trace.jsonl"
    seed: int | None
    if path.is_dir():
        with opened_bag(path) as reader:  # opening a bag takes long: once for both
            recorded = bag_scenario(reader)  # a bag without one is no bag of a run
            trace = trace_in(reader, recorded)
        scenario = load_scenario(config) if config else recorded
        seed = recorded.seed
    else:
        if not path.is_file():
            raise ConfigError("INPUT", f"{path} does not exist",
                              "a bag folder, a trace (.jsonl) or a run folder")
        if _is_summary(path):
            raise ConfigError("INPUT", f"{path} is a run's summary, not its trace",
                              f"the trace beside it, {path.parent / 'trace.jsonl'}, or "
                              "the run folder")
        beside = path.parent / "scenario.yaml"
        if config is None and not beside.is_file():
            raise ConfigError("--config", f"no scenario.yaml beside {path}",
                              "the scenario YAML the trace was run with")
        scenario = load_scenario(config or beside)
        seed = summary_seed(path.parent / "summary.json")
        if seed is None and config is None:
            seed = scenario.seed
        try:
            trace = read_jsonl(path)
        except (OSError, ValueError) as exc:
            raise ConfigError("INPUT", f"{path} is not a readable trace ({exc})",
                              "a trace of wolfhunt-sim --trace or run_demo.sh") from None
    try:
        hunt = Hunt.from_trace(trace, scenario)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ConfigError("INPUT", f"{path} is not a trace of this scenario "
                          f"({type(exc).__name__}: {exc})",
                          "a trace of wolfhunt-sim --trace or run_demo.sh, with lines of "
                          "iteration, target and robots") from None
    mismatch = _mismatch(hunt, scenario, starts=not path.is_dir())
    if mismatch:
        raise ConfigError("--config" if config else "INPUT", f"{path} is not a run of this "
                          f"scenario: {mismatch}", "the scenario YAML the run was made with")
    return hunt, scenario, path.parent / "plots", seed


def _mismatch(hunt: Hunt, scenario: Scenario, starts: bool) -> str | None:
    """How a hunt is not one of ``scenario``, or ``None``.

    Its robots, its prey, and with ``starts`` where they start, when its first line is
    iteration 0.
    """
    if sorted(hunt.names) != sorted(scenario.robot_names):
        return (f"its robots are {', '.join(hunt.names)}, the scenario's "
                f"{', '.join(scenario.robot_names)}")
    prey = len(scenario.target.starts)
    if hunt.targets.shape[1] != prey:
        return f"it hunts {hunt.targets.shape[1]} prey, the scenario {prey}"
    if not starts or hunt.iterations[0] != 0:
        return None
    for i, name in enumerate(hunt.names):
        start = scenario.robots[scenario.robot_names.index(name)].start
        if math.dist(hunt.positions[0, i], start) > START_TOLERANCE:
            return (f"{name} starts at {hunt.positions[0, i].tolist()}, in the scenario at "
                    f"{list(start)}")
    for k, start in enumerate(scenario.target.starts):
        if math.dist(hunt.targets[0, k], start) > START_TOLERANCE:
            return (f"the prey starts at {hunt.targets[0, k].tolist()}, in the scenario at "
                    f"{list(start)}")
    return None


def _is_summary(path: Path) -> bool:
    """Whether ``path`` holds a run's ``summary.json`` (one JSON object of a hunt's end)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and {"captured", "iterations"} <= data.keys()
