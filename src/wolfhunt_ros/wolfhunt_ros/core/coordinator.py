"""The coordinator's logic: hunters allocated to the prey, roles elected, rings planned.

:class:`Coordinator` is what the coordinator node and the headless loop run each
iteration: the allocation of the hunters to the hunted prey
(:func:`~wolfhunt_ros.core.packs.allocate`), each pack's leader election and antagonist
balance (paper sections 3.1.1-3.1.2, :func:`~wolfhunt_ros.core.wsa.assign_roles`) and,
under ``encircle``, each pack's ring (:class:`~wolfhunt_ros.core.encircle.RingPlanner`),
remembered from one iteration to the next. :func:`reported_packs` rebuilds the packs of an
iteration from what the robots reported (the world node, a bag's replay).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

from .encircle import RingPlanner
from .packs import Packs, Reported, allocate
from .scenario import Scenario
from .strategy import STRATEGIES
from .types import Array, Point
from .wsa import Decision, Role, RoleState, assign_roles


def reported_packs(names: Sequence[str], positions: Array, reported: Mapping[str, Reported],
                   previous: Mapping[str, Decision], previous_packs: Packs | None,
                   prey_count: int) -> tuple[dict[str, Decision], Packs]:
    """The decisions and packs of one iteration as the robots reported them.

    A robot that reported nothing (an inactive hunter) holds its position in its
    ``previous`` role and stays in its previous pack (the first prey's if it never had
    one). Each pack's leader is the first of its robots in the leader role; a pack without
    robots has no roles (``None``), as a caught prey's pack in
    :meth:`Coordinator.assign_packs` once its hunters are allocated anew.
    """
    decisions = {}
    prey_of = {}
    for i, name in enumerate(names):
        if name in reported:
            prey_of[name], decisions[name] = reported[name]
        else:
            prey_of[name] = previous_packs.prey_of.get(name, 0) if previous_packs else 0
            decisions[name] = Decision.hold(previous.get(name),
                                            (float(positions[i, 0]), float(positions[i, 1])))
    roles: list[RoleState | None] = []
    for k in range(prey_count):
        members = [n for n in names if prey_of[n] == k]
        leader = next((n for n in members if decisions[n].role is Role.LEADER), "")
        roles.append(RoleState(leader, {n: decisions[n].role for n in members})
                     if members else None)
    return decisions, Packs(prey_of, tuple(roles))


class Coordinator:
    """Allocation and role assignment that remember the previous iteration's."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.packs: Packs | None = None
        self._planners: dict[int, tuple[tuple[str, ...], RingPlanner]] = {}
        self._allocated_for: tuple[tuple[str, ...], tuple[bool, ...]] | None = None

    @property
    def roles(self) -> RoleState | None:
        """The first pack's roles of the last assignment (the roles, with one prey)."""
        return self.packs.roles[0] if self.packs is not None else None

    def assign(self, names: Sequence[str], positions: Array, target: Point) -> RoleState:
        """Elect the leader and balance the antagonists for the current state (one prey)."""
        roles = self.assign_packs(names, positions, [target], [True]).roles[0]
        assert roles is not None
        return roles

    def assign_packs(self, names: Sequence[str], positions: Array, targets: Sequence[Point],
                     hunted: Sequence[bool]) -> Packs:
        """Allocate the hunters to the hunted prey, then elect each pack's roles.

        The allocation (:func:`~wolfhunt_ros.core.packs.allocate`) is kept until the
        hunters or the hunted prey change; each pack's roles follow from its previous ones.
        """
        points = [(x, y) for x, y in positions.tolist()]
        key = (tuple(names), tuple(hunted))
        if self.packs is None or key != self._allocated_for:
            prey_of = allocate(names, points, targets, hunted)
            self._allocated_for = key
        else:
            prey_of = dict(self.packs.prey_of)
        strategy = STRATEGIES[self.scenario.strategy]
        roles: list[RoleState | None] = []
        for k, target in enumerate(targets):
            members = [i for i, name in enumerate(names) if prey_of[name] == k]
            if not members:
                roles.append(None)
                continue
            previous = self.packs.roles[k] if self.packs is not None else None
            pack = assign_roles([names[i] for i in members], [points[i] for i in members],
                                target, previous, self.scenario.wsa.antagonism,
                                strategy.antagonists)
            if strategy.targeting == "slots":
                pack_names = tuple(names[i] for i in members)
                kept = self._planners.get(k)
                if kept is None or kept[0] != pack_names:  # a new pack starts a new ring
                    kept = (pack_names, RingPlanner(self.scenario))
                    self._planners[k] = kept
                ring = kept[1].plan(list(pack_names), positions[members], target)
                pack = dataclasses.replace(pack, ring=ring)
            roles.append(pack)
        self.packs = Packs(prey_of, tuple(roles))
        return self.packs
