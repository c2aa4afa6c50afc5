"""What a node confirms from its own view: the leader's fitness and the end of a hunt."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.fidelity import SensingParams
from wolfhunt_ros.core.packs import PackRoles
from wolfhunt_ros.core.trust import (
    EndClaim,
    EndClaims,
    capture_seen,
    fitness_tolerance,
    leader_problem,
    lost_in_a_row,
    prey_speed_bound,
)
from wolfhunt_ros.core.wsa import Role, RoleState

PAPER = load_scenario(default_scenario_path())
NAMES = ("a", "b", "c")


def test_the_tolerance_is_a_rounding_error_in_lockstep_and_the_motion_between_views_else():
    assert fitness_tolerance(PAPER, lockstep=True) == pytest.approx(1e-9 * 20.0)
    # By hand: the prey's bound is max(1 unit / 1 s, 0.8 x 2) = 1.6 units/s; the views
    # are 2 x 0.1 s apart; 2 x (2 + 1.6) x 0.2 = 1.44, plus the rounding error.
    assert prey_speed_bound(PAPER) == pytest.approx(1.6)
    assert fitness_tolerance(PAPER, lockstep=False) == pytest.approx(1.44 + 2e-8)
    noisy = dataclasses.replace(PAPER, sensing=SensingParams(pose_noise=0.05, pose_delay=0.1))
    # dt = 0.3 s: 2 x 3.6 x 0.3 = 2.16; noise 4 x 4 x 0.05 = 0.8.
    assert fitness_tolerance(noisy, lockstep=False) == pytest.approx(2.16 + 0.8 + 2e-8)
    # Lost poses: 0.1^3 = 1e-3, so 3 in a row; 0.5^10 < 1e-3 < 0.5^9.
    assert (lost_in_a_row(0.0), lost_in_a_row(0.1), lost_in_a_row(0.5)) == (0, 3, 10)
    lossy = dataclasses.replace(PAPER, sensing=SensingParams(pose_drop=0.1))
    # dt = (2 + 3) x 0.1 = 0.5 s: 2 x 3.6 x 0.5 = 3.6.
    assert fitness_tolerance(lossy, lockstep=False) == pytest.approx(3.6 + 2e-8)


def pack(leader: str, prey: int = 0) -> PackRoles:
    roles = {name: Role.LEADER if name == leader else Role.FOLLOWER for name in NAMES}
    return PackRoles(3, prey, 1, RoleState(leader, roles))


def test_a_leader_farther_than_the_nearest_robot_beyond_the_tolerance_is_refused():
    positions = {"a": (3.0, 0.0), "b": (0.0, 4.0), "c": (10.0, 0.0)}  # 3, 4, 10 from (0, 0)
    prey = [(0.0, 0.0)]
    assert leader_problem(pack("a"), positions, prey, 0.0) is None
    assert leader_problem(pack("b"), positions, prey, 1.0) is None  # 1 farther: tolerated
    problem = leader_problem(pack("b"), positions, prey, 0.5)
    assert problem == ("leader b is 1 farther from prey 0 than a (tolerance 0.5): the "
                       "fitness of the poses seen elects a")
    # Nothing to check without every member's pose, or without the pack's prey.
    assert leader_problem(pack("c"), {"a": (3.0, 0.0), "c": (10.0, 0.0)}, prey, 0.0) is None
    assert leader_problem(pack("c", prey=1), positions, prey, 0.0) is None


def ring(radius: float) -> np.ndarray:
    """Three robots around (10, 10), 120 degrees apart."""
    angles = np.radians([90.0, 210.0, 330.0])
    return np.column_stack([10.0 + radius * np.cos(angles), 10.0 + radius * np.sin(angles)])


def test_a_capture_is_seen_by_the_papers_rule_with_the_slack():
    assert capture_seen(PAPER, NAMES, ring(1.9), (10.0, 10.0), 0.0)
    assert not capture_seen(PAPER, NAMES, ring(2.1), (10.0, 10.0), 0.0)  # radius 2
    assert capture_seen(PAPER, NAMES, ring(2.1), (10.0, 10.0), 0.2)
    assert not capture_seen(PAPER, NAMES, ring(1.9), (10.0, 10.0), -0.2)  # to spare
    # All on one side: the prey is not inside their hull.
    assert not capture_seen(PAPER, NAMES, ring(1.0) + [0.0, 1.5], (10.0, 10.0), 0.0)


def test_an_end_claim_ends_a_run_only_when_the_view_or_the_silence_confirms_it():
    claims = EndClaims(PAPER, silence=1.0, lockstep=True)
    captured = EndClaim("captured", 12, ((10.0, 10.0),))
    assert claims.confirms(captured, 12, NAMES, ring(1.5), [(10.1, 10.0)])
    assert not claims.confirms(captured, 12, NAMES, ring(3.0), [(10.0, 10.0)])
    assert not claims.confirms(captured, 12, NAMES, None, [])  # nothing seen yet
    limit = EndClaim("iteration_limit", 200, ())
    assert claims.confirms(limit, 199, NAMES, None, [])  # max_iterations 200
    assert not claims.confirms(limit, 150, NAMES, None, [])
    assert not claims.confirms(EndClaim("iteration_limit", 150, ()), 199, NAMES, None, [])
    assert not claims.confirms(EndClaim("aborted", 5, ()), 5, NAMES, ring(1.0), [(10, 10)])
    # In real time the node's poses are not the world's: only the silence confirms.
    realtime = EndClaims(PAPER, silence=1.0, lockstep=False)
    assert not realtime.confirms(captured, 12, NAMES, ring(0.5), [(10.0, 10.0)])
    assert not realtime.confirms(limit, 199, NAMES, None, [])

    assert claims.claim(captured, 0.0, confirmed=True) and claims.pending is None
    # Unconfirmed: pending; poses that still come after the silence refute it.
    assert not claims.claim(captured, 10.0, confirmed=False)
    assert claims.refuted(10.5) is None and not claims.silent(10.8, last_pose=10.5)
    assert claims.refuted(11.2) == ("it said the hunt is over (captured, iteration 12), "
                                    "which this node's view does not confirm, and poses "
                                    "still come 1 s later")
    assert claims.pending is None
    assert not claims.silent(20.0, last_pose=None)  # nothing pending
    # A world that has ended falls silent: the claim is confirmed.
    claims.claim(captured, 30.0, confirmed=False)
    assert not claims.silent(30.9, last_pose=29.9)
    assert claims.silent(31.1, last_pose=29.9)
