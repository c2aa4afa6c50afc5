"""An SROS2 access-control policy for a hunt's graph: each node may use its own topics only.

``python -m wolfhunt_ros.tools.sros2_policy [--config FILE] [--out FILE]`` writes the
policy (SROS2's format 0.2.0) of the graph of that scenario (default the paper's): an
enclave per node (``/wolfhunt/world``, ``/wolfhunt/coordinator``, ``/wolfhunt/<robot>``,
``/wolfhunt/recorder``), each profile allowing exactly what the node publishes and
subscribes to (:mod:`~wolfhunt_ros.graph.topics`), and what every ROS node needs (``/rosout``,
``/parameter_events`` and its parameter services). ``ros2 security create_permission``
turns it into each enclave's permissions on a stock Jazzy install (``docs/security.md``);
the PyPI wheels cannot run SROS2. Exit 2 on a bad config.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..core.config import ConfigError, default_scenario_path, load_scenario
from ..core.io import write_text
from ..core.scenario import Scenario
from ..graph.topics import (
    MARKERS,
    PREY_ODOM,
    PREY_POSE,
    RECORDER_READY,
    REJECTIONS,
    ROBOT_CMD_VEL,
    ROBOT_DECISION,
    ROBOT_ODOM,
    ROBOT_POSE,
    ROLES,
    SCENARIO,
    STATUS,
    STEP,
    TARGET_CMD_VEL,
)
from ..graph.watch import COORDINATOR, WORLD, expected_publishers, hunter_of

#: What every ROS node uses: its log, the parameter events, its parameter services.
NODE_PUBLISH = ("/rosout", "/parameter_events")
NODE_SUBSCRIBE = ("/parameter_events",)
NODE_SERVICES = ("~/describe_parameters", "~/get_parameter_types", "~/get_parameters",
                 "~/get_type_description", "~/list_parameters", "~/set_parameters",
                 "~/set_parameters_atomically")


@dataclass(frozen=True)
class Profile:
    """One node's enclave and the topics it may publish and subscribe to."""

    enclave: str
    namespace: str
    node: str
    publish: tuple[str, ...]
    subscribe: tuple[str, ...]


def profiles(scenario: Scenario) -> list[Profile]:
    """The graph's nodes, each with exactly its own topics.

    Who publishes a watched topic is :func:`~wolfhunt_ros.graph.watch.expected_publishers`'
    table (the one the nodes report foreign publishers against); each node also publishes
    its rejections, the world its markers and scenario, the recorder its readiness.
    """
    expected = expected_publishers(scenario)

    def own(node: tuple[str, str]) -> tuple[str, ...]:
        return tuple(topic for topic, who in expected.items() if who == node)
    robots = scenario.robot_names
    poses = [*(t.of(r) for r in robots for t in (ROBOT_POSE, ROBOT_ODOM)),
             *(t.of_prey(k) for k in range(len(scenario.target.starts))
               for t in (PREY_POSE, PREY_ODOM))]
    commands = [t.of(r) for r in robots for t in (ROBOT_CMD_VEL, ROBOT_DECISION)]
    hunters = [Profile(f"/wolfhunt/{robot}", f"/{robot}", "hunter",
                       (*own(hunter_of(robot)), REJECTIONS.name),
                       (*poses, ROLES.name, STATUS.name, STEP.name)) for robot in robots]
    return [
        Profile("/wolfhunt/world", "/", "world",
                (*own(WORLD), MARKERS.name, SCENARIO.name, REJECTIONS.name),
                (*commands, ROLES.name, REJECTIONS.name, TARGET_CMD_VEL.name,
                 RECORDER_READY.name)),
        Profile("/wolfhunt/coordinator", "/", "coordinator",
                (*own(COORDINATOR), REJECTIONS.name), (*poses, STATUS.name, STEP.name)),
        *hunters,
        Profile("/wolfhunt/recorder", "/", "recorder", (RECORDER_READY.name,),
                tuple(sorted({*expected, MARKERS.name, SCENARIO.name, REJECTIONS.name}))),
    ]


def _topics(parent: ET.Element, kind: str, names: Iterable[str]) -> None:
    element = ET.SubElement(parent, "topics", {kind: "ALLOW"})
    for name in names:
        ET.SubElement(element, "topic").text = name


def policy_xml(scenario: Scenario) -> str:
    """The policy document of the scenario's graph."""
    root = ET.Element("policy", {"version": "0.2.0"})
    enclaves = ET.SubElement(root, "enclaves")
    for p in profiles(scenario):
        enclave = ET.SubElement(enclaves, "enclave", {"path": p.enclave})
        profile = ET.SubElement(ET.SubElement(enclave, "profiles"), "profile",
                                {"ns": p.namespace, "node": p.node})
        _topics(profile, "publish", (*p.publish, *NODE_PUBLISH))
        _topics(profile, "subscribe", (*p.subscribe, *NODE_SUBSCRIBE))
        services = ET.SubElement(profile, "services", {"reply": "ALLOW"})
        for name in NODE_SERVICES:
            ET.SubElement(services, "service").text = name
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or print) the policy; exit 2 on a bad config."""
    parser = argparse.ArgumentParser(allow_abbrev=False, prog="sros2_policy",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--config", help="scenario YAML (default: the paper's scenario)")
    parser.add_argument("--out", help="the policy file to write (default: print it)")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.config or default_scenario_path())
    except ConfigError as exc:
        print(f"sros2_policy: error: {exc}", file=sys.stderr)
        return 2
    text = policy_xml(scenario)
    if args.out:
        write_text(Path(args.out), text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
