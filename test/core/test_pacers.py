"""The world's pacers: lockstep's barrier and answers, real time's fresh commands and ticks."""

from __future__ import annotations

import pytest

from wolfhunt_ros.core.pacers import (
    LockstepPacer,
    Outages,
    PacerPoll,
    RealtimePacer,
    TickSchedule,
    make_pacer,
)
from wolfhunt_ros.core.wsa import Behaviour, Decision, Role

NAMES = ("a", "b", "c")
HOLD = (0, Decision(Role.FOLLOWER, Behaviour.PREYING, (1.0, 2.0)))  # prey 0, the decision


def pacer(clock, hunter_timeout=5.0, resend_period=0.5):
    return LockstepPacer(NAMES, hunter_timeout, resend_period, clock)


def test_a_control_step_needs_one_velocity_from_every_active_robot(clock):
    p = pacer(clock)
    assert p.begin(1, 0, decision=False) == NAMES
    assert p.on_velocity("a", (1.0, 0.0)) and p.on_velocity("b", (0.0, 1.0))
    assert not p.complete()
    assert not p.on_velocity("a", (9.0, 9.0))  # a second answer does not count
    assert p.on_velocity("c", (0.5, 0.5))
    assert p.complete()
    assert p.velocity_rows().tolist() == [[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]]
    assert not p.on_velocity("z", (0.0, 0.0))  # not a robot of the hunt


def test_a_decision_step_needs_the_decision_of_its_iteration_too(clock):
    p = pacer(clock)
    p.begin(10, 1, decision=True)
    for name in NAMES:
        p.on_velocity(name, (0.0, 0.0))
    assert not p.complete()
    assert not p.on_decision("a", 0, HOLD)  # another iteration's decision
    for name in NAMES:
        assert p.on_decision(name, 1, HOLD)
    assert p.complete()
    assert p.answered_decisions() == dict.fromkeys(NAMES, HOLD)
    p.begin(11, 1, decision=False)
    assert not p.on_decision("a", 1, HOLD)  # decisions count on decision steps only


def test_a_silent_robot_is_marked_inactive_after_the_timeout_and_stops(clock):
    p = pacer(clock, hunter_timeout=5.0)
    p.begin(1, 0, decision=False)
    p.on_velocity("a", (1.0, 1.0))
    p.on_velocity("b", (1.0, 1.0))
    clock.now += 5.0
    assert p.poll().silenced == ()  # not yet: the timeout is strict
    clock.now += 0.01
    assert p.poll().silenced == ("c",)
    assert p.complete() and not p.active["c"]
    assert p.velocity_rows()[2].tolist() == [0.0, 0.0]
    assert p.begin(2, 0, decision=False) == ("a", "b")  # c is not waited for any more
    assert not p.on_velocity("c", (1.0, 1.0))  # its late commands are ignored


def test_the_silence_is_counted_from_the_opening_of_each_step(clock):
    p = pacer(clock, hunter_timeout=5.0)
    p.begin(1, 0, decision=False)
    for name in ("a", "b"):
        p.on_velocity(name, (0.0, 0.0))
    clock.now += 4.9  # c is slow, but answers in time
    p.on_velocity("c", (0.0, 0.0))
    p.begin(2, 0, decision=False)
    clock.now += 0.2  # a and b answered step 1 5.1 s ago: still in time for step 2
    assert p.poll().silenced == ()


def test_an_inactive_robot_rejoins_with_a_decision_and_answers_from_the_next_step(clock):
    p = pacer(clock, hunter_timeout=1.0)
    p.begin(1, 0, decision=False)
    clock.now += 2.0
    assert set(p.poll().silenced) == set(NAMES)
    p.begin(10, 1, decision=True)
    assert p.expected == ()
    assert p.on_decision("b", 1, HOLD)  # the rejoin request
    assert p.decisions == {}  # it is not this step's answer
    assert p.begin(11, 1, decision=False) == ("b",)
    assert p.rejoined == ["b"]
    assert p.on_velocity("b", (1.0, 0.0)) and p.complete()
    # a request that comes after the world moved on (nobody waits for an inactive robot)
    assert p.on_decision("c", 1, HOLD)
    assert p.begin(12, 1, decision=False) == ("b", "c")
    # a decision of an older iteration, not after the one it fell silent in (0), is no
    # sign of life
    clock.now += 2.0
    p.poll()
    p.begin(30, 3, decision=True)
    assert not p.on_decision("a", 0, HOLD)
    assert p.on_decision("a", 2, HOLD)


