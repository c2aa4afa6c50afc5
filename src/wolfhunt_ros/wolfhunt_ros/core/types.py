"""The plain types the core shares: points, arrays of rows, and the ``encircle`` ring.

:class:`Ring` and :class:`Slot` are what the ``encircle`` planner
(:class:`~wolfhunt_ros.core.encircle.RingPlanner`) makes each iteration and the roles carry
(:attr:`~wolfhunt_ros.core.wsa.RoleState.ring`); they hold no logic.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Point = tuple[float, float]
"""A planar position ``(x, y)`` in workspace units."""

Array = NDArray[np.float64]
"""Rows of values, e.g. positions of shape ``(n, 2)``."""


@dataclass(frozen=True)
class Slot:
    """A hunter's slot: its index (0 covers the escape bearing), angle and point.

    ``angle`` is the slot's bearing from the ring's centre (rad, map frame); ``point`` is
    where the hunter is sent this iteration: the slot, or on the way to it (around the
    ring, around an obstacle).
    """

    index: int
    angle: float
    point: Point


@dataclass(frozen=True)
class Ring:
    """One iteration's ring: centre, radius, escape bearing (rad) and each hunter's slot."""

    centre: Point
    radius: float
    escape: float
    slots: Mapping[str, Slot]
