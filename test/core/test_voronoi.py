"""The prey's Voronoi cell: cells, shared edges and the farthest point, worked by hand."""

from __future__ import annotations

import pytest

from wolfhunt_ros.core.scenario import Obstacle, Workspace
from wolfhunt_ros.core.voronoi import (
    WALL,
    area,
    cell,
    edge_midpoint,
    farthest_point,
    free_intervals,
    squeeze_point,
)

BOX = Workspace(0.0, 10.0, 0.0, 10.0)


def _vertices(polygon):
    return sorted((round(p[0], 9), round(p[1], 9)) for p, _ in polygon)


def test_one_hunter_cuts_the_box_at_the_bisector():
    # Prey (2, 5), hunter (6, 5): the bisector is x = 4, the cell [0, 4] x [0, 10].
    polygon = cell((2.0, 5.0), ((6.0, 5.0),), BOX)
    assert _vertices(polygon) == [(0, 0), (0, 10), (4, 0), (4, 10)]
    assert area(polygon) == pytest.approx(40.0)
    labels = {(round(p[0], 9), round(p[1], 9)): label for p, label in polygon}
    assert labels[(4.0, 0.0)] == 0  # the edge from (4, 0) up to (4, 10) is the bisector
    assert sorted(labels.values()) == [WALL, WALL, WALL, 0]


def test_two_hunters_and_their_shared_edges():
    # A second hunter (2, 9) adds the bisector y = 7: the cell is [0, 4] x [0, 7]; the
    # edge shared with hunter 0 runs from (4, 0) to (4, 7), with hunter 1 from (4, 7) to
    # (0, 7).
    polygon = cell((2.0, 5.0), ((6.0, 5.0), (2.0, 9.0)), BOX)
    assert _vertices(polygon) == [(0, 0), (0, 7), (4, 0), (4, 7)]
    assert area(polygon) == pytest.approx(28.0)
    assert edge_midpoint(polygon, 0, ()) == pytest.approx((4.0, 3.5))
    assert edge_midpoint(polygon, 1, ()) == pytest.approx((2.0, 7.0))
    # A hunter whose bisector 7x + 4y = 66.5 passes beyond the cell's corner (4, 7)
    # (28 + 28 = 56) shares no edge.
    polygon = cell((2.0, 5.0), ((6.0, 5.0), (2.0, 9.0), (9.0, 9.0)), BOX)
    assert edge_midpoint(polygon, 2, ()) is None


def test_an_oblique_bisector():
    # Prey (2, 2), hunter (4, 4): the bisector x + y = 6 leaves the triangle (0, 0),
    # (6, 0), (0, 6) of area 18, the shared edge's midpoint (3, 3).
    polygon = cell((2.0, 2.0), ((4.0, 4.0),), BOX)
    assert _vertices(polygon) == [(0, 0), (0, 6), (6, 0)]
    assert area(polygon) == pytest.approx(18.0)
    assert edge_midpoint(polygon, 0, ()) == pytest.approx((3.0, 3.0))


def test_obstacles_are_cut_out_of_a_shared_edge():
    # The obstacle at (4, 1) of radius 1 covers the edge x = 4 from y = 0 to 2: what is
    # left runs from 2 to 7, its midpoint (4, 4.5).
    polygon = cell((2.0, 5.0), ((6.0, 5.0), (2.0, 9.0)), BOX)
    obstacle = (Obstacle((4.0, 1.0), 1.0),)
    [(t0, t1)] = free_intervals((4.0, 0.0), (4.0, 7.0), obstacle)
    assert (t0, t1) == pytest.approx((2 / 7, 1.0))
    assert edge_midpoint(polygon, 0, obstacle) == pytest.approx((4.0, 4.5))
    # An edge wholly inside an obstacle is no shared edge.
    assert edge_midpoint(polygon, 0, (Obstacle((4.0, 3.5), 4.0),)) is None


def test_the_farthest_point_of_a_cell():
    # Prey (2, 6), hunter (6, 6): the cell's vertices (0, 0), (4, 0), (4, 10), (0, 10)
    # are 8.485, 6.325, 4.472 and 7.211 from the hunter: (0, 0) is the farthest.
    assert farthest_point((2.0, 6.0), ((6.0, 6.0),), BOX, ()) == pytest.approx((0.0, 0.0))


def test_the_farthest_point_may_be_where_two_hunters_are_as_far():
    # Prey (5, 5), hunters (6, 8) and (6, 2): the cell is the triangle (0, 5/3), (10, 5),
    # (0, 25/3). Its vertices are 6.009, 5 and 6.009 from their nearest hunter, but the
    # wall point (0, 5), as far from both, is sqrt(36 + 9) = 6.708 from them.
    point = farthest_point((5.0, 5.0), ((6.0, 8.0), (6.0, 2.0)), BOX, ())
    assert point == pytest.approx((0.0, 5.0))


def test_the_farthest_point_keeps_out_of_the_obstacles():
    # Prey (2, 6), hunter (6, 6), an obstacle at (0.6, 0.4) of radius 1 over the corner
    # (0, 0). Its circle crosses the wall y = 0 at x = 0.6 + sqrt(0.84) = 1.5165 (7.490
    # from the hunter) and the wall x = 0 at y = 0.4 + 0.8 = 1.2 (sqrt(36 + 4.8²) =
    # 7.684); its point farthest from the hunter lies outside the workspace; the vertex
    # (0, 10) is 7.211 away. The farthest is (0, 1.2).
    obstacle = (Obstacle((0.6, 0.4), 1.0),)
    assert farthest_point((2.0, 6.0), ((6.0, 6.0),), BOX, obstacle) == pytest.approx((0.0, 1.2))


def test_squeeze_point_is_the_shared_midpoint_or_the_prey():
    hunters = ((6.0, 5.0), (2.0, 9.0), (9.0, 9.0))
    assert squeeze_point((2.0, 5.0), hunters, 0, BOX, ()) == pytest.approx((4.0, 3.5))
    assert squeeze_point((2.0, 5.0), hunters, 2, BOX, ()) == (2.0, 5.0)
