"""The whole node graph in one process: a world, a coordinator and one hunter per robot.

For tests and benchmarks; ``scripts/run_demo.sh`` runs the same nodes as separate
processes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.parameter import Parameter

from ..core.config import load_scenario
from ..graph.topics import brain_params, hunter_remaps
from .coordinator import CoordinatorNode
from .hunter import HunterNode
from .world import WorldNode


def _overrides(values: Mapping[str, Any]) -> list[Parameter]:
    return [Parameter(name, value=value) for name, value in values.items()]


@dataclass
class Graph:
    """The nodes of one hunt."""

    world: WorldNode
    coordinator: CoordinatorNode
    hunters: list[HunterNode]

    @property
    def nodes(self) -> list[Any]:
        """Every node, world first."""
        return [self.world, self.coordinator, *self.hunters]

    def add_to(self, executor: Executor) -> None:
        """Add every node to ``executor``."""
        for node in self.nodes:
            executor.add_node(node)

    def destroy(self) -> None:
        """Destroy every node (the world last, so it sees the others go)."""
        for node in reversed(self.nodes):
            node.destroy_node()


def build_graph(context: Context, config: str, seed: int = -1,
                world_params: Mapping[str, Any] | None = None,
                robots: list[str] | None = None) -> Graph:
    """Create the nodes of a hunt on ``context`` (hunters for ``robots``, default all).

    The hunters and the coordinator run in the world's ``mode`` (default lockstep).
    """
    common = {"config": config, "seed": seed}
    names = robots if robots is not None else list(load_scenario(config).robot_names)
    world_params = {**common, "mode": "lockstep", **(world_params or {})}
    lockstep = world_params["mode"] == "lockstep"
    brains = {**common, **brain_params(lockstep)}
    world = WorldNode(context=context, parameter_overrides=_overrides(world_params))
    coordinator = CoordinatorNode(context=context, parameter_overrides=_overrides(brains))
    remaps = hunter_remaps(lockstep)
    hunters = [HunterNode(context=context, namespace=name, parameter_overrides=_overrides(
        brains), cli_args=["--ros-args", *(a for r in remaps for a in ("-r", r))] if remaps
        else None) for name in names]
    return Graph(world, coordinator, hunters)
