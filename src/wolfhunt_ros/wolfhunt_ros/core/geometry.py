"""Plane geometry the core's modules share: angles, bearings around a point, obstacles.

Scalar ``math`` (and, for the obstacle rows, NumPy), so every process computes the same
bits. No equation of the paper lives here: these are the helpers the capture rule
(:func:`~wolfhunt_ros.core.world.check_capture`), the ``encircle`` ring
(:mod:`~wolfhunt_ros.core.encircle`), ``hull`` (:mod:`~wolfhunt_ros.core.hull`), the prey
models, the APF's obstacle rows and the experiments' wall measures build on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .scenario import Obstacle, Workspace
from .types import Array, Point


def wrap(angle: float) -> float:
    """The angle in ``(-π, π]``."""
    return math.atan2(math.sin(angle), math.cos(angle))


def widest_gap(centre: Point, positions: Array | Sequence[Sequence[float]],
               ) -> tuple[float, float]:
    """The widest angular gap between the robots (rows x, y) seen from ``centre``.

    Returns the gap and the bearing of its middle, in ``(-π, π]``. The robots are inside
    the hull around ``centre`` exactly when the gap is below π
    (:func:`~wolfhunt_ros.core.world.check_capture`).
    """
    angles = sorted(math.atan2(float(p[1]) - centre[1], float(p[0]) - centre[0])
                    for p in positions)
    best, middle = -1.0, 0.0
    for k, a in enumerate(angles):
        b = angles[k + 1] if k + 1 < len(angles) else angles[0] + 2.0 * math.pi
        if b - a > best:
            best, middle = b - a, a + 0.5 * (b - a)
    return best, wrap(middle)


def wall_distance(point: Point, workspace: Workspace) -> float:
    """The distance from ``point`` to the nearest wall of ``workspace``."""
    return min(point[0] - workspace.x_min, workspace.x_max - point[0],
               point[1] - workspace.y_min, workspace.y_max - point[1])


def flush(point: Point, workspace: Workspace, body: float) -> bool:
    """Whether a prey at ``point`` is *flush on a wall*: nearer one than ``body``.

    ``body`` is the robots' radius. Their centres keep that far from the walls, so the hull
    of any robots lies that far inside: a prey there is never strictly inside it.
    """
    return wall_distance(point, workspace) < body


def in_obstacle(point: Point, obstacles: Sequence[Obstacle]) -> bool:
    """Whether ``point`` lies inside (or on) an obstacle."""
    return any(math.dist(point, o.center) <= o.radius for o in obstacles)


def obstacle_array(obstacles: Sequence[Obstacle]) -> Array:
    """Obstacles as rows ``(x, y, radius)``."""
    rows = [(o.center[0], o.center[1], o.radius) for o in obstacles]
    return np.array(rows, dtype=np.float64).reshape(len(rows), 3)
