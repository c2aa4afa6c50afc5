"""The live view's layout (docs/wolfhunt_layout.json) names what the graph publishes.

Each message path of a panel must name a topic of the graph and fields its message type
has, and each robot the paper's scenario has, so that a renamed topic or field fails here
rather than in a viewer.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.graph.topics import MARKERS, ROLES, STATUS
from wolfhunt_ros.launch.demo import VIEW_LAYOUT
from wolfhunt_ros.tools.bagfile import make_typestore

REPO = Path(__file__).resolve().parents[2]
LAYOUT = json.loads((REPO / VIEW_LAYOUT).read_text(encoding="utf-8"))
TYPES = {MARKERS.name: "visualization_msgs/msg/MarkerArray",
         ROLES.name: "wolfhunt_msgs/msg/RoleArray", STATUS.name: "wolfhunt_msgs/msg/HuntStatus"}
#: ``/topic.field[:]{name=="value"}.field.@modifier``, as the viewers parse it.
#: rosbags' kinds of field (``Nodetype``): a message, an array, a sequence.
MESSAGE, ARRAY, SEQUENCE = 2, 3, 4
PATH = re.compile(r"^(/[\w/]+?)((?:\.\w+(?:\[:\])?(?:\{\w+==\"[\w]+\"\})?)*)(\.@\w+)?$")


def panels(node) -> list[str]:
    return [node] if isinstance(node, str) else [*panels(node["first"]),
                                                 *panels(node["second"])]


def check_fields(msgtype: str, path: str) -> None:
    """Fail unless ``msgtype`` has the fields of ``path`` (``.a[:]{b=="x"}.c``)."""
    store = make_typestore()
    for name, key in re.findall(r"\.(\w+)(?:\[:\])?(?:\{(\w+)==\"\w+\"\})?", path):
        definition = dict(store.fielddefs[msgtype][1])
        assert name in definition, f"{msgtype} has no field {name}"
        kind, described = definition[name]
        if kind in (ARRAY, SEQUENCE):
            kind, described = described[0]
        if kind == MESSAGE:
            msgtype = described
        if key:
            assert key in dict(store.fielddefs[msgtype][1]), f"{msgtype} has no field {key}"


def test_the_layout_arranges_the_panels_it_configures():
    assert sorted(panels(LAYOUT["layout"])) == sorted(LAYOUT["configById"])


def test_every_path_of_the_layout_names_a_graph_topic_and_its_fields():
    robots = set(load_scenario(default_scenario_path()).robot_names)
    paths = [p["value"] for config in LAYOUT["configById"].values()
             for p in config.get("paths", [])]
    paths += [c["topicPath"] for c in LAYOUT["configById"].values() if "topicPath" in c]
    paths += [t for c in LAYOUT["configById"].values() for t in c.get("topics", {})]
    named = set()
    for path in paths:
        if re.fullmatch(r"[\d.]+", path):
            continue  # a reference line (the capture radius)
        match = PATH.match(path)
        assert match, f"{path} is not a message path"
        topic, rest, _ = match.groups()
        assert topic in TYPES, f"{path}: {topic} is not one of the graph's topics"
        check_fields(TYPES[topic], rest)
        named |= set(re.findall(r"robot==\"(\w+)\"", path))
    assert named == robots
