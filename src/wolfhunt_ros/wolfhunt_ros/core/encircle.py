"""The ``encircle`` strategy: angular slots on a ring around the prey, a ring that closes.

Beyond the paper (``docs/encircle.md`` has the design, its sources and its results). The
paper's followers gather around the *leader*; here the coordinator places every hunter
around the *prey*. It keeps the paper's leader election by fitness (the roles are still
elected and reported, without antagonists) and the APF of eqs. 9-19, which drives every
robot to its slot and keeps it clear of obstacles and of the other robots.

**Model-free.** The planner is told nothing of the prey: not its rule, its speed or its
sight (it never reads the scenario's ``prey`` section). It uses what it observes at each
decision, the prey's positions (the last three) and the hunters'.

Each iteration the coordinator's :class:`RingPlanner` makes a ring
(:class:`~wolfhunt_ros.core.types.Ring`): a centre, a radius, an *escape bearing* and one
slot (:class:`~wolfhunt_ros.core.types.Slot`) per hunter.

* **Slots.** ``n`` slots, slot 0 on the escape bearing, the others evenly spaced after it.
  A slot a robot cannot stand on (a wall, an obstacle) is moved (:meth:`RingPlanner.spread`,
  :meth:`RingPlanner.slot_point`).
* **Assignment.** The hunters are assigned to the slots so that the longest travel is
  shortest (a bottleneck assignment, then the smallest sum of squared travels); the
  previous iteration's assignment is kept unless the new one shortens the longest travel
  by more than :data:`KEEP_MARGIN`, so hunters do not swap slots back and forth.
* **Stalk** (:meth:`RingPlanner.stalk`, from the start): the ring starts at
  :data:`STALK_RADIUS`; a hunter outside it travels around the circle to its slot
  (:meth:`RingPlanner.orbit`) instead of across it, so that a prey that reacts only to
  near hunters does not run before the ring is formed. Once the hunters surround the
  centre evenly (:meth:`RingPlanner.formed`; a wall :data:`WALL_COVER` away or more covers
  its side), the radius shrinks by :data:`CLOSE_STEP` each iteration, down to the closing
  radius (:data:`CLOSE_FRACTION` x the capture radius); hunters that already surround the
  prey more tightly start it one step inside where they are. The centre is half the
  prey's move before last ahead of it (:meth:`RingPlanner.observe`: the middle of a
  bounce, or ahead of a run). Slot 0 faces the nearest wall when the prey is within the
  stalk radius of one (a hunter between the prey and the wall), otherwise the widest gap
  between the hunters. A prey flush on a wall (nearer than a body's radius: no hull of
  robots can hold it) is released: the ring waits :data:`RELEASE_EXTRA` beyond the stalk
  radius.
* **Close in** (:meth:`RingPlanner.close_in`): once the planner has seen that stalking
  is of no use, for good: the prey ran although every hunter stood more than
  :data:`UNSEEN` from it, or ran :data:`RUNS` iterations in a row while the ring stalked,
  or did not run although a hunter came near (:meth:`RingPlanner.observe`). The ring is
  then at the closing radius around the prey from every iteration on, slot 0 in the
  widest gap.
* **Getting there.** A robot whose straight way to its slot crosses an obstacle is sent
  to a waypoint beside the obstacle first (:meth:`RingPlanner.detour`; the APF alone can
  stall behind an obstacle). Its virtual target is then led past the slot
  (:func:`lead_target`), so that the attraction of eq. 11, which slows a robot as it
  nears its virtual target, brings it to the slot within the decision period. Between
  decisions each hunter moves its virtual target with the prey it sees, and leads it by
  the prey's velocity (:func:`~wolfhunt_ros.core.hunter.follow`): the ring goes with a
  prey that moves within an iteration.

Everything is scalar ``math`` and element-wise NumPy, so the coordinator and hunter
processes compute the same bits as the headless simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .assignment import bottleneck_assignment, polar
from .geometry import flush, widest_gap, wrap
from .scenario import Scenario
from .types import Array, Point, Ring, Slot

CLOSE_FRACTION = 0.6
"""The closing radius as a fraction of ``capture.radius``."""
STALK_RADIUS = 6.7
"""The radius a stalking ring starts at, and at which hunters travel around the prey."""
ORBIT_DEPTH = 1.5
"""A hunter more than this inside the stalk radius goes straight to its slot (units)."""
UNSEEN = STALK_RADIUS - ORBIT_DEPTH
"""How near the stalk lets the hunters come: a prey that flees hunters all farther away
sees farther than the stalk hides them (units)."""
FAST = 0.75
"""A prey runs when it moves more than this x the hunters' reach in an iteration."""
RUNS = 4
"""A prey that runs this many iterations in a row while the ring stalks is not calmed by it."""
CENTRE_LEAD = 0.5
"""The ring's centre is this fraction of the prey's move before last ahead of the prey."""
CLOSE_STEP = 1.0
"""How much a stalking ring shrinks per iteration once it is formed (units)."""
FORMED_GAP = 1.75
"""The ring is formed when no angular gap between hunters exceeds this x 2π/n."""
RELEASE_EXTRA = 1.5
"""How far beyond the stalk radius the hunters wait while the prey is released (units)."""
WALL_COVER = 4.0
"""A wall at least this far from the ring's centre, and inside the ring, covers its side
when :meth:`RingPlanner.formed` looks for gaps (units)."""
HERD_TURNS = (0.0, *(sign * k * math.pi / 12 for k in range(1, 5) for sign in (1, -1)))
"""Bearings, relative to the escape bearing, tried in turn for a stalking ring's slot 0."""
KEEP_MARGIN = 0.3
"""A new assignment replaces the previous one if it shortens the longest travel by more."""
SLOT_CLEARANCE = 0.3
"""Clearance a slot keeps from obstacle surfaces, beyond the robot's radius (units)."""
WALL_CLEARANCE = 0.05
"""Clearance a slot keeps from the walls, beyond the robot's radius (units)."""
SPREAD_SAMPLES = 96
"""Points per ring at which :meth:`RingPlanner.spread` looks for the free arc."""


