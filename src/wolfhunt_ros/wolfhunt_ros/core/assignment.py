"""Which hunter takes which slot, and how a hunter reaches its slot in one period.

:func:`bottleneck_assignment` gives the robots the slots so that the longest travel is
shortest; :func:`attraction_travel` is how far eq. 11's attraction carries a robot in some
control steps, and :func:`lead_target` the virtual target that brings it to a goal within
one decision period. The ``encircle`` strategy's planner (:mod:`~wolfhunt_ros.core.encircle`)
uses them.
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from .scenario import Scenario
from .types import Array, Point

FULL_ASSIGNMENT_MAX = 7
"""Packs up to this size try every assignment; larger ones keep the hunters' cyclic order."""


def polar(centre: Point, radius: float, angle: float) -> Point:
    """The point ``radius`` from ``centre`` on bearing ``angle``."""
    return (centre[0] + radius * math.cos(angle), centre[1] + radius * math.sin(angle))


@lru_cache(maxsize=32)
def _permutations(n: int, k: int) -> NDArray[np.int64]:
    return np.array(list(itertools.permutations(range(n), k)), dtype=np.int64).reshape(-1, k)


def bottleneck_assignment(cost: Array) -> tuple[int, ...]:
    """The assignment ``robot i -> slot p[i]`` with the smallest largest cost.

    Ties go to the smallest sum of squared costs, then to the first permutation in
    lexicographic order. Up to :data:`FULL_ASSIGNMENT_MAX` robots every permutation is
    tried; beyond, only the cyclic shifts of the order in which ``cost``'s rows and
    columns are given (the caller orders both by bearing, so paths do not cross).
    """
    n = cost.shape[0]
    if n <= FULL_ASSIGNMENT_MAX:
        perms = _permutations(n, n)
    else:
        perms = (np.arange(n)[None, :] + np.arange(n)[:, None]) % n
    costs = cost[np.arange(n)[None, :], perms]
    order = np.lexsort(((costs * costs).sum(axis=1), costs.max(axis=1)))
    return tuple(int(k) for k in perms[order[0]])


def attraction_travel(distance: float, attraction: float, max_speed: float, dt: float,
                      steps: int) -> float:
    """How far ``steps`` control steps of eq. 11's attraction carry a robot.

    Toward a virtual target ``distance`` away, each step covers ``min(v_max, ξ·d)·dt``
    (eq. 11's ``ξ·d``, saturated), ``d`` the remaining distance; no repulsion.
    """
    remaining = distance
    top, pull = max_speed * dt, attraction * dt
    for _ in range(steps):
        step = pull * remaining
        remaining -= step if step < top else top
    return distance - remaining


def lead_target(position: Point, goal: Point, scenario: Scenario) -> Point:
    """The virtual target that brings a robot from ``position`` to ``goal`` in one period.

    On the line from ``position`` through ``goal``, at the distance whose
    :func:`attraction_travel` over one decision period is the distance to ``goal``
    (bisection); if ``goal`` is beyond one period's reach, far enough that the robot
    runs at top speed the whole period.
    """
    s = scenario
    dx, dy = goal[0] - position[0], goal[1] - position[1]
    distance = math.hypot(dx, dy)
    if distance == 0.0:
        return goal
    args = (s.apf.attraction, s.robot.max_speed, s.control_period, s.steps_per_iteration)
    reach = s.robot.max_speed * s.timing.decision_period
    saturated = s.robot.max_speed / s.apf.attraction + reach  # the whole period at v_max
    if distance >= attraction_travel(saturated, *args):
        lead = max(distance, saturated)
    else:
        low, high = distance, saturated
        for _ in range(60):
            mid = 0.5 * (low + high)
            if attraction_travel(mid, *args) < distance:
                low = mid
            else:
                high = mid
        lead = high
    return (position[0] + dx * lead / distance, position[1] + dy * lead / distance)
