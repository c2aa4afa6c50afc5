"""Reading a scenario: the YAML file checked field by field into a :class:`Scenario`.

The scenario's types are :mod:`~wolfhunt_ros.core.scenario`'s; this module loads, checks,
overrides and writes them back.

A scenario file is YAML. Five keys are fixed so that scenario files written elsewhere work
(``workspace``, ``target``, ``robots``, ``obstacles``, ``seed``); the algorithm's parameters
live in the sections ``wsa``, ``apf``, ``robot``, ``timing``, ``capture``, ``prey``,
``sensing`` and ``world`` (the engine), plus
the top-level ``max_iterations`` and ``strategy`` (a name of
:data:`~wolfhunt_ros.core.strategy.STRATEGIES`). ``target.start`` is one point, or a list
of points for several prey. Every parameter is described once, as a
:class:`~wolfhunt_ros.core.schema.Param` in the metadata of its dataclass field (paper
symbol, unit, range, meaning, why the default): the validator and the parameter table of
the docs are derived from it, as the nodes' ROS parameter descriptors are from the nodes'
own :class:`~wolfhunt_ros.core.schema.Param` values.

Every bad value raises :class:`ConfigError`, which names the field, what was wrong and what
is allowed.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .fidelity import ENGINES, SensingParams
from .scenario import (
    DIFF_DRIVE,
    DRIVES,
    HOLONOMIC,
    MAX_ITERATIONS_BOUND,
    PARAM_SECTIONS,
    SEED_BOUND,
    Obstacle,
    PreyParams,
    RobotParams,
    RobotSpec,
    Scenario,
    TargetSpec,
    Workspace,
    WsaParams,
)
from .schema import POSITIVE, Bound, ConfigError, params_of
from .strategy import DEFAULT_STRATEGY, STRATEGIES
from .yamldoc import load_yaml

TOP_LEVEL_KEYS = ("workspace", "target", "robots", "obstacles", "seed", "max_iterations",
                  "strategy")
REQUIRED_KEYS = ("workspace", "obstacles", "target", "robots")
NAME_ALLOWED = "a non-empty ROS name: a letter, then letters, digits or '_'"


def _yaml_number_hint(value: Any) -> str:
    """For a text YAML read as a string though it is a number (``1e-3``): how to write it."""
    written = re.fullmatch(r"([+-]?\d+)([eE][+-]?\d+)", value) if isinstance(value, str) \
        else None
    if written is None:
        return ""
    return (f" (YAML reads an exponent without a dot as text: write "
            f"{written[1]}.0{written[2]})")


def _number(value: Any, path: str, bound: Bound | None = None, integer: bool = False) -> Any:
    noun = "integer" if integer else "number"
    kind = f"an {noun}" if integer else f"a {noun}"
    allowed = f"{kind} in {bound.describe(integer)}" if bound else f"a finite {noun}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(path, f"expected {kind}, got {value!r}{_yaml_number_hint(value)}",
                          allowed)
    if integer and not (isinstance(value, int) or float(value).is_integer()):
        raise ConfigError(path, f"expected {kind}, got {value!r}", allowed)
    if isinstance(value, int) and abs(value) > 2**63:
        raise ConfigError(path, "the value is too large", allowed)
    if not math.isfinite(value):
        raise ConfigError(path, f"{value!r} is not finite", allowed)
    if bound is not None and not bound.contains(value):
        raise ConfigError(path, f"{value!r} is out of range", allowed)
    return int(value) if integer else float(value)


def _mapping(value: Any, path: str, allowed_keys: Sequence[str]) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ConfigError(path or "<file>", f"expected a mapping, got {value!r}",
                          f"a mapping with keys {', '.join(allowed_keys)}")
    for key in value:
        if key not in allowed_keys:
            where = f"{path}.{key}" if path else str(key)
            raise ConfigError(where, "unknown key", ", ".join(allowed_keys))
    return value


def _required(data: Mapping[str, Any], key: str, path: str) -> Any:
    if key not in data:
        where = f"{path}.{key}" if path else key
        raise ConfigError(where, "missing", "a value must be given")
    return data[key]


def _point(value: Any, path: str) -> tuple[float, float]:
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != 2:
        raise ConfigError(path, f"expected a point [x, y], got {value!r}",
                          "a list of two finite numbers")
    return (_number(value[0], f"{path}[0]"), _number(value[1], f"{path}[1]"))


def _section(cls: type, value: Any, path: str) -> Any:
    params = params_of(cls)
    data = _mapping(value, path, [p.name for p in params])
    kwargs: dict[str, Any] = {}
    for spec in params:
        if spec.name not in data:
            continue
        where = f"{path}.{spec.name}"
        raw = data[spec.name]
        if spec.choices is not None:
            if raw not in spec.choices:
                raise ConfigError(where, f"{raw!r} is not a known choice", spec.allowed())
            kwargs[spec.name] = raw
        else:
            kwargs[spec.name] = _number(raw, where, spec.bound, integer=spec.integer)
    return cls(**kwargs)


def _starts(value: Any) -> tuple[tuple[float, float], ...]:
    """``target.start``: one point ``[x, y]``, or a non-empty list of points."""
    if isinstance(value, Sequence) and not isinstance(value, str) and value \
            and all(isinstance(v, Sequence) and not isinstance(v, str) for v in value):
        return tuple(_point(v, f"target.start[{i}]") for i, v in enumerate(value))
    if isinstance(value, Sequence) and not isinstance(value, str) and value \
            and any(isinstance(v, Sequence) and not isinstance(v, str) for v in value):
        raise ConfigError("target.start", f"mixes points and numbers: {value!r}",
                          "one point [x, y], or a list of points [[x, y], ...]")
    return (_point(value, "target.start"),)


def _strategy(value: Any, path: str) -> str:
    if not isinstance(value, str) or value not in STRATEGIES:
        raise ConfigError(path, f"{value!r} is not a known strategy", ", ".join(STRATEGIES))
    return value


def _check_name(name: Any, path: str) -> str:
    if not isinstance(name, str) or not name or not name[0].isalpha() or not all(
        ch.isalnum() or ch == "_" for ch in name
    ) or not name.isascii():
        raise ConfigError(path, f"{name!r} is not a valid robot name", NAME_ALLOWED)
    return name


def scenario_from_dict(data: Any) -> Scenario:
    """Build a :class:`Scenario` from parsed YAML, validating every field."""
    data = _mapping(data, "", [*TOP_LEVEL_KEYS, *PARAM_SECTIONS])

    ws_raw = _mapping(_required(data, "workspace", ""), "workspace",
                      ["x_min", "x_max", "y_min", "y_max"])
    workspace = Workspace(*(_number(_required(ws_raw, k, "workspace"), f"workspace.{k}")
                            for k in ("x_min", "x_max", "y_min", "y_max")))
    if workspace.x_max <= workspace.x_min:
        raise ConfigError("workspace.x_max", f"{workspace.x_max!r} is not above x_min "
                          f"{workspace.x_min!r}: the workspace has no area",
                          "x_max > x_min")
    if workspace.y_max <= workspace.y_min:
        raise ConfigError("workspace.y_max", f"{workspace.y_max!r} is not above y_min "
                          f"{workspace.y_min!r}: the workspace has no area",
                          "y_max > y_min")

    obstacles_raw = _required(data, "obstacles", "")
    if not isinstance(obstacles_raw, list):
        raise ConfigError("obstacles", f"expected a list, got {obstacles_raw!r}",
                          "a list (possibly empty) of {center: [x, y], radius: r}")
    obstacles = []
    for i, raw in enumerate(obstacles_raw):
        path = f"obstacles[{i}]"
        ob = _mapping(raw, path, ["center", "radius"])
        obstacles.append(Obstacle(_point(_required(ob, "center", path), f"{path}.center"),
                                  _number(_required(ob, "radius", path), f"{path}.radius",
                                          POSITIVE)))

    robot_params = _section(RobotParams, data.get("robot", {}), "robot")
    narrowest = min(workspace.x_max - workspace.x_min, workspace.y_max - workspace.y_min)
    if 2.0 * robot_params.radius > narrowest:
        raise ConfigError("robot.radius", f"{robot_params.radius!r}: a body this wide does "
                          "not fit in the workspace", f"at most half the workspace's "
                          f"narrower side, {0.5 * narrowest!r}")

    def check_free(point: tuple[float, float], path: str, clearance: float) -> None:
        if not workspace.contains(point):
            raise ConfigError(path, f"{list(point)} is outside the workspace",
                              f"x in [{workspace.x_min:g}, {workspace.x_max:g}], "
                              f"y in [{workspace.y_min:g}, {workspace.y_max:g}]")
        for j, ob in enumerate(obstacles):
            if math.dist(point, ob.center) <= ob.radius + clearance:
                raise ConfigError(path, f"{list(point)} is inside obstacles[{j}]",
                                  "a point farther than radius (+ robot radius) "
                                  "from every obstacle centre")
        x_low, x_high = workspace.x_min + clearance, workspace.x_max - clearance
        y_low, y_high = workspace.y_min + clearance, workspace.y_max - clearance
        if not (x_low <= point[0] <= x_high and y_low <= point[1] <= y_high):
            raise ConfigError(path, f"{list(point)} puts the robot's body "
                              f"(robot.radius {clearance!r}) across a wall",
                              f"x in [{x_low!r}, {x_high!r}], y in [{y_low!r}, {y_high!r}]")

    target_raw = _mapping(_required(data, "target", ""), "target", ["start", "max_step"])
    target = TargetSpec(
        _starts(_required(target_raw, "start", "target")),
        _number(target_raw.get("max_step", 1.0), "target.max_step", POSITIVE),
    )
    for i, start in enumerate(target.starts):
        check_free(start, "target.start" if len(target.starts) == 1 else f"target.start[{i}]",
                   0.0)

    robots_raw = _required(data, "robots", "")
    if not isinstance(robots_raw, list) or not robots_raw:
        raise ConfigError("robots", f"expected a non-empty list, got {robots_raw!r}",
                          "a list of {name: robot_1, start: [x, y]}")
    robots: list[RobotSpec] = []
    for i, raw in enumerate(robots_raw):
        path = f"robots[{i}]"
        rb = _mapping(raw, path, ["name", "start", "heading"])
        name = _check_name(_required(rb, "name", path), f"{path}.name")
        if name in (r.name for r in robots):
            raise ConfigError(f"{path}.name", f"duplicate robot name {name!r}",
                              "a name used by no other robot")
        if name == "target":
            raise ConfigError(f"{path}.name", "'target' is the prey's namespace",
                              "any other name")
        start = _point(_required(rb, "start", path), f"{path}.start")
        check_free(start, f"{path}.start", robot_params.radius)
        for j, other in enumerate(robots):
            if math.dist(start, other.start) < 2.0 * robot_params.radius:
                raise ConfigError(f"{path}.start", f"{list(start)} overlaps robots[{j}] "
                                  f"({other.name}) at {list(other.start)}",
                                  "robots at least 2 x robot.radius apart")
        heading = _number(rb["heading"], f"{path}.heading") if "heading" in rb else None
        robots.append(RobotSpec(name, start, heading))

    seed = _number(data.get("seed", 0), "seed", SEED_BOUND, integer=True)
    max_iterations = _number(data.get("max_iterations", 200), "max_iterations",
                             MAX_ITERATIONS_BOUND, integer=True)
    sections = {name: _section(cls, data.get(name, {}), name)
                for name, cls in PARAM_SECTIONS.items() if name != "robot"}
    scenario = Scenario(workspace=workspace, target=target, robots=tuple(robots),
                        obstacles=tuple(obstacles), seed=seed, max_iterations=max_iterations,
                        robot=robot_params, strategy=_strategy(data.get("strategy",
                                                                        DEFAULT_STRATEGY),
                                                               "strategy"),
                        **sections)
    _check_cross_fields(scenario)
    return scenario


def _check_cross_fields(scenario: Scenario) -> None:
    n = len(scenario.robots)
    if scenario.robot.drive != DIFF_DRIVE:
        for i, robot in enumerate(scenario.robots):
            if robot.heading is not None:
                raise ConfigError(f"robots[{i}].heading", f"given, but robot.drive is "
                                  f"{scenario.robot.drive}: that robot has no heading",
                                  f"a heading only with robot.drive: {DIFF_DRIVE}")
    wsa = scenario.wsa
    n_prey = len(scenario.target.starts)
    needed = n_prey * scenario.capture.min_hunters
    if n < needed:
        prey = "" if n_prey == 1 else f" for each of {n_prey} prey"
        raise ConfigError("robots", f"{n} robots cannot make a capture that needs "
                          f"capture.min_hunters = {scenario.capture.min_hunters}{prey}",
                          f"at least {needed} robots")
    if wsa.antagonism > n / 2:
        default = f" ({wsa.antagonism!r} is also the default, taken when wsa.antagonism is " \
            "not given)" if wsa.antagonism == WsaParams().antagonism else ""
        raise ConfigError("wsa.antagonism", f"{wsa.antagonism!r} is out of range for N = {n} "
                          f"robots{default}", f"a number in [1, N/2] = [1, {n / 2:g}]")
    for key in ("sector_low", "sector_high"):
        value = getattr(wsa, key)
        if value > wsa.directions:
            raise ConfigError(f"wsa.{key}", f"{value!r} exceeds wsa.directions "
                              f"(ψ = {wsa.directions})",
                              f"an integer in [1, ψ] = [1, {wsa.directions}]")
    steps = scenario.timing.decision_period * scenario.timing.control_rate
    if steps < 1 or abs(steps - round(steps)) > 1e-9:
        raise ConfigError("timing.control_rate",
                          f"decision_period x control_rate = {steps:g} is not a whole "
                          "number of control steps",
                          "values whose product is a positive integer")
    world = scenario.world
    substeps = scenario.control_period / world.timestep
    if substeps < 1 or abs(substeps - round(substeps)) > 1e-9:
        raise ConfigError("world.timestep", f"{world.timestep!r} s does not divide the "
                          f"control period ({scenario.control_period:g} s) into whole steps",
                          "the control period over a positive integer")
    if scenario.sensing.yaw_noise > 0.0 and scenario.robot.drive == HOLONOMIC:
        raise ConfigError("sensing.yaw_noise", f"{scenario.sensing.yaw_noise!r} is a "
                          "heading's noise, and holonomic robots publish no heading",
                          "0 with robot.drive holonomic, or robot.drive diff_drive")
    radius = scenario.robot.radius
    if world.track >= 2.0 * radius:
        raise ConfigError("world.track", f"{world.track!r} puts the wheels outside the body "
                          f"(robot.radius {radius:g})", f"below 2 x robot.radius = "
                          f"{2 * radius:g}")
    if world.wheel_radius >= radius:
        raise ConfigError("world.wheel_radius", f"{world.wheel_radius!r} is not below "
                          f"robot.radius {radius:g}", f"below {radius:g}")


def option_name(field_name: str) -> str:
    """The option that overrides a field: ``max_iterations`` → ``--max-iterations``."""
    return "--" + field_name.replace("_", "-")


def load_with_overrides(config: str | Path | None, *, seed: int | None = None,
                        max_iterations: int | None = None, strategy: str | None = None,
                        motion: str | None = None, speed_ratio: float | None = None,
                        drive: str | None = None, sensing: Mapping[str, float] | None = None,
                        engine: str | None = None,
                        name_of: Callable[[str], str] = option_name) -> Scenario:
    """The scenario file ``config`` (``None`` or empty: the paper's) with overrides applied.

    The one way every tool and node reads its scenario. An override left ``None`` keeps
    the file's value; the others are validated as the file's would be, and an error names
    the override as ``name_of(field)`` says (a tool's option, a node's parameter).

    :raises ConfigError: the file or an override is bad.
    """
    scenario = load_scenario(config or default_scenario_path())
    if seed is not None:
        scenario = dataclasses.replace(scenario, seed=_number(
            seed, name_of("seed"), SEED_BOUND, integer=True))
    if max_iterations is not None:
        scenario = dataclasses.replace(scenario, max_iterations=_number(
            max_iterations, name_of("max_iterations"), MAX_ITERATIONS_BOUND, integer=True))
    scenario = with_hunt_overrides(scenario, strategy, motion, speed_ratio, name_of)
    if sensing:
        scenario = with_sensing(scenario, sensing, name_of)
    if engine is not None:
        scenario = with_engine(scenario, engine, name_of("engine"))
    return scenario if drive is None else with_drive(scenario, drive, name_of("drive"))


def with_engine(scenario: Scenario, engine: str, name: str = "engine") -> Scenario:
    """The scenario with ``world.engine`` set to ``engine`` (``name`` names it in errors)."""
    if engine not in ENGINES:
        raise ConfigError(name, f"{engine!r} is not a known choice", ", ".join(ENGINES))
    return dataclasses.replace(scenario, world=dataclasses.replace(scenario.world,
                                                                   engine=engine))


def with_sensing(scenario: Scenario, values: Mapping[str, float],
                 name_of: Callable[[str], str] = option_name) -> Scenario:
    """The scenario with fields of its ``sensing`` section set (``pose_noise``: ...).

    An error names the field as ``name_of`` says (``--pose-noise`` by default).
    """
    current = dataclasses.asdict(scenario.sensing)
    try:
        scenario = dataclasses.replace(scenario, sensing=_section(
            SensingParams, {**current, **values}, "sensing"))
        _check_cross_fields(scenario)
    except ConfigError as exc:
        section, _, key = exc.field_path.rpartition(".")
        if section != "sensing":
            raise
        raise ConfigError(name_of(key), exc.problem, exc.allowed) from None
    return scenario


def with_drive(scenario: Scenario, drive: str, name: str = "drive") -> Scenario:
    """The scenario with ``robot.drive`` set to ``drive`` (``name`` names it in errors)."""
    if drive not in DRIVES:
        raise ConfigError(name, f"{drive!r} is not a known choice", ", ".join(DRIVES))
    scenario = dataclasses.replace(scenario, robot=dataclasses.replace(scenario.robot,
                                                                       drive=drive))
    _check_cross_fields(scenario)
    return scenario


def with_hunt_overrides(scenario: Scenario, strategy: str | None, motion: str | None,
                        speed_ratio: float | None,
                        name_of: Callable[[str], str] = option_name) -> Scenario:
    """The scenario with another strategy and prey model (``None``: keep).

    An error names the override as ``name_of`` says: ``--strategy``, ``--prey`` (the
    motion) and ``--prey-speed-ratio`` by default.
    """
    if strategy is not None:
        scenario = dataclasses.replace(scenario, strategy=_strategy(strategy,
                                                                    name_of("strategy")))
    prey: dict[str, Any] = {}
    if motion is not None:
        prey["motion"] = motion
    if speed_ratio is not None:
        prey["speed_ratio"] = speed_ratio
    if prey:
        current = dataclasses.asdict(scenario.prey)
        try:
            params = _section(PreyParams, {**current, **prey}, "prey")
        except ConfigError as exc:
            option = name_of("prey" if exc.field_path == "prey.motion" else "prey_speed_ratio")
            raise ConfigError(option, exc.problem, exc.allowed) from None
        scenario = dataclasses.replace(scenario, prey=params)
    return scenario


TUNABLE_FIELDS: tuple[str, ...] = (
    "max_iterations", "target.max_step",
    *(f"{name}.{f.name}" for name, cls in PARAM_SECTIONS.items()
      for f in dataclasses.fields(cls)))
"""The fields :func:`with_fields` sets: every parameter, not the scene, seed or strategy."""


def field_value(scenario: Scenario, path: str) -> Any:
    """The value of a field of :data:`TUNABLE_FIELDS`, e.g. ``wsa.step_factor``."""
    value: Any = scenario
    for part in path.split("."):
        value = getattr(value, part)
    return value


def with_fields(scenario: Scenario, values: Mapping[str, Any]) -> Scenario:
    """The scenario with fields of :data:`TUNABLE_FIELDS` set, validated as a file is.

    The whole scenario goes through :func:`scenario_from_dict`, cross-field checks
    included, so a bad value raises the :class:`ConfigError` a file with it would.
    """
    data = scenario_to_dict(scenario)
    for path, value in values.items():
        if path not in TUNABLE_FIELDS:
            raise ConfigError(path, "not a tunable field", ", ".join(TUNABLE_FIELDS))
        section, _, key = path.rpartition(".")
        (data[section] if section else data)[key] = value
    return scenario_from_dict(data)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(str(path), f"cannot be read ({exc.strerror})",
                          "a readable YAML file") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(str(path), f"is not UTF-8 text (byte {exc.start} is "
                          f"0x{exc.object[exc.start]:02x}): a binary file?",
                          "a YAML file in UTF-8") from None
    return scenario_from_text(text, str(path))


def scenario_from_text(text: str, source: str) -> Scenario:
    """Parse and validate a scenario's YAML ``text`` (from ``source``, named in errors)."""
    data = load_yaml(text, source)
    allowed = (f"a YAML mapping with the keys {', '.join(REQUIRED_KEYS)}, and any of "
               + ", ".join(k for k in (*TOP_LEVEL_KEYS, *PARAM_SECTIONS)
                           if k not in REQUIRED_KEYS))
    if data is None:
        raise ConfigError(source, "is empty", allowed)
    if not isinstance(data, Mapping):
        raise ConfigError(source, f"expected a mapping, got {data!r}", allowed)
    return scenario_from_dict(data)


def config_file(name: str) -> Path:
    """The file ``config/<name>``, from the source tree or the install.

    :raises ConfigError: it is in neither.
    """
    here = Path(__file__).resolve()
    for parent in here.parents:
        for candidate in (parent / "config" / name,
                          parent / "share" / "wolfhunt_ros" / "config" / name):
            if candidate.is_file():
                return candidate
    raise ConfigError("--config", f"config/{name} was not found", "pass --config FILE")


def default_scenario_path() -> Path:
    """The paper's scenario, ``config/paper.yaml``, from the source tree or the install."""
    return config_file("paper.yaml")


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """The scenario as plain data, in the file's layout (round-trips through the loader)."""
    data = dataclasses.asdict(scenario)
    starts = [list(start) for start in scenario.target.starts]
    data["target"] = {"start": starts[0] if len(starts) == 1 else starts,
                      "max_step": scenario.target.max_step}
    data["robots"] = [{"name": r.name, "start": list(r.start),
                       **({"heading": r.heading} if r.heading is not None else {})}
                      for r in scenario.robots]
    data["obstacles"] = [{"center": list(o.center), "radius": o.radius}
                         for o in scenario.obstacles]
    return data
