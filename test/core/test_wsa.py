"""Wolf swarm algorithm: each equation against a value worked out by hand."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from wolfhunt_ros.core.scenario import Workspace, WsaParams
from wolfhunt_ros.core.wsa import (
    Behaviour,
    Role,
    RoleState,
    antagonist_bounds,
    antagonist_target,
    assign_roles,
    behaviour_of,
    convergence_distance,
    decide,
    encirclement_bound,
    fitness,
    leader_bearing,
    preying_target,
    search_candidate,
    search_directions,
    step_vectors,
    summoning_target,
)

PAPER_WS = Workspace(0.0, 20.0, 0.0, 20.0)


def test_fitness_is_negative_distance():
    # 3-4-5 triangle.
    assert fitness((1.0, 1.0), (4.0, 5.0)) == -5.0


def test_eq1_is_the_half_angle_form_of_atan2():
    antagonist, leader = (1.0, 2.0), (4.0, 6.0)
    dx, dy = 3.0, 4.0
    half_angle = 2.0 * math.atan(dy / (math.sqrt(dx * dx + dy * dy) + dx))  # eq. 1 as printed
    assert leader_bearing(antagonist, leader) == pytest.approx(half_angle, abs=1e-15)
    assert half_angle == pytest.approx(math.atan2(4.0, 3.0))


def test_eq2_maps_negative_bearings_into_0_2pi():
    # Leader straight below: atan2 gives -π/2, eq. 2 gives 3π/2.
    assert leader_bearing((0.0, 0.0), (0.0, -1.0)) == pytest.approx(1.5 * math.pi)
    assert leader_bearing((0.0, 0.0), (-1.0, 0.0)) == pytest.approx(math.pi)
    assert leader_bearing((0.0, 0.0), (1.0, 0.0)) == 0.0


def test_eq4_sector_around_rounded_centre():
    # ψ = 12, bearing 100°: ψ·Θ'/2π = 3.33 → centre 3; l1 = 2, l2 = 1 → φ ∈ {1, 2, 3, 4}.
    assert list(search_directions(math.radians(100), 12, 2, 1)) == [1, 2, 3, 4]
    # bearing 105° gives 3.5, which rounds up to 4.
    assert list(search_directions(math.radians(105), 12, 1, 1)) == [3, 4, 5]


def test_eq3_candidate_position():
    # φ = 3 of ψ = 12 is 90°: R + β ⊙ (0, 1).
    x, y = search_candidate((2.0, 3.0), (1.0, 0.5), 3, 12)
    assert x == pytest.approx(2.0)
    assert y == pytest.approx(3.5)


def test_antagonist_moves_to_best_candidate_or_stays():
    params = WsaParams(directions=4, sector_low=1, sector_high=1)
    # Leader due east: bearing 0, φ ∈ {-1, 0, 1}: south, east, north with β = (1, 1).
    # Prey to the north-east: north (0, 1) and east (1, 0) tie at distance √(9+16)...
    # use prey (0, 5): north is best.
    assert antagonist_target((0.0, 0.0), (5.0, 0.0), (0.0, 5.0), (1.0, 1.0), params) == \
        pytest.approx((0.0, 1.0))
    # Prey due west: every candidate is worse, the antagonist stays.
    assert antagonist_target((0.0, 0.0), (5.0, 0.0), (-3.0, 0.0), (1.0, 1.0), params) == \
        (0.0, 0.0)


def test_eq5_dconv_is_10_sigma_on_the_paper_workspace():
    assert convergence_distance(PAPER_WS, 0.3) == pytest.approx(3.0)
    assert convergence_distance(PAPER_WS, 1.0) == pytest.approx(10.0)
    # 10 x 40: (1/10 + 1/40)^-1 = 8.
    assert convergence_distance(Workspace(0, 10, 0, 40), 0.5) == pytest.approx(4.0)


def test_eq6_summoning_moves_alpha_epsilon_per_axis_toward_leader():
    # Leader up-left: x moves -α1·ε1, y moves +α2·ε2.
    assert summoning_target((5.0, 5.0), (1.0, 9.0), (2.0, 2.0), (0.5, 0.25)) == (4.0, 5.5)
    # On the leader's axis the step along it is zero.
    assert summoning_target((5.0, 5.0), (5.0, 9.0), (2.0, 2.0), (1.0, 1.0)) == (5.0, 7.0)


def test_eq7_preying_step():
    # R + γ ⊙ (R^l - R) ⊙ τ = (0, 0) + 0.75·(4, -2)·(1, 0.5).
    assert preying_target((0.0, 0.0), (4.0, -2.0), (0.75, 0.75), (1.0, 0.5)) == (3.0, -0.75)


def test_eq7_encirclement_bound_shrinks_from_2_to_1():
    assert encirclement_bound(0, 200) == 2.0
    assert encirclement_bound(100, 200) == 1.5
    assert encirclement_bound(200, 200) == 1.0


def test_eq8_step_vectors():
    alpha, beta, gamma = step_vectors(PAPER_WS, 0.05)
    assert beta == pytest.approx((1.0, 1.0))
    assert gamma == pytest.approx((0.75, 0.75))
    assert alpha == pytest.approx((2.0, 2.0))


def test_behaviours():
    assert behaviour_of(Role.LEADER, 9.0, 3.0) is Behaviour.CHASING
    assert behaviour_of(Role.ANTAGONIST, 9.0, 3.0) is Behaviour.SEARCHING
    assert behaviour_of(Role.FOLLOWER, 3.5, 3.0) is Behaviour.SUMMONING
    assert behaviour_of(Role.FOLLOWER, 3.0, 3.0) is Behaviour.PREYING


def test_leader_chases_the_prey_with_the_preying_form():
    params = WsaParams()
    # γ = 0.75, τ = u·2 at iteration 0: u = (0.5, 0.25) → τ = (1, 0.5).
    d = decide(Role.LEADER, (2.0, 2.0), (2.0, 2.0), (6.0, 4.0), 0, (0.5, 0.25), params,
               PAPER_WS, 200)
    assert d.behaviour is Behaviour.CHASING
    assert d.virtual_target == pytest.approx((2.0 + 0.75 * 4.0 * 1.0, 2.0 + 0.75 * 2.0 * 0.5))


def test_summoning_deviation_is_one_minus_draw_and_target_stays_in_workspace():
    params = WsaParams()
    # Follower at (19.5, 0.5) far from leader (0, 19): ε = 1 - 0 = 1, α = 2 → x - 2, y + 2.
    d = decide(Role.FOLLOWER, (19.5, 0.5), (0.0, 19.0), (0.0, 0.0), 0, (0.0, 0.0), params,
               PAPER_WS, 200)
    assert d.behaviour is Behaviour.SUMMONING
    assert d.virtual_target == (17.5, 2.5)
    # A preying step that overshoots past the wall is clipped to it.
    d = decide(Role.FOLLOWER, (18.0, 10.0), (19.9, 10.0), (0.0, 0.0), 0, (0.999, 0.5),
               params, PAPER_WS, 200)
    assert d.virtual_target[0] <= 20.0


def test_antagonist_bounds_paper_case():
    assert antagonist_bounds(4, 2.0) == (1, 1)
    # N = 7, λ = 2: [2, 3].
    assert antagonist_bounds(7, 2.0) == (2, 3)
    # N = 4, λ = 1.8: [1.07, 1.67] holds no integer: ceil of the lower bound.
    assert antagonist_bounds(4, 1.8) == (2, 2)


def test_ex_leader_becomes_antagonist_and_bounds_are_restored():
    names = ["a", "b", "c", "d"]
    target = (0.0, 0.0)
    first = assign_roles(names, [(1, 0), (2, 0), (3, 0), (4, 0)], target, None, 2.0)
    # a leads; the nearest follower, b, is made the one antagonist.
    assert first.leader == "a"
    assert first.roles == {"a": Role.LEADER, "b": Role.ANTAGONIST, "c": Role.FOLLOWER,
                           "d": Role.FOLLOWER}
    # c overtakes and a becomes antagonist: two antagonists where one is allowed, so the
    # one farther from the target (b at 2, a at 1.5) turns back into a follower.
    second = assign_roles(names, [(1.5, 0), (2, 0), (0.5, 0), (4, 0)], target, first, 2.0)
    assert second.leader == "c"
    assert second.roles == {"a": Role.ANTAGONIST, "b": Role.FOLLOWER, "c": Role.LEADER,
                            "d": Role.FOLLOWER}


def test_leader_keeps_role_on_a_tie():
    names = ["a", "b", "c"]
    state = RoleState("b", {"a": Role.FOLLOWER, "b": Role.LEADER, "c": Role.ANTAGONIST})
    again = assign_roles(names, [(1, 0), (-1, 0), (5, 0)], (0.0, 0.0), state, 1.0)
    assert again.leader == "b"


@given(
    n=st.integers(min_value=3, max_value=40),
    lam_fraction=st.floats(min_value=0.0, max_value=1.0),
    seed_positions=st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
                            min_size=80, max_size=80),
    rounds=st.integers(min_value=1, max_value=5),
)
def test_antagonist_count_stays_in_bounds(n, lam_fraction, seed_positions, rounds):
    lam = 1.0 + lam_fraction * (n / 2 - 1.0)
    names = [f"r{i}" for i in range(n)]
    low, high = antagonist_bounds(n, lam)
    assert 1 <= low <= high <= n - 1
    assert (n - 1) / (lam + 1) - 1e-9 <= high or low == high
    state = None
    for r in range(rounds):
        positions = seed_positions[(r * 7) % 40:(r * 7) % 40 + n]
        while len(positions) < n:
            positions = positions + seed_positions[:n - len(positions)]
        state = assign_roles(names, positions, (0.0, 0.0), state, lam)
        count = len(state.antagonists())
        assert low <= count <= high
        assert sum(role is Role.LEADER for role in state.roles.values()) == 1
        assert state.roles[state.leader] is Role.LEADER


def test_an_antagonists_virtual_target_is_clipped_onto_the_wall():
    # docs/method.md, "Readings the code states" (a). The antagonist at (19.5, 10) searches
    # toward the leader at (19.5, 14): bearing π/2, ψ·Θ'/(2π) = 3, so φ ∈ 1..5 (l1 = l2 = 2),
    # β = (1, 1). The prey at (20, 10.2); fitness is minus the distance:
    #   staying, (19.5, 10):                        |(0.5, 0.2)|    = 0.539
    #   φ = 1, (19.5 + cos 30°, 10 + sin 30°) = (20.366, 10.5): |(0.366, 0.3)| = 0.473 (best)
    #   φ = 2, (20.0, 10.866): 0.666; φ = 3, (19.5, 11): 0.943; φ = 4, 5: farther.
    # Eq. 3's best candidate lies 0.366 beyond the wall x = 20; the target is clipped to it.
    params = WsaParams()
    position, leader, prey = (19.5, 10.0), (19.5, 14.0), (20.0, 10.2)
    candidate = search_candidate(position, (1.0, 1.0), 1, 12)
    assert candidate == pytest.approx((19.5 + math.sqrt(3) / 2, 10.5))
    assert antagonist_target(position, leader, prey, (1.0, 1.0), params) == candidate
    d = decide(Role.ANTAGONIST, position, leader, prey, 0, (0.3, 0.7), params, PAPER_WS, 200)
    assert d.behaviour is Behaviour.SEARCHING
    assert d.virtual_target == pytest.approx((20.0, 10.5))


def test_with_no_whole_count_in_the_bounds_the_roles_take_the_lower_bound_rounded_up():
    # docs/method.md, "Readings the code states" (b). N = 4, λ = 1.8:
    # [(N-1)/(λ+1), (N-1)/λ] = [3/2.8, 3/1.8] = [1.071, 1.667] holds no whole number; the
    # count is ceil(1.071) = 2 (test_antagonist_bounds_paper_case checks the bounds). From
    # no previous roles (all followers, "a" the leader, nearest the prey at the origin), the
    # followers nearest the prey become antagonists until there are 2: "b" (distance 2),
    # then "c" (3); "d" (4) stays a follower.
    names = ["a", "b", "c", "d"]
    state = assign_roles(names, [(1, 0), (2, 0), (3, 0), (4, 0)], (0.0, 0.0), None, 1.8)
    assert state.leader == "a"
    assert state.roles == {"a": Role.LEADER, "b": Role.ANTAGONIST, "c": Role.ANTAGONIST,
                           "d": Role.FOLLOWER}
