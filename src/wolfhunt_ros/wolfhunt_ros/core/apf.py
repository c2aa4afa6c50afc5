"""The artificial potential field toward a virtual target (paper section 3.2, eqs. 9-19).

The functions take rows of robots at once (NumPy arrays of shape ``(n, 2)``) and compute
each row alone. Each row's sums are accumulated one source at a time in a fixed order
(obstacle 0, 1, ..., then robot 0, 1, ..., from 0.0), so a hunter process computing its own
row gets, bit for bit, the value the headless simulator computes for all robots together.

The pairs of rows and sources are worked through in plain Python floats when there are
few of them (:data:`PYTHON_PAIRS`; a hunt has a handful of robots and obstacles, for which
a NumPy call costs more than its arithmetic), and as ``(rows, sources)`` arrays when there
are many. The two give the same bits: element-wise IEEE operations in the same order, and
running sums (``np.add.accumulate``), never NumPy reductions whose rounding can change
with the array's shape (``np.sum`` adds pairwise).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .scenario import ApfParams
from .types import Array

Rows = Sequence[Sequence[float]]
"""Rows of floats: ``(x, y)`` positions, or ``(x, y, radius)`` obstacles."""


def attractive_force(positions: Array, virtual_targets: Array, attraction: float) -> Array:
    """Eqs. 9-11: ``F_att = -∇(½ ξ ‖q - q_vt‖²) = -ξ (q - q_vt)``.

    ``q_vt`` is the robot's virtual target (eq. 17.a-c replaces the target with it).
    """
    result: Array = -attraction * (positions - virtual_targets)
    return result


def repulsion_magnitude(distance: float, influence: float, gain: float) -> float:
    """Magnitude of eqs. 15-16/19: ``K_rep (1/d - 1/ρ) / d²`` for ``d < ρ``, else 0.

    It is the gradient norm of eqs. 13-14, ``U_rep = ½ K_rep (1/d - 1/ρ)²`` (the comma
    printed in the paper is a minus, the square was lost). ``d`` is clamped to a tiny
    positive value so that contact gives a huge but finite push.
    """
    if not distance < influence:
        return 0.0
    d = distance if distance > 1e-9 else 1e-9
    return gain * (1.0 / d - 1.0 / influence) / (d * d)


def _row_field(x: float, y: float, me: int, robots: Rows, obstacles: Rows,
               params: ApfParams, robot_radius: float, with_force: bool,
               ) -> tuple[float, float, float, float]:
    """One row's repulsion (eqs. 15-16/19, ``(0, 0)`` unless ``with_force``) and clearances.

    The repulsion sums the obstacles' terms, then the other robots' (robot ``me`` is the
    row itself and is skipped). The direction of a term is ``(q - c)/‖q - c‖``; a robot
    exactly on an obstacle's centre is pushed along +x, two coincident robots apart along
    ±x by their index order. The clearances are the smallest positive body-to-surface
    distance to an obstacle and body-to-body gap to another robot (``inf`` if none: pairs
    in contact are left out).
    """
    fx = fy = 0.0
    clearance = gap = math.inf
    gain = params.repulsion
    obstacle_influence, robot_influence = params.obstacle_influence, params.robot_influence
    sqrt = math.sqrt
    for ox, oy, radius in obstacles:
        dx = x - ox
        dy = y - oy
        centre = sqrt(dx * dx + dy * dy)
        surface = centre - radius - robot_radius
        if 0.0 < surface < clearance:
            clearance = surface
        if with_force:
            distance = centre - (radius + robot_radius)
            if distance < obstacle_influence:
                push = repulsion_magnitude(distance, obstacle_influence, gain)
                fx += push * (dx / centre if centre > 0.0 else 1.0)
                fy += push * (dy / centre if centre > 0.0 else 0.0)
    body = 2.0 * robot_radius
    for k, (rx, ry) in enumerate(robots):
        if k == me:
            continue
        dx = x - rx
        dy = y - ry
        centre = sqrt(dx * dx + dy * dy)
        between = centre - body
        if 0.0 < between < gap:
            gap = between
        if with_force and between < robot_influence:
            push = repulsion_magnitude(between, robot_influence, gain)
            if centre > 0.0:
                fx += push * (dx / centre)
                fy += push * (dy / centre)
            else:
                fx += push * (1.0 if me > k else -1.0)
    return fx, fy, clearance, gap


def _magnitudes(distance: Array, influence: float, gain: float) -> Array:
    """:func:`repulsion_magnitude` of each element of ``distance``."""
    d = np.maximum(distance, 1e-9)
    magnitude: Array = np.where(distance < influence,
                                gain * (1.0 / d - 1.0 / influence) / (d * d), 0.0)
    return magnitude


def _offsets(positions: Array, centres: Array) -> tuple[Array, Array, Array]:
    """Offsets ``q - c`` (x and y) and centre distances, shape ``(robots, sources)``."""
    dx: Array = positions[:, 0, None] - centres[None, :, 0]
    dy: Array = positions[:, 1, None] - centres[None, :, 1]
    return dx, dy, np.sqrt(dx * dx + dy * dy)


def _terms(terms: Array, offsets: tuple[Array, Array, Array], surface_offset: Array,
           influence: float, gain: float, skip: NDArray[np.int64] | None) -> None:
    """Write each source's repulsion into ``terms[:, j, :]`` (:func:`_row_field`'s rule)."""
    dx, dy, centre_distance = offsets
    magnitude = _magnitudes(centre_distance - surface_offset[None, :], influence, gain)
    fallback: float | Array = 1.0
    if skip is not None:
        source = np.arange(centre_distance.shape[1])
        magnitude = np.where(skip[:, None] == source[None, :], 0.0, magnitude)
        fallback = np.where(skip[:, None] > source[None, :], 1.0, -1.0)
    apart = centre_distance > 0.0
    safe = np.where(apart, centre_distance, 1.0)
    terms[:, :, 0] = magnitude * np.where(apart, dx / safe, fallback)
    terms[:, :, 1] = magnitude * np.where(apart, dy / safe, 0.0)


def _nearest_clear(gaps: Array) -> Array:
    """Per row, the smallest positive gap (``inf`` if none)."""
    nearest: Array = np.min(np.where(gaps > 0.0, gaps, np.inf), axis=1, initial=np.inf)
    return nearest


def _array_field(positions: Array, self_indices: NDArray[np.int64], robot_positions: Array,
                 obstacles: Array, params: ApfParams, robot_radius: float,
                 with_force: bool) -> list[tuple[float, float, float, float]]:
    """:func:`_row_field` of every row, as ``(rows, sources)`` arrays."""
    obstacle_offsets = _offsets(positions, obstacles[:, :2])
    robot_offsets = _offsets(positions, robot_positions)
    clearance = _nearest_clear(obstacle_offsets[2] - obstacles[None, :, 2] - robot_radius)
    others = np.arange(robot_positions.shape[0])[None, :] != self_indices[:, None]
    gap = _nearest_clear(np.where(others, robot_offsets[2] - 2.0 * robot_radius, np.inf))
    n_obstacles = obstacles.shape[0]
    # Column 0 is the zero the sum starts from, then obstacles 0, 1, ..., then robots 0,
    # 1, ...; the running sum along the columns adds them one at a time, in that order.
    terms = np.zeros((positions.shape[0], 1 + n_obstacles + robot_positions.shape[0], 2))
    if with_force:
        _terms(terms[:, 1:1 + n_obstacles], obstacle_offsets, obstacles[:, 2] + robot_radius,
               params.obstacle_influence, params.repulsion, None)
        _terms(terms[:, 1 + n_obstacles:], robot_offsets,
               np.full(robot_positions.shape[0], 2.0 * robot_radius), params.robot_influence,
               params.repulsion, self_indices)
    force = np.add.accumulate(terms, axis=1)[:, -1, :]
    return list(zip(force[:, 0].tolist(), force[:, 1].tolist(), clearance.tolist(),
                    gap.tolist(), strict=True))


PYTHON_PAIRS = 256
"""Up to this many (row, source) pairs, :func:`_rows` works in plain Python floats."""


def _rows(positions: Array, self_indices: NDArray[np.int64], robot_positions: Array,
          obstacles: Array, params: ApfParams, robot_radius: float, with_force: bool,
          ) -> list[tuple[float, float, float, float]]:
    """:func:`_row_field` of every row: in Python for few pairs, else as arrays."""
    if positions.shape[0] * (obstacles.shape[0] + robot_positions.shape[0]) > PYTHON_PAIRS:
        return _array_field(positions, self_indices, robot_positions, obstacles, params,
                            robot_radius, with_force)
    rows = positions.tolist()
    robots = rows if robot_positions is positions else robot_positions.tolist()
    sources = obstacles.tolist()
    return [_row_field(x, y, me, robots, sources, params, robot_radius, with_force)
            for (x, y), me in zip(rows, self_indices.tolist(), strict=True)]


def repulsive_force(
    positions: Array,
    self_indices: NDArray[np.int64],
    robot_positions: Array,
    obstacles: Array,
    params: ApfParams,
    robot_radius: float,
) -> Array:
    """Eqs. 12-16, 18-19: repulsion from every obstacle and every other robot.

    ``F_rep = Σ_j K_rep (1/d_j - 1/ρo)(1/d_j²) u_j + Σ_k K_rep (1/d_k - 1/ρr)(1/d_k²) u_k``
    with ``u`` the unit vector from the source to the robot. ``d`` is the clearance
    between bodies: to an obstacle (centre, radius) ``‖q - c‖ - radius - robot_radius``
    (a choice: the field grows without bound at contact), to another robot
    ``‖q - q_k‖ - 2·robot_radius``. ``obstacles`` has rows ``(x, y, radius)``; the row of
    ``robot_positions`` at ``self_indices[i]`` is robot ``i`` itself and is skipped.
    """
    rows = _rows(positions, self_indices, robot_positions, obstacles, params, robot_radius,
                 True)
    return np.array([row[:2] for row in rows], dtype=np.float64).reshape(len(rows), 2)


def saturated_row(vx: float, vy: float, max_speed: float) -> tuple[float, float]:
    """One velocity scaled down to ``max_speed`` when faster, its direction kept."""
    speed = math.sqrt(vx * vx + vy * vy)
    if speed > max_speed:
        scale = max_speed / speed
        return vx * scale, vy * scale
    return vx, vy


def accelerated_row(vx: float, vy: float, px: float, py: float,
                    max_change: float) -> tuple[float, float]:
    """Eq. D5 (:mod:`~wolfhunt_ros.core.drive`): the velocity reached from ``(px, py)``.

    ``(vx, vy)`` when it is at most ``max_change`` (``a_max·dt``) from the previous
    velocity ``(px, py)``, else the point that far from it on the way to ``(vx, vy)``.
    """
    dx, dy = vx - px, vy - py
    change = math.sqrt(dx * dx + dy * dy)
    if change > max_change:
        scale = max_change / change
        return px + dx * scale, py + dy * scale
    return vx, vy


def limited_row(vx: float, vy: float, px: float, py: float, max_change: float,
                limit: float) -> tuple[float, float]:
    """Eqs. D5-D6: a saturated velocity moved at most ``max_change`` from ``(px, py)``.

    Saturated at ``limit`` again only when the acceleration limit moved it: a velocity it
    leaves alone comes back bit for bit (saturating twice may round differently).
    """
    ax, ay = accelerated_row(vx, vy, px, py, max_change)
    if ax == vx and ay == vy:
        return vx, vy
    return saturated_row(ax, ay, limit)


def saturate(velocity: Array, max_speed: float | Array) -> Array:
    """Velocity saturation: scale each row down to its ``max_speed`` when faster."""
    limits = (max_speed.tolist() if isinstance(max_speed, np.ndarray)
              else [max_speed] * velocity.shape[0])
    return np.array([saturated_row(vx, vy, limit) for (vx, vy), limit
                     in zip(velocity.tolist(), limits, strict=True)],
                    dtype=np.float64).reshape(velocity.shape)


def _limit(clearance: float, gap: float, max_speed: float, fraction: float,
           dt: float) -> float:
    """``min(max_speed, fraction·clearance/dt, fraction·gap/(2 dt))`` (the first of equals)."""
    limit = max_speed
    obstacle_limit = fraction * clearance / dt
    if obstacle_limit < limit:
        limit = obstacle_limit
    robot_limit = 0.5 * fraction * gap / dt
    if robot_limit < limit:
        limit = robot_limit
    return limit


def speed_limit(positions: Array, self_indices: NDArray[np.int64], robot_positions: Array,
                obstacles: Array, robot_radius: float, max_speed: float, fraction: float,
                dt: float) -> Array:
    """Per-row speed cap: a step of ``dt`` covers at most ``fraction`` of a clearance.

    The clearance guard (beyond the paper), ``min(v_max, f·c/dt, f·g/(2 dt))``:

    * ``c``, the distance from the robot's body to the nearest obstacle surface: with the
      cap a step shrinks it by at most ``f·c``, so it stays above ``(1 - f)·c > 0``;
    * ``g``, the body-to-body gap to the nearest other robot (rows of ``robot_positions``,
      the robot itself at ``self_indices[i]``). Both robots of a pair may move, each at
      most ``f·g/2``, so their gap too shrinks by at most ``f·g`` per step.

    An obstacle or robot already in contact (clearance at most 0) does not cap: the
    repulsion pushes the robot out. The cap bounds the length of the step, whatever its
    direction, so it holds for any motion that covers at most ``speed·dt`` in a step: a
    straight holonomic step, or a unicycle's arc (its chord is shorter than the arc).
    Each row depends only on its own position and the others' (:mod:`apf`'s rule).
    """
    rows = _rows(positions, self_indices, robot_positions, obstacles, ApfParams(),
                 robot_radius, False)
    return np.array([_limit(c, g, max_speed, fraction, dt) for _, _, c, g in rows],
                    dtype=np.float64)


def _commands(positions: Array, virtual_targets: Array, self_indices: NDArray[np.int64],
              robot_positions: Array, obstacles: Array, params: ApfParams,
              robot_radius: float, max_speed: float, dt: float,
              ) -> list[tuple[float, float, float]]:
    """Each row's total force ``F_att + F_rep`` (eqs. 11, 19) and its speed limit."""
    attraction = -params.attraction
    return [(attraction * (x - tx) + rx, attraction * (y - ty) + ry,
             _limit(clearance, gap, max_speed, params.clearance_step, dt))
            for (x, y), (tx, ty), (rx, ry, clearance, gap)
            in zip(positions.tolist(), virtual_targets.tolist(),
                   _rows(positions, self_indices, robot_positions, obstacles, params,
                         robot_radius, True), strict=True)]


