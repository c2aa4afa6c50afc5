"""The package's import rules: the core layered and free of ROS, and the rooms by role.

Every import is counted, at module level, under ``TYPE_CHECKING`` or inside a function.
The core's modules import one another only from the bottom up (:data:`LAYERS`). Across the
package (:data:`ROOM_RULES`): ``core/`` and ``study/`` import no ROS, not even through
another room; ``graph/`` (the ROS contract) imports nothing of ``nodes/``, ``tools/``,
``launch/`` or ``study/``; nothing outside ``launch/`` imports it; and the import graph of
the whole package has no cycle.
"""

from __future__ import annotations

import ast
import functools
import graphlib
import sys
from pathlib import Path

import pytest

import wolfhunt_ros
import wolfhunt_ros.core

CORE = Path(wolfhunt_ros.core.__file__).resolve().parent
ROOT = CORE.parent
PACKAGE = "wolfhunt_ros.core"
ROOMS = ("core", "graph", "nodes", "launch", "tools", "study")
"""The package's subpackages; every module but ``__init__`` and ``cli`` is in one."""
TOP_LEVEL = {"__init__", "cli"}

LAYERS = [
    "types",
    "schema",
    "yamldoc",
    "strategy",
    "fidelity",
    "scenario",
    "config",
    "geometry",
    "rng",
    "io",
    "apf",
    "drive",
    "sensing",
    "wsa",
    "packs",
    "pacing",
    "pacers",
    "voronoi",
    "assignment",
    "encircle",
    "hull",
    "prey",
    "physics",
    "world",
    "hunter",
    "coordinator",
    "trust",
    "trace",
    "summary",
    "engine",
    "generate",
]
"""The core's modules from the bottom up: each may import only those listed before it."""

OUTSIDE_ALLOWED = {"numpy", "yaml", "mujoco"}
"""What the core may import beyond itself and the standard library."""


