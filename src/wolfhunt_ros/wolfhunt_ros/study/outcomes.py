"""What the runs came to: each failure's kind, and each group's capture rate and median.

:func:`failure_kind` says why a run failed (uncaptured against a wall, a contact, ...),
:func:`aggregate` gathers each ``(set, strategy)`` group's runs into its capture rate with
its Wilson interval (:func:`wilson`), its median capture iteration with a distribution-free
interval (:func:`median_interval`) and its safety figures.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..core.geometry import in_obstacle
from ..core.scenario import Scenario
from ..core.trace import TraceLine, read_trace
from ..core.world import check_wall_capture
from .runs import RunRow

FAILURES = ("corner", "wall", "obstacle", "stalemate")
"""The kinds of failure, in the order :func:`failure_kind` tries them."""


def failure_kind(target: tuple[float, float], scenario: Scenario) -> str:
    """Where an uncaptured prey ended: one of :data:`FAILURES`.

    ``corner``: within the capture radius of two walls; ``wall``: of one; ``obstacle``: an
    obstacle's surface within a robot's diameter of it (no hunter fits between); otherwise
    ``stalemate`` (in the open, and not encircled).
    """
    ws, radius = scenario.workspace, scenario.capture.radius
    walls = sorted((target[0] - ws.x_min, ws.x_max - target[0], target[1] - ws.y_min,
                    ws.y_max - target[1]))
    if walls[1] < radius:
        return "corner"
    if walls[0] < radius:
        return "wall"
    grown = [dataclasses.replace(o, radius=o.radius + 2.0 * scenario.robot.radius)
             for o in scenario.obstacles]
    return "obstacle" if in_obstacle(target, grown) else "stalemate"


def wall_capture_iteration(trace: Sequence[TraceLine], scenario: Scenario) -> int | None:
    """The first decision state at which the walls rule captures the prey (one prey).

    :func:`~wolfhunt_ros.core.world.check_wall_capture` on each line of the trace. A run
    that stopped at that state would be this run up to there (no strategy looks at the
    capture rule), so this is the capture iteration under that rule, beside the paper's.
    """
    capture = scenario.capture
    for record in read_trace(trace, scenario):
        if check_wall_capture(record.target, record.positions(), capture.radius,
                              capture.min_hunters, scenario.workspace):
            return record.iteration
    return None


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a proportion ``successes / n``."""
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # Rounding may put an end a hair past p (p = 0 or 1): keep p inside, in [0, 1].
    return (max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half)))


def median_interval(values: Sequence[float]) -> tuple[float, float] | None:
    """A distribution-free interval of at least 95% for the median of ``values``.

    The order statistics ``x_(k)`` and ``x_(n+1-k)`` (1-based, ascending) with the largest
    ``k`` such that ``2 P(B <= k - 1) <= 0.05``, ``B ~ Binomial(n, 1/2)``: the median lies
    between them with probability ``1 - 2 P(B <= k - 1)``. ``None`` when even the extremes
    cover less (``n < 6``).
    """
    n = len(values)
    ordered = sorted(values)
    k, term, below = 0, 1, 0  # term = C(n, k); below = sum of C(n, i) for i < k
    while k < n and 40 * (below + term) <= 2 ** n:  # 2 (below + term) / 2^n <= 0.05
        below += term
        term = term * (n - k) // (k + 1)
        k += 1
    return (ordered[k - 1], ordered[n - k]) if k else None


def aggregate(rows: Sequence[RunRow]) -> dict[str, Any]:
    """The statistics of a group of runs.

    ``failures`` counts the uncaptured runs by :func:`failure_kind`, ``flush_failures``
    those whose prey ended flush on a wall (:func:`~wolfhunt_ros.core.geometry.flush`);
    the ``wall_rule_*`` fields are the capture under the walls rule
    (:func:`wall_capture_iteration`).
    """
    n = len(rows)
    captured = [r for r in rows if r.captured]
    iterations = np.array([r.capture_iteration for r in captured], dtype=float)
    clearances = [r.min_obstacle_clearance for r in rows if r.min_obstacle_clearance is not None]
    separations = [r.min_robot_separation for r in rows if r.min_robot_separation is not None]
    low, high = wilson(len(captured), n)
    median_ci = median_interval(iterations.tolist())
    failed = [r for r in rows if r.failure is not None]
    walled = [r.wall_capture_iteration for r in rows if r.wall_capture_iteration is not None]
    wall_iterations = np.array(walled, dtype=float)
    return {
        "runs": n,
        "captured": len(captured),
        "capture_rate": len(captured) / n,
        "capture_rate_ci95": [low, high],
        "capture_iteration_median": float(np.median(iterations)) if captured else None,
        "capture_iteration_median_ci95": list(median_ci) if median_ci else None,
        "capture_iteration_p90": float(np.percentile(iterations, 90)) if captured else None,
        "mean_iterations": float(np.mean([r.iterations for r in rows])),
        "collisions": sum(r.collisions for r in rows),
        "runs_with_collisions": sum(r.collisions > 0 for r in rows),
        "min_obstacle_clearance": min(clearances) if clearances else None,
        "min_robot_separation": min(separations) if separations else None,
        "mean_path_length": float(np.mean([r.mean_path_length for r in rows])),
        "failures": {kind: sum(r.failure == kind for r in failed) for kind in FAILURES},
        "flush_failures": sum(bool(r.flush) for r in failed),
        "wall_rule_captured": len(walled),
        "wall_rule_rate_ci95": list(wilson(len(walled), n)),
        "wall_rule_median": float(np.median(wall_iterations)) if walled else None,
    }