def apf_field(
    positions: Array,
    virtual_targets: Array,
    self_indices: NDArray[np.int64],
    robot_positions: Array,
    obstacles: Array,
    params: ApfParams,
    robot_radius: float,
    max_speed: float,
    dt: float,
) -> tuple[Array, Array]:
    """The total force ``F = F_att + F_rep`` (eqs. 11, 19) and the speed limit of each row.

    The limit is :func:`speed_limit` for a control step of ``dt`` seconds.
    """
    rows = _commands(positions, virtual_targets, self_indices, robot_positions, obstacles,
                     params, robot_radius, max_speed, dt)
    return (np.array([(fx, fy) for fx, fy, _ in rows], dtype=np.float64).reshape(-1, 2),
            np.array([limit for _, _, limit in rows], dtype=np.float64))


def apf_velocity(
    positions: Array,
    virtual_targets: Array,
    self_indices: NDArray[np.int64],
    robot_positions: Array,
    obstacles: Array,
    params: ApfParams,
    robot_radius: float,
    max_speed: float,
    dt: float,
    previous: Array | None = None,
    max_change: float = math.inf,
) -> Array:
    """The holonomic command: the force of :func:`apf_field` saturated at its speed limit.

    A holonomic robot follows the force as a velocity (the paper's method is
    "independent of dynamic constraints of the robot model"); the saturation at ``v_max``
    is tightened near obstacles and other robots by the clearance guard. Given the rows'
    ``previous`` commands, each is then moved at most ``max_change`` from its previous one
    (eq. D5, :func:`accelerated_row`) and saturated at its limit again: the previous
    command's disc of radius ``max_change`` holds the origin when ``max_change >= v_max``,
    so the result is within both the acceleration and the speed limit (eq. D6,
    :mod:`~wolfhunt_ros.core.drive`).
    """
    velocities: list[float] = []  # flat: NumPy builds an array from it faster than from rows
    rows = _commands(positions, virtual_targets, self_indices, robot_positions, obstacles,
                     params, robot_radius, max_speed, dt)
    if previous is None:
        for fx, fy, limit in rows:
            velocities += saturated_row(fx, fy, limit)
    else:
        for (fx, fy, limit), (px, py) in zip(rows, previous.tolist(), strict=True):
            velocities += limited_row(*saturated_row(fx, fy, limit), px, py, max_change,
                                      limit)
    return np.array(velocities, dtype=np.float64).reshape(-1, 2)
