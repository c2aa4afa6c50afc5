"""The prey's Voronoi cell among the hunters, after Zhou et al. (2016); beyond the paper.

The prey's cell is the set of points of the workspace nearer to the prey than to any
hunter: the workspace rectangle clipped by one half-plane per hunter, the side of the
perpendicular bisector between the prey and that hunter on which the prey lies. It is a
convex polygon (counter-clockwise). Each of its edges is labelled with what made it: a
hunter's index (the bisector shared with that hunter) or :data:`WALL`. The obstacles are
cut out where the text says so (the evader's goal, the length of a shared edge).

Used by the ``voronoi`` prey (:class:`~wolfhunt_ros.core.prey.VoronoiPrey`: it heads for
the point of its cell farthest from every hunter) and the ``voronoi`` strategy (each
hunter whose bisector bounds the cell heads for the midpoint of the shared edge, the
direction of the negative gradient of the cell's area, :func:`edge_midpoint`).

Reference: Z. Zhou, W. Zhang, J. Ding, H. Huang, D. M. Stipanović, C. J. Tomlin,
"Cooperative pursuit with Voronoi partitions", *Automatica* 72:64-72, 2016.

Everything is scalar ``math``, in a fixed order, so every process computes the same bits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

from .geometry import in_obstacle
from .scenario import Obstacle, Workspace
from .types import Point

WALL = -1
"""The label of a cell edge that lies on a workspace wall."""

Polygon = tuple[tuple[Point, int], ...]
"""A convex polygon, counter-clockwise: ``(vertex, label of the edge from it to the next)``."""

_SAME = 1e-12
"""Vertices nearer than this are one (a clip through a vertex adds no edge)."""


def rectangle(workspace: Workspace) -> Polygon:
    """The workspace as a polygon whose four edges are walls."""
    ws = workspace
    return (((ws.x_min, ws.y_min), WALL), ((ws.x_max, ws.y_min), WALL),
            ((ws.x_max, ws.y_max), WALL), ((ws.x_min, ws.y_max), WALL))


def bisector(site: Point, other: Point) -> tuple[float, float, float]:
    """The half-plane ``a·x + b·y <= c`` of the points at least as near ``site`` as ``other``.

    ``‖x - s‖² <= ‖x - o‖²`` reads ``2 x·(o - s) <= ‖o‖² - ‖s‖²``; returns ``(a, b, c)``.
    """
    a, b = other[0] - site[0], other[1] - site[1]
    c = 0.5 * (other[0] * other[0] + other[1] * other[1]
               - site[0] * site[0] - site[1] * site[1])
    return (a, b, c)


def clip(polygon: Polygon, half_plane: tuple[float, float, float], label: int) -> Polygon:
    """The part of a convex polygon in the half-plane (Sutherland-Hodgman, one plane).

    The new edge along the half-plane's line is labelled ``label``; the others keep theirs.
    """
    a, b, c = half_plane
    out: list[tuple[Point, int]] = []

    def add(vertex: Point, edge_label: int) -> None:
        if out and math.dist(out[-1][0], vertex) < _SAME:
            out[-1] = (out[-1][0], edge_label)  # a zero-length edge: the next one's label
        else:
            out.append((vertex, edge_label))

    m = len(polygon)
    for k in range(m):
        p, edge_label = polygon[k]
        q = polygon[(k + 1) % m][0]
        fp = a * p[0] + b * p[1] - c
        fq = a * q[0] + b * q[1] - c
        if fp <= 0.0:
            add(p, edge_label)
            if fq > 0.0:  # leaving: the line's edge starts here
                t = fp / (fp - fq)
                add((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])), label)
        elif fq <= 0.0:  # entering: the rest of this edge
            t = fp / (fp - fq)
            add((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])), edge_label)
    if len(out) > 1 and math.dist(out[-1][0], out[0][0]) < _SAME:
        out.pop()
    return tuple(out) if len(out) >= 3 else ()


@lru_cache(maxsize=64)
def cell(site: Point, others: tuple[Point, ...], workspace: Workspace) -> Polygon:
    """The Voronoi cell of ``site`` among ``others``, clipped to the workspace.

    Edge labels: the index in ``others`` of the point whose bisector it lies on, or
    :data:`WALL`. Empty if the cell has no area (``site`` on top of another point).
    Cached: the prey and every hunter of a step ask for the same cell.
    """
    polygon = rectangle(workspace)
    for j, other in enumerate(others):
        if not polygon:
            break
        polygon = clip(polygon, bisector(site, other), j)
    return polygon


def area(polygon: Polygon) -> float:
    """The polygon's area (shoelace formula)."""
    total = 0.0
    for k, (p, _) in enumerate(polygon):
        q = polygon[(k + 1) % len(polygon)][0]
        total += p[0] * q[1] - q[0] * p[1]
    return 0.5 * total


