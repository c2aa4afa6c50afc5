"""Random valid scenarios: nothing starts inside an obstacle or overlapping a robot."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .scenario import Obstacle, RobotSpec, Scenario, TargetSpec, Workspace, WsaParams

MAX_TRIES = 10_000


def random_scenario(
    seed: int,
    n_robots: int | tuple[int, int],
    n_obstacles: int | tuple[int, int],
    size: float = 20.0,
    obstacle_radius: tuple[float, float] = (0.5, 1.0),
    base: Scenario | None = None,
    n_prey: int = 1,
) -> Scenario:
    """A ``size`` x ``size`` scenario with random obstacles, robots and prey starts.

    ``n_obstacles`` and ``n_robots`` are counts, or ranges ``(low, high)`` (inclusive)
    the counts are drawn from first, the obstacles' before the robots'. Obstacles do not
    overlap each other (their surfaces are at least one robot diameter apart); every start
    keeps at least a body's clearance from every obstacle and every other start. Parameters
    other than the scene come from ``base`` (default: the defaults), with
    ``wsa.antagonism`` clamped into ``[1, N/2]``. The scene depends only on ``seed`` and
    the arguments.
    """
    rng = np.random.default_rng(seed)
    defaults = base or Scenario(Workspace(0, 1, 0, 1), TargetSpec(((0.5, 0.5),)), (), ())
    if not isinstance(n_obstacles, int):
        n_obstacles = int(rng.integers(n_obstacles[0], n_obstacles[1] + 1))
    if not isinstance(n_robots, int):
        n_robots = int(rng.integers(n_robots[0], n_robots[1] + 1))
    body = defaults.robot.radius
    workspace = Workspace(0.0, size, 0.0, size)

    def draw_point(margin: float) -> tuple[float, float]:
        x, y = rng.uniform(margin, size - margin, 2).tolist()
        return (x, y)

    obstacles: list[Obstacle] = []
    tries = 0
    while len(obstacles) < n_obstacles:
        tries += 1
        if tries > MAX_TRIES:
            raise ValueError(f"could not place {n_obstacles} obstacles in {size} x {size}")
        radius = float(rng.uniform(*obstacle_radius))
        centre = draw_point(radius)
        if all(math.dist(centre, o.center) > radius + o.radius + 4.0 * body
               for o in obstacles):
            obstacles.append(Obstacle(centre, radius))

    def free(point: tuple[float, float], others: list[tuple[float, float]]) -> bool:
        return all(math.dist(point, o.center) > o.radius + 2.0 * body for o in obstacles) \
            and all(math.dist(point, q) > 4.0 * body for q in others)

    points: list[tuple[float, float]] = []
    tries = 0
    while len(points) < n_robots + n_prey:
        tries += 1
        if tries > MAX_TRIES:
            raise ValueError(f"could not place {n_robots} robots in {size} x {size}")
        candidate = draw_point(2.0 * body)
        if free(candidate, points):
            points.append(candidate)
    antagonism = min(max(defaults.wsa.antagonism, 1.0), n_robots / 2)
    wsa = WsaParams(**{**defaults.wsa.__dict__, "antagonism": antagonism})
    # Every parameter section (and the strategy, the iteration limit) is the base's.
    return dataclasses.replace(
        defaults,
        workspace=workspace,
        target=TargetSpec(tuple(points[:n_prey]), defaults.target.max_step),
        robots=tuple(RobotSpec(f"robot_{i + 1}", p)
                     for i, p in enumerate(points[n_prey:])),
        obstacles=tuple(obstacles),
        seed=seed,
        wsa=wsa,
    )


def crowd_scene(n_robots: int, n_obstacles: int, seed: int = 1,
                base: Scenario | None = None) -> Scenario:
    """The core benchmark's scene for ``n_robots``: the workspace grows with the crowd.

    A :func:`random_scenario` of side ``20 x max(1, sqrt(n_robots / 8))`` with obstacles of
    radius 0.3-0.6 (``scripts/bench/bench_core.py``, ``scripts/stress/crowd_stress.py``).
    """
    size = 20.0 * max(1.0, (n_robots / 8) ** 0.5)
    return random_scenario(seed, n_robots, n_obstacles, size=size, obstacle_radius=(0.3, 0.6),
                           base=base)