def test_a_hunter_far_behind_rejoins_with_a_decision_made_after_it_fell_silent(clock):
    # A restarted hunter that works through a backlog of steps answers iterations the
    # world left long ago: one after the iteration it fell silent in is a sign of life.
    p = pacer(clock, hunter_timeout=1.0)
    p.begin(30, 3, decision=True)
    clock.now += 2.0
    assert set(p.poll().silenced) == set(NAMES)  # silent in iteration 3
    p.begin(90, 9, decision=True)
    assert not p.on_decision("a", 3, HOLD)  # it may have sent it before it fell silent
    assert p.on_decision("b", 4, HOLD)
    assert p.begin(91, 9, decision=False) == ("b",)


def test_an_incomplete_step_is_resent_every_resend_period(clock):
    p = pacer(clock, resend_period=0.5)
    p.begin(1, 0, decision=False)
    assert not p.poll().resend
    clock.now += 0.6
    assert p.poll().resend
    assert not p.poll().resend  # the period starts again
    clock.now += 0.6
    for name in NAMES:
        p.on_velocity(name, (0.0, 0.0))
    assert not p.poll().resend  # complete: nothing to re-send


def test_outages_run_from_the_first_iteration_missed_to_the_first_back():
    outages = Outages()
    for iteration, present in enumerate([True, False, False, True, False]):
        outages.observe("robot_1", present, iteration)
        outages.observe("coordinator", True, iteration)
    assert outages.summary(last_iteration=6) == [
        {"node": "robot_1", "from_iteration": 1, "to_iteration": 3, "iterations": 2},
        {"node": "robot_1", "from_iteration": 4, "to_iteration": None, "iterations": 3}]


def test_ticks_are_due_on_absolute_deadlines_and_a_late_one_restarts_them(clock):
    ticks = TickSchedule(0.05, clock)
    assert ticks.wait() is None
    ticks.start()
    assert ticks.wait() == pytest.approx(0.05)
    clock.now += 0.06  # a tick 10 ms late...
    assert ticks.wait() == 0.0
    ticks.ticked()
    assert ticks.wait() == pytest.approx(0.04)  # ...leaves the next one on time
    clock.now += 0.04
    ticks.ticked()
    clock.now += 0.2  # four periods late: no rush through the missed ticks
    ticks.ticked()
    assert ticks.slips == 1
    assert ticks.wait() == pytest.approx(0.05)
    median, p99, largest = ticks.intervals()
    assert (median, largest) == (pytest.approx(0.2), pytest.approx(0.2))
    assert p99 == pytest.approx(0.04)


def realtime(clock, command_timeout=0.25):
    return RealtimePacer(NAMES, 0.05, 0.5, command_timeout, clock)


def test_a_tick_takes_each_robots_newest_fresh_command_and_zero_for_a_stale_one(clock):
    p = realtime(clock)
    p.begin(0, 0, decision=True)
    assert not p.on_velocity("a", (1.0, 0.0))  # kept, but a tick closes the step
    clock.now += 0.1
    p.on_velocity("a", (2.0, 0.5))  # the newest counts
    p.on_velocity("b", (0.0, 1.0))
    clock.now += 0.2  # b's is 0.2 s old (fresh), a's 0.2 s, c never sent one
    assert p.velocity_rows().tolist() == [[2.0, 0.5], [0.0, 1.0], [0.0, 0.0]]
    clock.now += 0.1  # both 0.3 s old: past the 0.25 s timeout, the robots stop
    assert p.velocity_rows().tolist() == [[0.0, 0.0]] * 3
    assert not p.complete() and p.poll() == PacerPoll()


