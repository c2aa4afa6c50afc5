"""The pacing of a hunt without ROS: lockstep answers, timeouts, rejoin, inboxes, clocks."""

from __future__ import annotations

import numpy as np

from wolfhunt_ros.core.pacing import (
    DecisionClock,
    LockstepRoles,
    OwnRoles,
    StepInbox,
    StepInput,
    fresh,
)
from wolfhunt_ros.core.packs import PackRoles
from wolfhunt_ros.core.wsa import Behaviour, Decision, Role, RoleState

NAMES = ("a", "b", "c")
HOLD = (0, Decision(Role.FOLLOWER, Behaviour.PREYING, (1.0, 2.0)))  # prey 0, the decision


def inbox(decisions_only=False):
    return StepInbox(("a", "b"), ("target",), 10, decisions_only)


def fill(box, step, decision=False, active=("a", "b"), skip=()):
    for who, point in (("a", (1.0, 2.0)), ("b", (3.0, 4.0)), ("target", (5.0, 6.0))):
        if who not in skip:
            box.on_pose(who, step, (point[0] + step, point[1]))
    box.on_step(step, step // 10, decision, active, (True,))


def test_a_step_is_complete_with_its_barrier_and_every_pose_in_any_order():
    box = inbox()
    box.on_pose("target", 3, (5.0, 6.0))
    box.on_step(3, 0, False, ("a",), (False,))
    box.on_pose("a", 3, (1.0, 2.0), (0.6, 0.8))
    assert box.take() is None  # b's pose of step 3 is missing
    box.on_pose("b", 2, (0.0, 0.0))  # another step's
    assert box.take() is None
    box.on_pose("b", 3, (3.0, 4.0))
    taken = box.take()
    assert isinstance(taken, StepInput)
    assert (taken.step, taken.iteration, taken.decision, taken.active) == (3, 0, False, ("a",))
    assert taken.positions.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert taken.positions.dtype == np.float64
    assert taken.orientations.tolist() == [[0.6, 0.8], [0.0, 1.0]]  # b: no heading given
    assert taken.targets == ((5.0, 6.0),)
    assert taken.hunted == (False,)


def test_a_step_of_several_prey_needs_every_prey_pose():
    box = StepInbox(("a",), ("target", "target_2"), 10)
    box.on_pose("a", 0, (1.0, 2.0))
    box.on_pose("target_2", 0, (7.0, 8.0))
    box.on_step(0, 0, True, ("a",), (True, False))
    assert box.take() is None  # the first prey's pose is missing
    box.on_pose("target", 0, (5.0, 6.0))
    taken = box.take()
    assert taken.targets == ((5.0, 6.0), (7.0, 8.0)) and taken.hunted == (True, False)


def test_a_step_is_taken_once_and_older_steps_are_dropped():
    box = inbox()
    fill(box, 4)
    fill(box, 5)
    assert box.take().step == 5  # the newest complete step
    assert box.take() is None  # 4 is older than the step taken: dropped
    fill(box, 5)  # the world re-sends step 5
    assert box.take() is None
    fill(box, 6, skip=("b",))
    assert box.take() is None


def test_the_coordinators_inbox_gathers_decision_steps_only():
    box = inbox(decisions_only=True)
    fill(box, 7)
    assert box.take() is None
    fill(box, 10, decision=True)
    assert box.take().step == 10


def test_the_inbox_keeps_a_bounded_number_of_pending_steps():
    box = inbox()
    for step in range(StepInbox.MAX_PENDING + 10):
        box.on_pose("a", step, (0.0, 0.0))
    assert len(box._pending) == StepInbox.MAX_PENDING


def step_input(step, decision):
    return StepInput(step, step // 10, decision, ("a",), np.zeros((1, 2)), ((0.0, 0.0),),
                     (True,), np.array([[0.0, 1.0]]))


ROLES = RoleState("a", {"a": Role.LEADER})


def pack(iteration, prey=0, packs=1, roles=ROLES):
    return PackRoles(iteration, prey, packs, roles)


def test_a_decision_step_waits_for_the_roles_of_its_iteration(clock):
    roles = LockstepRoles(2.0, clock)
    control, decision = step_input(3, False), step_input(10, True)
    assert roles.ready(control) == (control, False)
    assert roles.ready(decision) is None
    roles.on_roles(pack(0))  # an older iteration's roles
    assert roles.ready(None) is None
    own = pack(1)
    roles.on_roles(own)
    ready = roles.ready(None)
    assert ready is not None and ready[0] is decision and not ready[1]
    assert roles.ready(None) is None
    assert roles.choose(lambda candidate: None) == [] and roles.roles is own


def test_a_forgery_of_the_same_iteration_does_not_replace_the_roles_the_view_confirms(clock):
    roles = LockstepRoles(2.0, clock)
    genuine, forged = pack(1), pack(1, roles=RoleState("b", {"b": Role.LEADER}))
    roles.on_roles(genuine)
    roles.on_roles(forged)  # later, and of the same iteration
    assert roles.choose(lambda c: "not b" if c.roles.leader == "b" else None) == []
    assert roles.roles is genuine
    roles.on_roles(pack(2, roles=forged.roles))  # a forgery alone: the last roles stay
    assert roles.choose(lambda c: "not b" if c.roles.leader == "b" else None) == ["not b"]
    assert roles.roles is genuine and roles.candidates == []


def test_a_hunters_roles_are_its_packs():
    own = OwnRoles("b")
    other = pack(4, prey=0, packs=2, roles=ROLES)  # a's pack, against prey 0
    assert own.on_pack(other) is None  # not b's pack, and one of two packs is in
    mine = pack(4, prey=1, packs=2, roles=RoleState("b", {"b": Role.LEADER}))
    assert own.on_pack(mine) is mine
    assert own.on_pack(mine) is None  # the iteration's roles are known already
    later = pack(5, prey=1, packs=2, roles=RoleState("b", {"b": Role.LEADER}))
    assert own.on_pack(later) is later  # first of its iteration: no wait for the other


def test_a_hunter_in_no_pack_has_its_roles_once_every_pack_is_in():
    own = OwnRoles("c")
    assert own.on_pack(pack(2, prey=1, packs=2)) is None
    assert own.on_pack(pack(3, prey=0, packs=2)) is None  # a new iteration starts afresh
    assert own.on_pack(pack(3, prey=0, packs=2)) is None  # the same pack again
    none = own.on_pack(pack(3, prey=1, packs=2))
    assert none == PackRoles(3, 0, 2, RoleState("", {}))  # no role: it holds
    # Once in a pack, a robot left out keeps its last pack's prey.
    own.on_pack(pack(4, prey=1, packs=1, roles=RoleState("c", {"c": Role.LEADER})))
    assert own.on_pack(pack(5, prey=0, packs=1)).prey == 1
    # A restarted real-time coordinator counts from 0 again: that is a new iteration too.
    assert own.on_pack(pack(0, prey=0, packs=1)).iteration == 0


def test_without_roles_a_decision_step_goes_on_after_the_roles_timeout(clock):
    roles = LockstepRoles(2.0, clock)
    decision = step_input(10, True)
    assert roles.ready(decision) is None
    clock.now += 2.0
    assert roles.ready(None) is None
    clock.now += 0.01
    ready = roles.ready(None)
    assert ready is not None and ready[0] is decision and ready[1]
    assert roles.roles is None  # never had any: the hunter holds its position


def test_decision_clock_follows_new_roles_and_keeps_its_own_period(clock):
    decisions = DecisionClock(1.0, clock)
    assert decisions.due(0)  # the first decision at once, roles or not
    assert decisions.decide(0) == 0
    assert not decisions.due(0)
    assert decisions.due(1)  # new roles: decide now
    assert decisions.decide(1) == 1
    clock.now += 1.4
    assert not decisions.due(1)  # roles may be late by half a period
    clock.now += 0.1
    assert decisions.due(1)  # then it decides on its own clock
    assert decisions.decide(1) == 2
    clock.now += 0.99
    assert not decisions.due(1)
    clock.now += 0.01
    assert decisions.due(1)
    assert decisions.decide(1) == 3


def test_fresh_keeps_the_names_heard_of_recently():
    assert fresh({"a": 9.0, "b": 7.5, "c": 8.0}, now=10.0, max_age=2.0) == ["a", "c"]


