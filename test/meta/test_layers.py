"""The core's import graph: acyclic, layered bottom to top, and free of ROS.

Every import is counted, at module level, under ``TYPE_CHECKING`` or inside a function.
"""

from __future__ import annotations

import ast
import graphlib
import sys
from pathlib import Path

import pytest

import wolfhunt_ros.core

CORE = Path(wolfhunt_ros.core.__file__).resolve().parent
PACKAGE = "wolfhunt_ros.core"

LAYERS = [
    "types",
    "schema",
    "strategy",
    "config",
    "geometry",
    "rng",
    "io",
    "apf",
    "drive",
    "wsa",
    "packs",
    "pacing",
    "voronoi",
    "encircle",
    "world",
    "hunter",
    "coordinator",
    "trace",
    "summary",
    "engine",
    "generate",
]
"""The core's modules from the bottom up: each may import only those listed before it."""

OUTSIDE_ALLOWED = {"numpy", "yaml"}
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
