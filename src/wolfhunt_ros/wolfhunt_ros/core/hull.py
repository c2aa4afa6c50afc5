"""The ``hull`` strategy: every hunter holds its bearing from the prey and closes in.

Beyond the paper, from the encirclement literature: the parallel-navigation (Π) strategy
of the pursuit-evasion games (Isaacs; Kopparty and Ravishankar 2005), the class that
Patra, Surve, Hota and Bopardikar (2026) prove keeps the evader inside the pursuers'
convex hull until capture. ``docs/encircle.md`` ("The `hull` strategy") states the
guarantee, its assumptions and the time bound (eq. H5), and what the control period and
the diff-drive cost against the proof.

Each hunter keeps the direction from the prey to itself, its *bearing*, at the value it
holds (eq. H1), and takes the shortest distance from the prey that it can reach within a
control step on that bearing, but not under the standoff (eq. H3). While every bearing is
held, the prey stays where it was with respect to the ring: inside the hull if it was
inside, whatever it does. Keeping a bearing costs a hunter the prey's velocity across it;
what is left of its speed closes in.

**Model-free.** A hunter uses only what it sees: its pack's hunters' positions (their
bearings at its first view, and at a wall as eq. H6 says; their distances at every step)
and the prey's positions at the control steps it sees them (the prey's velocity is the
last two views' difference, eq. H2). It is told nothing of the prey's rule, speed or
sight; of the coordinator it takes only its pack (the roles' members), no ring. Everything
is scalar ``math``, so the hunter processes compute the same bits as the headless
simulator.

**Walls.** A prey flush on a wall (nearer it than a robot's radius) is outside every hull
of robots, so the proof's premise fails there; the hunters release it (eq. H6), as the
``encircle`` ring does. The open field's walls are beyond the prey's reach, so there
eq. H6 never acts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .encircle import RELEASE_EXTRA, STALK_RADIUS
from .geometry import flush, widest_gap, wrap
from .scenario import ApfParams, Scenario, Workspace
from .types import Point

STANDOFF_FRACTION = 0.6
"""The standoff, the nearest a hunter comes to the prey, as a fraction of the capture
radius (the ``encircle`` ring's closing radius too)."""
RELEASE_RADIUS = STALK_RADIUS + RELEASE_EXTRA
"""How near the prey the hunters come while it is flush on a wall (eq. H6): where the
``encircle`` ring waits while it releases the prey (units)."""


def hull_spacing(scenario: Scenario, apf: ApfParams) -> float:
    """The spacing hunters keep under ``hull`` (:func:`standoff`), centre to centre.

    A body diameter, plus the larger of the robots' influence distance (eq. 19) and the gap
    ``2 v_max Δt / f`` under which the clearance guard caps a robot below ``v_max``
    (``v <= f g / (2 Δt)``, ``f`` the ``clearance_step`` of ``apf``, the parameters the
    hunter runs: eq. S6 divides it for late poses and for a body of mass).
    """
    robot, dt = scenario.robot, scenario.control_period
    return 2.0 * robot.radius + max(apf.robot_influence,
                                    2.0 * robot.max_speed * dt / apf.clearance_step)


def reference_bearings(prey: Point, hunters: Sequence[Point]) -> tuple[float, ...]:
    """Eq. H1: the bearing each hunter holds, from the first view of its pack.

    With the prey strictly inside the hunters' hull (every angular gap below π,
    :func:`~wolfhunt_ros.core.geometry.widest_gap`), each hunter's own bearing
    ``β_i = atan2(y_i - y_e, x_i - x_e)``. Otherwise (the hunters on one side) ``n``
    bearings ``2π / n`` apart, centred on the mean of the hunters' bearings, given to the
    hunters in the order they stand around the prey: ``β_(j) = m + 2π (j - (n-1)/2) / n``
    for the ``j``-th hunter counter-clockwise from the widest gap, ``m`` the mean of their
    bearings unwrapped from there. Bearings are in ``(-π, π]``.
    """
    own = [math.atan2(h[1] - prey[1], h[0] - prey[0]) for h in hunters]
    gap, middle = widest_gap(prey, hunters)
    if gap < math.pi:
        return tuple(own)
    start = middle + 0.5 * gap  # the first bearing counter-clockwise after the gap
    unwrapped = [start + (b - start) % (2.0 * math.pi) for b in own]
    order = sorted(range(len(own)), key=lambda i: (unwrapped[i], i))
    mean = sum(unwrapped) / len(own)
    n = len(own)
    bearings = [0.0] * n
    for rank, i in enumerate(order):
        b = mean + 2.0 * math.pi * (rank - 0.5 * (n - 1)) / n
        bearings[i] = wrap(b)
    return tuple(bearings)


def standoff(member: int, bearings: Sequence[float], distances: Sequence[float],
             nearest: float, spacing: float) -> float:
    """Eq. H1b: how near the prey hunter ``member`` may come, so as not to crowd another.

    Another hunter ``j`` nearer the prey (``r_j < r_i``, or as near and earlier in the pack)
    leads: at ``s`` on a bearing ``Δ`` from ``j``'s, the hunter is ``spacing`` from it (centre
    to centre) or more when ``s >= r_j cos Δ + sqrt(spacing² - r_j² sin² Δ)``, or when
    ``r_j sin Δ >= spacing``. The standoff is ``nearest`` or the largest such bound. Two
    hunters nearer each other than ``spacing`` would slow each other under the APF's
    clearance guard (and its repulsion) and could no longer close in; ``spacing`` is a body
    diameter and the gap at which the guard leaves a robot its top speed (eq. 19).
    """
    own, mine = bearings[member], distances[member]
    s = nearest
    for j, (b, r) in enumerate(zip(bearings, distances, strict=True)):
        if j == member or r > mine or (r == mine and j > member):
            continue
        delta = abs(wrap(own - b))
        across = r * math.sin(delta)
        if across < spacing:
            s = max(s, r * math.cos(delta) + math.sqrt(spacing * spacing - across * across))
    return s


def predicted_prey(now: Point, earlier: Point | None, steps: int) -> Point:
    """Eq. H2: where the prey will be one control step on, ``e_k + (e_k - e_j) / (k - j)``.

    ``earlier`` is the prey's position ``e_j`` at the last view before this one, ``steps``
    ``= k - j`` control steps ago: the prey is taken to keep its mean velocity since. With
    no earlier view, where it is now.
    """
    if earlier is None or steps <= 0:
        return now
    return (now[0] + (now[0] - earlier[0]) / steps, now[1] + (now[1] - earlier[1]) / steps)


def hold_point(position: Point, prey: Point, bearing: float, reach: float,
               standoff: float) -> Point:
    """Eq. H3: the nearest point to ``prey`` on the hunter's bearing that it can reach.

    With ``b = (cos β, sin β)`` and ``w = q - ê`` (``q`` the hunter, ``ê`` the prey), the
    points ``ê + s b`` within ``reach`` of ``q`` have ``s`` in ``c ± sqrt(reach² - |w|² +
    c²)``, ``c = w · b``. The point is ``ê + s* b`` with
    ``s* = max(standoff, c - sqrt(max(0, reach² - |w|² + c²)))``: the nearest reachable
    point not under the standoff; when no point of the bearing is within reach, the foot of
    the perpendicular from ``q`` (not under the standoff), which the hunter makes for at
    top speed.
    """
    bx, by = math.cos(bearing), math.sin(bearing)
    wx, wy = position[0] - prey[0], position[1] - prey[1]
    c = wx * bx + wy * by
    s = max(standoff, c - math.sqrt(max(0.0, reach * reach - (wx * wx + wy * wy) + c * c)))
    return (prey[0] + s * bx, prey[1] + s * by)


def hull_target(position: Point, goal: Point, attraction: float, period: float) -> Point:
    """Eq. H4: the virtual target that carries the robot to ``goal`` in one control step.

    ``q_vt = q + (g - q) / (ξ Δt)``: eq. 11's attraction ``ξ (q_vt - q)`` is then the
    velocity ``(g - q) / Δt``, saturated at ``v_max`` like any APF velocity.
    """
    gain = 1.0 / (attraction * period)
    return (position[0] + (goal[0] - position[0]) * gain,
            position[1] + (goal[1] - position[1]) * gain)


def capture_time_bound(prey: Point, hunters: Sequence[Point], speed_ratio: float,
                       max_speed: float, radius: float, decision_period: float) -> float:
    """Eq. H5: the bound on the time to capture (s) of a prey inside the hunters' hull.

    ``T <= (max_i r_i(0) - ρ) / ((1 - α) v_max) + T_d``, ``r_i(0)`` each hunter's distance
    from the prey at the start, ``ρ`` the capture radius, ``α`` the speed ratio, ``T_d``
    the decision period (capture is checked at decisions); a start with every hunter
    within ``ρ`` already takes ``T_d`` alone (``max(0, ·)``). ``inf`` for ``α >= 1``: no
    bound holds there (``docs/encircle.md``).
    """
    if speed_ratio >= 1.0:
        return math.inf
    farthest = max(math.dist(prey, h) for h in hunters)
    return max(0.0, farthest - radius) / ((1.0 - speed_ratio) * max_speed) + decision_period


class BearingKeeper:
    """One hunter's state under ``hull``: the bearings held, the prey's last view.

    :meth:`goal` is called with each control step's view (at most once a step counts;
    a step seen again changes nothing). A new pack (other hunters) takes its bearings
    afresh from the view it is first seen in; a step earlier than the last (a real-time
    hunter's clock set back by a late decision) forgets the prey's velocity. ``workspace``
    and ``body`` (the robots' radius) tell when the prey is flush on a wall (eq. H6).
    """

    def __init__(self, reach: float, standoff: float, spacing: float, workspace: Workspace,
                 body: float) -> None:
        self._reach = reach
        self._standoff = standoff
        self._spacing = spacing
        self._workspace = workspace
        self._body = body
        self._pack: tuple[int, ...] | None = None
        self._bearings: tuple[float, ...] = ()
        self._released = False
        self._now: tuple[Point, int] | None = None
        self._before: tuple[Point, int] | None = None

    def goal(self, pack: tuple[int, ...], member: int, hunters: Sequence[Point],
             prey: Point, step: int) -> Point:
        """Where the hunter ``member`` of ``pack`` (robot indices) makes for this step.

        :func:`hold_point` on its held bearing (:func:`reference_bearings`), down to its
        standoff (:func:`standoff`, from the hunters' distances to the prey now), from the
        prey's predicted position (:func:`predicted_prey`).

        Eq. H6, the release: while the prey is flush on a wall (nearer it than a robot's
        radius, where no hull of robots can hold it), the bearings are taken again from
        every step's view (:func:`reference_bearings`) and the standoff is at least
        :data:`RELEASE_RADIUS`: the hunters stand back and let the prey leave the wall (a
        hunter whose bearing points into the wall stops at it). At the first step after it
        has left, the bearings are taken afresh, from that step's view.
        """
        at_wall = flush(prey, self._workspace, self._body)
        if pack != self._pack:
            self._pack, self._now, self._before, self._released = pack, None, None, False
            self._bearings = reference_bearings(prey, hunters)
        if self._now is None or step != self._now[1]:  # not a step seen again
            if at_wall or self._released:
                self._bearings = reference_bearings(prey, hunters)
            self._released = at_wall
        if self._now is not None and step < self._now[1]:
            self._now = self._before = None
        if self._now is None or step > self._now[1]:
            self._before, self._now = self._now, (prey, step)
        earlier = self._before
        ahead = predicted_prey(self._now[0], None if earlier is None else earlier[0],
                               0 if earlier is None else self._now[1] - earlier[1])
        distances = [math.dist(h, prey) for h in hunters]
        nearest = RELEASE_RADIUS if at_wall else self._standoff
        return hold_point(hunters[member], ahead, self._bearings[member], self._reach,
                          standoff(member, self._bearings, distances, nearest,
                                   self._spacing))