def imports_of(source: str) -> tuple[set[str], set[str]]:
    """The core modules and the other top-level modules a core module's source imports."""
    core: set[str] = set()
    outside: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith(PACKAGE + "."):
                    core.add(alias.name.split(".")[2])
                else:
                    outside.add(alias.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level == 1:  # from .x import y, from . import x
                core.update([module.split(".")[0]] if module
                            else [alias.name for alias in node.names])
            elif node.level > 1:
                outside.add("." * node.level + module)  # above the core
            elif module == PACKAGE:
                core.update(alias.name for alias in node.names)
            elif module.startswith(PACKAGE + "."):
                core.add(module.split(".")[2])
            else:
                outside.add(module.split(".")[0])
    return core, outside


def graph() -> dict[str, set[str]]:
    """Each core module and the core modules it imports."""
    return {path.stem: imports_of(path.read_text(encoding="utf-8"))[0]
            for path in sorted(CORE.glob("*.py")) if path.stem != "__init__"}


def test_every_core_module_has_a_layer():
    assert sorted(graph()) == sorted(LAYERS)
    assert len(set(LAYERS)) == len(LAYERS)


def test_the_import_graph_is_acyclic():
    graphlib.TopologicalSorter(graph()).prepare()  # raises CycleError on a cycle


@pytest.mark.parametrize("module", LAYERS)
def test_a_module_imports_only_from_below(module):
    below = set(LAYERS[:LAYERS.index(module)])
    assert graph()[module] <= below, f"{module} imports {sorted(graph()[module] - below)}"


@pytest.mark.parametrize("path", sorted(CORE.glob("*.py")), ids=lambda p: p.stem)
def test_the_core_imports_only_the_stdlib_numpy_and_yaml(path):
    outside = imports_of(path.read_text(encoding="utf-8"))[1]
    foreign = {m for m in outside if m not in sys.stdlib_module_names | OUTSIDE_ALLOWED}
    assert not foreign, f"{path.name} imports {sorted(foreign)}"


def test_every_kind_of_import_is_seen():
    source = """
from __future__ import annotations
import math, rclpy.node
from typing import TYPE_CHECKING
from . import apf
from .wsa import Role
from wolfhunt_ros.core.world import World
from ..topics import prey_topic
if TYPE_CHECKING:
    from .encircle import Ring
def late():
    from .engine import run
    import wolfhunt_ros.core.hunter
"""
    core, outside = imports_of(source)
    assert core == {"apf", "wsa", "world", "encircle", "engine", "hunter"}
    assert outside == {"__future__", "math", "rclpy", "typing", "..topics"}
    with pytest.raises(graphlib.CycleError):
        graphlib.TopologicalSorter({"wsa": {"encircle"}, "encircle": {"wsa"}}).prepare()


# -- the rooms ----------------------------------------------------------------------------

ROS = {"rclpy", "rcl_interfaces", "rosidl_runtime_py", "rosbags", "builtin_interfaces",
       "geometry_msgs", "nav_msgs", "std_msgs", "visualization_msgs", "rosgraph_msgs",
       "wolfhunt_msgs", "foxglove", "foxglove_sdk"}
"""What counts as ROS (or a ROS bag or viewer library) for the rule on ``core/`` and ``study/``."""

ROOM_RULES: dict[str, set[str]] = {
    "core": {"graph", "nodes", "launch", "tools", "study", "cli"},
    "study": {"graph", "nodes", "launch", "tools"},
    "graph": {"nodes", "launch", "tools", "study", "cli"},
    "nodes": {"launch", "tools", "study"},
    "tools": {"launch"},
    "cli": {"graph", "nodes", "launch", "tools", "study"},
}
"""The rooms each room may not import: what stays apart, and the one-way street to launch/."""


def module_name(path: Path) -> str:
    """``graph.topics`` for ``wolfhunt_ros/graph/topics.py``; a package by its folder."""
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_imports(path: Path) -> tuple[set[str], set[str]]:
    """The package modules (dotted, below ``wolfhunt_ros``) and top-level others imported."""
    name = module_name(path)
    is_package = path.stem == "__init__"
    here = name.split(".") if is_package else name.split(".")[:-1]
    inside: set[str] = set()
    outside: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("wolfhunt_ros."):
                    inside.add(alias.name.removeprefix("wolfhunt_ros."))
                else:
                    outside.add(alias.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - node.level + 1] if node.level > 1 else here
                module = ".".join([*base, *([node.module] if node.module else [])])
            elif (node.module or "").startswith("wolfhunt_ros"):
                module = (node.module or "").removeprefix("wolfhunt_ros").lstrip(".")
            else:
                outside.add((node.module or "").split(".")[0])
                continue
            inside.add(module)
            inside.update(f"{module}.{a.name}".lstrip(".") for a in node.names
                          if resolve(f"{module}.{a.name}".lstrip(".")))
    return {m for m in (resolve(i) for i in inside) if m and m != name}, outside


def resolve(dotted: str) -> str | None:
    """The package module a dotted name is, or ``None`` (an attribute, not a module)."""
    path = ROOT.joinpath(*dotted.split("."))
    if path.with_suffix(".py").is_file() or (path / "__init__.py").is_file():
        return dotted
    return None


@functools.cache
def package_graph() -> dict[str, tuple[set[str], set[str]]]:
    """Each module of the package: the package modules and the top-level others it imports."""
    return {module_name(p): package_imports(p) for p in sorted(ROOT.rglob("*.py"))
            if "__pycache__" not in p.parts}


def room_of(module: str) -> str:
    """The room a module is in: its subpackage, or its own name at the top."""
    return module.split(".")[0]


def test_every_module_is_in_a_room_but_init_and_cli():
    loose = {p.stem for p in ROOT.glob("*.py")} - TOP_LEVEL
    assert not loose, f"modules outside the rooms: {sorted(loose)}"
    assert {p.name for p in ROOT.iterdir() if (p / "__init__.py").is_file()} == set(ROOMS)


@pytest.mark.parametrize("room", ROOMS)
def test_each_room_says_what_it_is_and_what_it_may_import(room):
    docstring = ast.get_docstring(ast.parse((ROOT / room / "__init__.py").read_text()))
    assert docstring and len(docstring.split()) >= 30, f"{room}/__init__.py: no paragraph"
    assert "import" in docstring, f"{room}/__init__.py does not say what it may import"


def test_the_package_import_graph_is_acyclic():
    graphlib.TopologicalSorter(
        {name: inside for name, (inside, _) in package_graph().items()}).prepare()


@pytest.mark.parametrize("room", sorted(ROOM_RULES))
def test_a_room_imports_no_room_it_must_not(room):
    graph = package_graph()
    wrong = {f"{name} imports {other}" for name, (inside, _) in graph.items()
             if room_of(name) == room for other in inside
             if room_of(other) in ROOM_RULES[room]}
    assert not wrong, sorted(wrong)


def test_nothing_outside_launch_imports_it():
    wrong = {f"{name} imports {other}" for name, (inside, _) in package_graph().items()
             if room_of(name) != "launch" for other in inside if room_of(other) == "launch"}
    assert not wrong, sorted(wrong)


@pytest.mark.parametrize("room", ["core", "study"])
def test_core_and_study_reach_no_ros_even_through_other_modules(room):
    graph = package_graph()
    for name in [n for n in graph if room_of(n) == room]:
        seen, todo = set(), [name]
        while todo:
            current = todo.pop()
            if current in seen:
                continue
            seen.add(current)
            inside, outside = graph[current]
            assert not outside & ROS, f"{name} reaches {sorted(outside & ROS)} via {current}"
            todo.extend(inside)


def test_the_room_rules_see_relative_and_absolute_imports(tmp_path):
    assert package_imports(ROOT / "graph" / "markers.py")[0] >= {"graph.convert", "core.wsa"}
    assert "graph.topics" in package_imports(ROOT / "nodes" / "world.py")[0]
    assert "rclpy" in package_imports(ROOT / "nodes" / "world.py")[1]


MAX_LINES = 500
"""The longest a module of the package may be: one job each."""


@pytest.mark.parametrize("path", sorted(ROOT.rglob("*.py")), ids=lambda p: module_name(p))
def test_no_module_is_over_500_lines(path):
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_LINES, f"{module_name(path)}: {lines} lines; split it by its jobs"