def test_a_command_is_late_unless_it_came_since_the_step_opened(clock):
    p = realtime(clock)
    p.begin(0, 0, decision=True)
    p.on_velocity("a", (1.0, 0.0))
    p.on_velocity("b", (1.0, 0.0))
    p.velocity_rows()  # c missing: 1 late of 3
    clock.now += 0.05
    p.begin(1, 0, decision=False)
    p.on_velocity("a", (1.0, 0.0))
    p.velocity_rows()  # b's is older than the step, c still missing: 2 more late
    assert (p.late, p.expected_commands) == (3, 6)
    assert p.report(2).startswith("realtime: 3 of 6 commands late or missing (50.00%), 2 ")


def test_in_real_time_a_robot_takes_part_while_its_command_is_fresh(clock):
    p = realtime(clock)
    p.on_velocity("a", (1.0, 0.0))
    clock.now += 0.25
    assert p.present("a") and not p.present("b")
    p.retime(1.0, 1.0, command_timeout=0.1)
    assert not p.present("a")
    heard = [(0, clock.now - 0.9), (1, clock.now - 1.1)]  # two decision periods: 1 s
    assert p.coordinator_presence(heard, 4) == (True, 4)
    assert p.coordinator_presence(heard[1:], 4) == (False, 4)


def test_in_lockstep_the_coordinator_took_part_if_the_roles_of_the_last_iteration_came(clock):
    p = pacer(clock)
    assert p.coordinator_presence([], 0) is None
    assert p.coordinator_presence([(2, 0.0)], 3) == (True, 2)
    assert p.coordinator_presence([(1, 0.0)], 3) == (False, 2)
    p.retime(hunter_timeout=1.0, resend_period=0.2, command_timeout=9.0)
    assert (p.hunter_timeout, p.resend_period) == (1.0, 0.2)
    assert p.report(10) is None


def test_real_time_decisions_are_the_newest_whenever_they_came(clock):
    p = realtime(clock)
    assert not p.on_decision("a", 0, HOLD)
    later = (0, Decision(Role.LEADER, Behaviour.PREYING, (3.0, 4.0)))
    p.on_decision("a", 5, later)
    p.on_decision("z", 5, later)  # not a robot of the hunt
    assert p.answered_decisions() == {"a": later}


@pytest.mark.parametrize("make", [pacer, realtime])
def test_both_pacers_answer_the_worlds_questions(clock, make):
    p = make(clock)
    lockstep = isinstance(p, LockstepPacer)
    assert (p.ticks is None) == lockstep and p.answers_every_step == lockstep
    assert p.begin(0, 0, decision=True) == NAMES
    assert p.barrier == (NAMES if lockstep else None)
    assert p.rejoined == []


def test_make_pacer_gives_the_pacer_of_the_mode_with_its_timeouts(clock):
    lockstep = make_pacer(True, NAMES, 0.05, 0.5, 3.0, 0.2, 0.1, clock)
    assert isinstance(lockstep, LockstepPacer)
    assert (lockstep.hunter_timeout, lockstep.resend_period) == (3.0, 0.2)
    realtime = make_pacer(False, NAMES, 0.05, 0.5, 3.0, 0.2, 0.1, clock)
    assert isinstance(realtime, RealtimePacer) and realtime.command_timeout == 0.1
    assert realtime.ticks is not None and realtime.ticks.period == 0.05


def test_in_real_time_a_robot_took_part_in_an_iteration_if_it_commanded_during_it(clock):
    p = realtime(clock)
    assert p.robots_presence(0) is None  # the first decision: no iteration has ended
    clock.now += 0.3  # a's first command comes well after the first decision
    p.on_velocity("a", (1.0, 0.0))
    p.on_velocity("b", (1.0, 0.0))
    clock.now += 0.7
    assert p.robots_presence(1) == ({"a": True, "b": True, "c": False}, 0)
    clock.now += 1.0  # iteration 1: only b commanded
    p.on_velocity("b", (1.0, 0.0))
    assert p.robots_presence(2) == ({"a": False, "b": True, "c": False}, 1)


def test_in_lockstep_the_active_robots_take_part_in_the_iteration_of_the_decision(clock):
    p = pacer(clock)
    p.begin(0, 0, decision=True)
    clock.now += 6.0  # past the 5 s hunter_timeout: every robot is silenced
    p.poll()
    assert p.robots_presence(0) == ({"a": False, "b": False, "c": False}, 0)