def _circle_crossings(p: Point, q: Point, obstacle: Obstacle) -> list[float]:
    """The parameters ``t`` in ``[0, 1]`` where the segment ``p + t(q - p)`` meets the circle."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    fx, fy = p[0] - obstacle.center[0], p[1] - obstacle.center[1]
    a = dx * dx + dy * dy
    if a == 0.0:
        return []
    b = fx * dx + fy * dy
    disc = b * b - a * (fx * fx + fy * fy - obstacle.radius * obstacle.radius)
    if disc <= 0.0:
        return []
    root = math.sqrt(disc)
    return [t for t in ((-b - root) / a, (-b + root) / a) if 0.0 <= t <= 1.0]


def free_intervals(p: Point, q: Point, obstacles: Sequence[Obstacle]
                   ) -> list[tuple[float, float]]:
    """The parts ``[t0, t1]`` of the segment ``p`` to ``q`` outside every obstacle."""
    cuts = sorted({0.0, 1.0, *(t for o in obstacles for t in _circle_crossings(p, q, o))})
    parts: list[tuple[float, float]] = []
    for t0, t1 in zip(cuts, cuts[1:], strict=False):
        tm = 0.5 * (t0 + t1)
        middle = (p[0] + tm * (q[0] - p[0]), p[1] + tm * (q[1] - p[1]))
        if not in_obstacle(middle, obstacles):
            if parts and parts[-1][1] == t0:
                parts[-1] = (parts[-1][0], t1)
            else:
                parts.append((t0, t1))
    return parts


def edge_midpoint(polygon: Polygon, label: int, obstacles: Sequence[Obstacle]
                  ) -> Point | None:
    """The midpoint of the cell's edge labelled ``label``, obstacles cut out of it.

    The centroid of the parts of the edge outside the obstacles; ``None`` if the cell has
    no such edge or the edge lies wholly inside obstacles. (Zhou et al. 2016: the gradient
    of the cell's area with respect to the hunter ``i`` that shares the edge is
    ``L_i (p_i - C_i) / ‖p_i - e‖``, ``L_i`` the edge's length, ``C_i`` this point and ``e``
    the prey; a hunter heading for ``C_i`` shrinks the cell fastest.)
    """
    m = len(polygon)
    for k, (p, edge_label) in enumerate(polygon):
        if edge_label != label:
            continue
        q = polygon[(k + 1) % m][0]
        parts = free_intervals(p, q, obstacles)
        length = sum(t1 - t0 for t0, t1 in parts)
        if length <= 0.0:
            return None
        t = sum((t1 - t0) * 0.5 * (t0 + t1) for t0, t1 in parts) / length
        return (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]))
    return None


def _inside(polygon: Polygon, point: Point) -> bool:
    """Whether ``point`` lies in the convex counter-clockwise polygon (boundary included)."""
    m = len(polygon)
    for k, (p, _) in enumerate(polygon):
        q = polygon[(k + 1) % m][0]
        if (q[0] - p[0]) * (point[1] - p[1]) - (q[1] - p[1]) * (point[0] - p[0]) < -1e-9:
            return False
    return True


def farthest_point(prey: Point, hunters: tuple[Point, ...], workspace: Workspace,
                   obstacles: Sequence[Obstacle]) -> Point:
    """The point of the prey's cell, obstacles cut out, farthest from every hunter.

    It maximises the distance to the nearest hunter. The cell splits into one convex piece
    per hunter (the points of the cell for which that hunter is the nearest); on a piece
    the distance to that hunter is convex, so its largest value is at a vertex of the
    piece, or, where obstacles are cut out, on an obstacle's circle: where the circle
    crosses the piece's edges or at the circle's point farthest from the hunter. Every such
    candidate outside the obstacles is tried, hunter by hunter, vertex by vertex; the first
    of the largest wins. With no hunter, or no candidate, the prey's own position.
    """
    region = cell(prey, hunters, workspace)
    if not region:
        return prey
    extent = max(math.dist(prey, p) for p, _ in region)
    obstacles = [o for o in obstacles if math.dist(prey, o.center) < extent + o.radius]
    best, best_value = prey, -1.0
    for i, hunter in enumerate(hunters):
        piece = region
        for j, other in enumerate(hunters):
            if j != i and piece:
                piece = clip(piece, bisector(hunter, other), WALL)
        if not piece:
            continue
        candidates = [p for p, _ in piece]
        for o in obstacles:
            m = len(piece)
            for k, (p, _) in enumerate(piece):
                q = piece[(k + 1) % m][0]
                candidates += [(p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]))
                               for t in _circle_crossings(p, q, o)]
            away = math.dist(o.center, hunter)
            if away > 0.0:
                far = (o.center[0] + o.radius * (o.center[0] - hunter[0]) / away,
                       o.center[1] + o.radius * (o.center[1] - hunter[1]) / away)
                if _inside(piece, far):
                    candidates.append(far)
        for candidate in candidates:
            value = math.dist(candidate, hunter)
            if value > best_value and not any(
                    math.dist(candidate, o.center) < o.radius - 1e-9 for o in obstacles):
                best, best_value = candidate, value
    return best


def squeeze_point(prey: Point, hunters: tuple[Point, ...], index: int, workspace: Workspace,
                  obstacles: Sequence[Obstacle]) -> Point:
    """Where hunter ``index`` heads under the ``voronoi`` strategy (Zhou et al. 2016).

    The midpoint of the edge it shares with the prey's cell (:func:`edge_midpoint`: the
    direction of the negative gradient of the cell's area), if its bisector bounds the
    cell outside the obstacles; otherwise the prey itself.
    """
    midpoint = edge_midpoint(cell(prey, hunters, workspace), index, obstacles)
    return prey if midpoint is None else midpoint