def _distances(points: Array, spots: Array) -> Array:
    result: Array = np.sqrt(((points[:, None, :] - spots[None, :, :]) ** 2).sum(axis=2))
    return result


class RingPlanner:
    """The coordinator's ring for one pack, iteration after iteration (module docs)."""

    def __init__(self, scenario: Scenario) -> None:
        s = scenario
        self.scenario = s
        self.reach = s.robot.max_speed * s.timing.decision_period
        self.stalk_radius = STALK_RADIUS
        self.close_radius = CLOSE_FRACTION * s.capture.radius
        self.radius = self.stalk_radius
        self.rush = False
        """Whether the ring closes at once: stalking was seen to be of no use (observe)."""
        self._assignment: dict[str, int] | None = None
        self._seen: list[Point] = []
        self._runs = 0
        self._near = math.inf

    # -- geometry --------------------------------------------------------------------
    def free(self, point: Point, clearance: float = SLOT_CLEARANCE) -> bool:
        """Whether a robot centred at ``point`` is clear of the walls and obstacles."""
        ws, body = self.scenario.workspace, self.scenario.robot.radius
        wall = body + WALL_CLEARANCE
        if not (ws.x_min + wall <= point[0] <= ws.x_max - wall
                and ws.y_min + wall <= point[1] <= ws.y_max - wall):
            return False
        return all(math.dist(point, o.center) > o.radius + body + clearance
                   for o in self.scenario.obstacles)

    def nearest_wall(self, point: Point) -> tuple[float, float]:
        """The distance from ``point`` to the nearest wall, and the bearing toward it."""
        ws = self.scenario.workspace
        return min((point[0] - ws.x_min, math.pi), (ws.x_max - point[0], 0.0),
                   (point[1] - ws.y_min, -0.5 * math.pi), (ws.y_max - point[1], 0.5 * math.pi))

    def slot_point(self, centre: Point, radius: float, angle: float) -> Point:
        """The free point nearest the slot at ``angle`` (a ring that closes in at once).

        Turned along the ring by up to ±π/4, then brought in toward the centre; if none is
        free, the slot kept inside the workspace.
        """
        for scale in (1.0, 0.85, 0.7, 0.55, 0.4, 0.25):
            for turn in range(5):
                for sign in ((1,) if turn == 0 else (1, -1)):
                    a = angle + sign * turn * math.pi / 16.0
                    p = polar(centre, scale * radius, a)
                    if self.free(p):
                        return p
        ws = self.scenario.workspace
        wall = self.scenario.robot.radius + WALL_CLEARANCE
        return (min(max(centre[0] + radius * math.cos(angle), ws.x_min + wall), ws.x_max - wall),
                min(max(centre[1] + radius * math.sin(angle), ws.y_min + wall), ws.y_max - wall))

    def spread(self, centre: Point, radius: float, escape: float, n: int,
               herd: bool) -> list[Point]:
        """Slot points of a stalking ring, slot 0 first.

        Even from the escape bearing on a free ring; otherwise slot 0 brought in along the
        escape bearing to where it is free (``herd``), and the others evenly over the
        widest free arc of the ring, the herder's bearing excluded from it.
        """
        ring = [polar(centre, radius, escape + 2.0 * math.pi * k / SPREAD_SAMPLES)
                for k in range(SPREAD_SAMPLES)]
        free = [self.free(p) for p in ring]
        if all(free):
            return [polar(centre, radius, escape + 2.0 * math.pi * k / n) for k in range(n)]
        points: list[Point] = []
        if herd:
            herder = self._herd_point(centre, radius, escape)
            if herder is not None:
                points.append(herder)
        rest = n - len(points)
        if points:  # the herder's bearing is taken: the others spread beside it
            half = SPREAD_SAMPLES // (2 * n)
            free = [f and min(k, SPREAD_SAMPLES - k) > half for k, f in enumerate(free)]
        start, length = _widest_run(free)
        if length == 0:  # nothing free on the ring: each slot as near as it can be
            return points + [self.slot_point(centre, radius,
                                             wrap(escape + 2.0 * math.pi * (k + 1) / (rest + 1)))
                             for k in range(rest)]
        width = 2.0 * math.pi * (length - 1) / SPREAD_SAMPLES
        first = escape + 2.0 * math.pi * start / SPREAD_SAMPLES
        return points + [polar(centre, radius,
                               first + (width * k / (rest - 1) if rest > 1 else 0.5 * width))
                         for k in range(rest)]

    def _herd_point(self, centre: Point, radius: float, escape: float) -> Point | None:
        """Slot 0 of a stalking ring, or ``None`` if no point is free.

        On the escape bearing as far out as it is free (at least 0.5 from the centre),
        else on a bearing turned by up to ±π/3 (:data:`HERD_TURNS`: beside the prey,
        along the wall).
        """
        for turn in HERD_TURNS:
            a = escape + turn
            for r in np.linspace(radius, 0.5, 12).tolist():
                p = polar(centre, r, a)
                if self.free(p):
                    return p
        return None

    # -- what the planner observes -----------------------------------------------------
    def observe(self, prey: Point, positions: Array) -> Point:
        """Record the prey's position at this decision; the ring's centre.

        The prey is expected to move next as it moved the iteration before last: the
        centre is halfway along that move from where it is. A prey bouncing inside a ring
        (there and back) then has the middle of its bounce as the centre; one running
        straight, a point half a move ahead. With fewer than three positions seen, the
        prey itself.

        It also decides, for good, whether to :attr:`rush`: stalking is of no use against
        a prey that runs (moves more than :data:`FAST` x the hunters' reach in an
        iteration) although every hunter now stands more than :data:`UNSEEN` from where it
        was (it flees hunters the stalk keeps away), or runs :data:`RUNS` iterations in a
        row while the ring stalks (the stalk does not calm it), nor against one that does
        not run although a hunter stood within ``UNSEEN - reach`` of it (so still within
        ``UNSEEN`` at the end of the iteration: it does not flee). That last is only
        counted more than a reach from the walls, which cut a flight short.
        """
        if self._seen:
            last = self._seen[-1]
            ran = math.dist(last, prey) > FAST * self.reach
            stalking = self.radius >= self.stalk_radius - 1e-9
            self._runs = self._runs + 1 if ran and stalking else 0
            unseen = float(_distances(positions, np.array([last])).min()) > UNSEEN
            calm = not ran and self._near <= UNSEEN - self.reach \
                and self.nearest_wall(last)[0] > self.reach
            if calm or (ran and (unseen or self._runs >= RUNS)):
                self.rush = True
        self._near = float(_distances(positions, np.array([prey])).min())
        self._seen = [*self._seen[-2:], prey]
        if len(self._seen) < 3:
            return prey
        (x0, y0), (x1, y1) = self._seen[0], self._seen[1]
        return (prey[0] + CENTRE_LEAD * (x1 - x0), prey[1] + CENTRE_LEAD * (y1 - y0))

    def escape_bearing(self, prey: Point, positions: Array) -> float:
        """Where the prey would go: toward the nearest wall when near one, else the gap.

        The wall when the prey is within the stalk radius of it (a prey pushed onto a
        wall cannot be encircled), otherwise the middle of the widest angular gap between
        the hunters, seen from the prey.
        """
        wall, bearing = self.nearest_wall(prey)
        if wall < self.stalk_radius:
            return bearing
        return widest_gap(prey, positions)[1]

    # -- the plan --------------------------------------------------------------------
    def plan(self, names: Sequence[str], positions: Array, prey: Point) -> Ring:
        """This iteration's ring for the hunters ``names`` at ``positions`` (rows x, y).

        A stalking ring (:meth:`stalk`), or, once the planner has seen that stalking does
        not calm the prey (:meth:`observe`), one that closes at once (:meth:`close_in`).
        """
        centre = self.observe(prey, positions)
        if self.rush:
            return self.close_in(names, positions, prey)
        return self.stalk(names, positions, prey, centre)

    def stalk(self, names: Sequence[str], positions: Array, prey: Point,
              centre: Point) -> Ring:
        """A ring that starts out of reach and closes as the hunters surround the prey.

        At the stalk radius, slot 0 toward the escape bearing (spread, with a herder
        between the prey and a near wall), hunters going around the prey to their slots;
        it shrinks by :data:`CLOSE_STEP` each iteration it is formed; hunters that already
        surround the prey more tightly start it one step inside where they are. A prey
        flush on a wall (nearer than a body's radius: no hull of robots can hold it) is
        released: the ring waits :data:`RELEASE_EXTRA` beyond the stalk radius.
        """
        n = len(names)
        release = flush(prey, self.scenario.workspace, self.scenario.robot.radius)
        if release:
            self.radius, centre = self.stalk_radius, prey
        else:
            spread = float(_distances(positions, np.array([prey])).max())
            if spread < self.radius and self.formed(positions, prey, spread):
                self.radius = max(self.close_radius, spread - CLOSE_STEP)
        radius = self.stalk_radius + RELEASE_EXTRA if release else self.radius
        escape = self.escape_bearing(prey, positions)
        points = self.spread(centre, radius, escape, n, herd=not release)
        slot_of = self._assign(names, positions, centre, np.array(points))
        goals = np.array([self.orbit(positions[i], np.array(points[slot_of[i]]), prey, radius)
                          for i in range(n)])
        if not release and self.formed(positions, centre, radius):
            self.radius = max(self.close_radius, self.radius - CLOSE_STEP)
        return self._ring(names, positions, centre, radius, escape, points, slot_of, goals)

    def close_in(self, names: Sequence[str], positions: Array, prey: Point) -> Ring:
        """A ring at the closing radius around the prey, slot 0 in the widest gap.

        Each slot is turned along the ring or brought in where a robot cannot stand
        (:meth:`slot_point`).
        """
        n = len(names)
        escape = widest_gap(prey, positions)[1]
        points = [self.slot_point(prey, self.close_radius, wrap(escape + 2.0 * math.pi * j / n))
                  for j in range(n)]
        slot_of = self._assign(names, positions, prey, np.array(points))
        goals = np.array([points[slot_of[i]] for i in range(n)])
        return self._ring(names, positions, prey, self.close_radius, escape, points, slot_of,
                          goals)

    def _ring(self, names: Sequence[str], positions: Array, centre: Point, radius: float,
              escape: float, points: Sequence[Point], slot_of: Sequence[int],
              goals: Array) -> Ring:
        """The ring, with each hunter's goal detoured around the obstacles in its way."""
        self._assignment = {name: slot_of[i] for i, name in enumerate(names)}
        bearings = [math.atan2(p[1] - centre[1], p[0] - centre[0]) for p in points]
        slots = {}
        for i, name in enumerate(names):
            goal = self.detour(positions[i], goals[i])
            slots[name] = Slot(slot_of[i], bearings[slot_of[i]],
                               (float(goal[0]), float(goal[1])))
        return Ring(centre, radius, escape, slots)

    def _assign(self, names: Sequence[str], positions: Array, centre: Point,
                points: Array) -> list[int]:
        """Each hunter's slot index: the bottleneck assignment, or the previous one."""
        n = len(names)
        # rows and columns in bearing order, for the cyclic assignment of large packs
        rows = sorted(range(n), key=lambda i: math.atan2(positions[i, 1] - centre[1],
                                                         positions[i, 0] - centre[0]))
        cols = sorted(range(n), key=lambda j: math.atan2(points[j, 1] - centre[1],
                                                         points[j, 0] - centre[0]))
        cost = _distances(positions[rows], points[cols])
        best = bottleneck_assignment(cost)
        slot_of = [0] * n
        for r, c in enumerate(best):
            slot_of[rows[r]] = cols[c]
        if self._assignment is not None and set(self._assignment) == set(names):
            keep = [self._assignment[name] for name in names]
            full = _distances(positions, points)
            if (full[np.arange(n), keep].max()
                    <= full[np.arange(n), slot_of].max() + KEEP_MARGIN):
                return keep
        return slot_of

    def formed(self, positions: Array, centre: Point, radius: float) -> bool:
        """Whether the hunters surround ``centre`` evenly and near the ring.

        Every hunter within ``radius`` + 1 of it, and no angular gap between them wider
        than :data:`FORMED_GAP` x 2π/n; a wall inside the ring but at least
        :data:`WALL_COVER` from the centre counts as a hunter at its nearest point.
        """
        n = positions.shape[0]
        if float(_distances(positions, np.array([centre])).max()) > radius + 1.0:
            return False
        ws = self.scenario.workspace
        walls = [p for p in ((ws.x_min, centre[1]), (ws.x_max, centre[1]),
                             (centre[0], ws.y_min), (centre[0], ws.y_max))
                 if WALL_COVER <= math.dist(p, centre) < radius]
        covers = np.vstack([positions, np.array(walls).reshape(-1, 2)])
        return widest_gap(centre, covers)[0] < FORMED_GAP * 2.0 * math.pi / n

    def orbit(self, position: Array, goal: Array, prey: Point, radius: float) -> Array:
        """The goal of a hunter beyond the prey's sight while the ring stalks: around it.

        Toward the stalk circle, and along it by about one period's reach of arc (at least
        half a unit), until the slot is within one period's reach.
        """
        stalk = self.stalk_radius
        q = (float(position[0]), float(position[1]))
        rho = math.dist(q, prey)
        if radius < stalk - 1e-9 or rho < stalk - ORBIT_DEPTH:
            return goal
        theta = math.atan2(q[1] - prey[1], q[0] - prey[0])
        turn = wrap(math.atan2(float(goal[1]) - prey[1], float(goal[0]) - prey[0]) - theta)
        if abs(turn) < 0.3 or math.dist(q, (float(goal[0]), float(goal[1]))) < self.reach:
            return goal
        r = max(stalk, rho - self.reach)
        step = max(self.reach - (rho - r), 0.5) / stalk
        bearing = theta + max(-step, min(step, turn))
        return np.array(polar(prey, r, bearing))

    def detour(self, position: Array, goal: Array) -> Array:
        """The goal, or a waypoint beside the first obstacle on the straight way to it.

        The waypoint is on the side the way already passes, half a unit clear of the
        robot's body.
        """
        q = (float(position[0]), float(position[1]))
        dx, dy = float(goal[0]) - q[0], float(goal[1]) - q[1]
        length = math.hypot(dx, dy)
        if length < 1e-9:
            return goal
        ux, uy = dx / length, dy / length
        body = self.scenario.robot.radius
        first: tuple[float, float, Point, float] | None = None
        for o in self.scenario.obstacles:
            along = (o.center[0] - q[0]) * ux + (o.center[1] - q[1]) * uy
            across = (o.center[0] - q[0]) * -uy + (o.center[1] - q[1]) * ux
            if 0.0 < along < length and abs(across) < o.radius + body + 0.2 \
                    and (first is None or along < first[0]):
                first = (along, across, o.center, o.radius)
        if first is None:
            return goal
        _, across, c, r = first
        side = -1.0 if across > 0.0 else 1.0
        offset = r + body + 0.5
        return np.array([c[0] - side * uy * offset, c[1] + side * ux * offset])


def _widest_run(free: Sequence[bool]) -> tuple[int, int]:
    """The start and length of the longest cyclic run of ``True`` (a partly free ring)."""
    n = len(free)
    if not any(free):
        return 0, 0
    if all(free):
        return 0, n
    blocked = next(k for k in range(n) if not free[k])
    best_start, best_length, start, length = 0, 0, 0, 0
    for m in range(1, n + 1):
        k = (blocked + m) % n
        if free[k]:
            if length == 0:
                start = k
            length += 1
            if length > best_length:
                best_start, best_length = start, length
        else:
            length = 0
    return best_start, best_length
