"""The SROS2 policy of a graph: an enclave per node, each allowed only its own topics."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from ros_testing import two_prey_config
from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.tools import sros2_policy

PAPER = load_scenario(default_scenario_path())


def allowed(root: ET.Element) -> dict[str, dict[str, set[str]]]:
    """Enclave -> publish/subscribe -> topics."""
    found = {}
    for enclave in root.iter("enclave"):
        kinds: dict[str, set[str]] = {"publish": set(), "subscribe": set()}
        for topics in enclave.iter("topics"):
            for kind in kinds:
                if topics.get(kind) == "ALLOW":
                    kinds[kind] |= {t.text for t in topics.iter("topic")}
        found[enclave.get("path")] = kinds
    return found


def test_each_node_may_publish_only_its_own_topics():
    root = ET.fromstring(sros2_policy.policy_xml(PAPER).split("\n", 1)[1])
    assert root.get("version") == "0.2.0"
    policy = allowed(root)
    assert set(policy) == {"/wolfhunt/world", "/wolfhunt/coordinator", "/wolfhunt/recorder",
                           *(f"/wolfhunt/{r}" for r in PAPER.robot_names)}
    publishers = {}
    for enclave, kinds in policy.items():
        for topic in kinds["publish"] - {"/rosout", "/parameter_events",
                                         "/wolfhunt/rejections"}:
            publishers.setdefault(topic, set()).add(enclave)
    # One publisher per topic: the node the design has there (graph.watch's table).
    assert all(len(who) == 1 for who in publishers.values()), publishers
    assert publishers["/robot_2/cmd_vel"] == {"/wolfhunt/robot_2"}
    assert publishers["/wolfhunt/roles"] == {"/wolfhunt/coordinator"}
    assert publishers["/wolfhunt/status"] == publishers["/target/odom"] == {"/wolfhunt/world"}
    hunter = policy["/wolfhunt/robot_2"]
    assert {"/robot_1/pose", "/target/odom", "/wolfhunt/roles", "/wolfhunt/step"} \
        <= hunter["subscribe"]
    assert "/robot_1/cmd_vel" not in hunter["publish"]
    profile = next(p for p in root.iter("profile") if p.get("node") == "hunter")
    assert profile.get("ns") == "/robot_1"


def test_a_scenario_of_two_prey_gets_both_prey_topics(tmp_path, capsys):
    config = two_prey_config(tmp_path / "two.yaml", 0)
    out = tmp_path / "policy.xml"
    assert sros2_policy.main(["--config", str(config), "--out", str(out)]) == 0
    policy = allowed(ET.parse(out).getroot())
    assert {"/target_2/pose", "/target_2/odom"} <= policy["/wolfhunt/world"]["publish"]
    assert len([e for e in policy if e.startswith("/wolfhunt/robot_")]) == 6
    assert sros2_policy.main(["--config", str(tmp_path / "missing.yaml")]) == 2
    assert "sros2_policy: error:" in capsys.readouterr().err
