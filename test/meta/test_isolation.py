"""The tests' ROS domains: each test graph on a domain of its own."""

from __future__ import annotations

from ros_testing import domain_id_range, reserved_domain_id


def test_consecutive_reservations_take_different_domains():
    # A killed participant of one test lingers in its domain: the next test goes elsewhere.
    taken = []
    for _ in range(3):
        with reserved_domain_id() as domain_id:
            taken.append(domain_id)
    assert len(set(taken)) == 3
    low, high = domain_id_range()
    assert all(low <= domain_id <= high for domain_id in taken)


def test_a_held_domain_is_not_given_again():
    with reserved_domain_id() as first, reserved_domain_id() as second:
        assert first != second
