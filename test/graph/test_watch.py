"""Who else is talking: the expected publishers, the foreign ones, the rejection reports."""

from __future__ import annotations

import json

from wolfhunt_msgs.msg import HuntStatus
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.trust import EndClaim
from wolfhunt_ros.graph.convert import end_claim_from_msg, point_to_msg
from wolfhunt_ros.graph.watch import (
    COORDINATOR,
    WORLD,
    Foreign,
    expected_publishers,
    foreign_among,
    report_problem,
)

PAPER = load_scenario(default_scenario_path())


def test_each_watched_topic_has_the_one_node_of_the_design():
    expected = expected_publishers(PAPER)
    assert expected["/robot_2/cmd_vel"] == ("hunter", "/robot_2")
    assert expected["/robot_2/decision"] == ("hunter", "/robot_2")
    assert expected["/wolfhunt/roles"] == COORDINATOR
    for topic in ("/robot_2/pose", "/robot_2/odom", "/target/pose", "/target/odom",
                  "/wolfhunt/status", "/wolfhunt/step", "/clock"):
        assert expected[topic] == WORLD
    assert len(expected) == 4 * 4 + 2 + 4  # per robot 4, per prey 2, and 4 of the graph
    # Another world's topics are not watched: its node may have any name.
    brains = expected_publishers(PAPER, world=False)
    assert set(brains) == {topic for topic, node in expected.items() if node != WORLD}
    # Poses read from other topics are not watched; the world's own others still are.
    assert set(expected_publishers(PAPER, poses=False)) == {
        *brains, "/wolfhunt/status", "/wolfhunt/step", "/clock"}


def test_every_other_node_and_a_second_of_the_expected_name_are_foreign():
    hunter = ("hunter", "/robot_1")
    endpoints = [("hunter", "/robot_1", b"\x02"), ("teleop", "/", b"\x01"),
                 ("hunter", "/robot_1", b"\x03")]
    found = foreign_among("/robot_1/cmd_vel", hunter, endpoints)
    assert found == [(Foreign("/robot_1/cmd_vel", "teleop", "/"), b"\x01"),
                     (Foreign("/robot_1/cmd_vel", "hunter", "/robot_1"), b"\x03")]
    assert found[1][0].full_name == "/robot_1/hunter"
    assert found[0][0].as_dict() == {"topic": "/robot_1/cmd_vel", "node": "teleop",
                                     "namespace": "/"}
    assert foreign_among("/robot_1/cmd_vel", hunter, endpoints[:1]) == []


def test_a_malformed_rejections_report_is_named():
    good = {"node": "/robot_1/hunter", "rejected": {"/wolfhunt/status": 2},
            "last": {"/wolfhunt/status": "state 9 is none of ..."}}
    assert report_problem(json.loads(json.dumps(good))) is None
    assert report_problem([1]) == "not a JSON object with a node name"
    assert report_problem({**good, "rejected": {"/t": -1}}) == \
        "rejected is not an object of counts (integers >= 0) per topic"
    assert report_problem({**good, "rejected": {"/t": True}}) is not None
    assert report_problem({**good, "last": {"/t": 3}}) == \
        "last is not an object of problems (strings) per topic"


def test_a_status_claims_the_end_with_the_prey_caught_in_capture_order():
    status = HuntStatus(state=HuntStatus.CAPTURED, iteration=30,
                        prey_capture_iteration=[30, 12],
                        prey_positions=[point_to_msg((1.0, 2.0)), point_to_msg((3.0, 4.0))])
    assert end_claim_from_msg(status) == EndClaim("captured", 30, ((3.0, 4.0), (1.0, 2.0)))
    status.state = HuntStatus.RUNNING
    assert end_claim_from_msg(status) is None
    status.state = HuntStatus.ABORTED
    assert end_claim_from_msg(status).state == "aborted"
