"""The documentation's tables, generated from the code's own declarations.

The parameter tables come from the parameters' declarations, the topic table from the
graph's topic declarations (:mod:`~wolfhunt_ros.graph.topics`, which the nodes create
their endpoints from).
``python -m wolfhunt_ros.tools.doc_tables`` prints them; a test checks that the README and
the docs pages hold them as printed, so the documentation cannot drift from the code.
"""

from __future__ import annotations

import os
import sys

from ..core.scenario import PARAM_SECTIONS
from ..core.schema import Param, params_of
from ..graph.params import CoordinatorParams, HunterParams, WorldParams
from ..graph.topics import GRAPH_TOPICS, GraphTopic


def scenario_table() -> str:
    """The scenario file's algorithm parameters: section, key, symbol, unit, range, why."""
    rows = ["| key | paper symbol | unit | range | default | meaning | why this default |",
            "| --- | --- | --- | --- | --- | --- | --- |"]
    for section, cls in PARAM_SECTIONS.items():
        for p in params_of(cls):
            rows.append(
                f"| `{section}.{p.name}` | {p.symbol or '-'} | {p.unit or '-'} "
                f"| {p.allowed()} | {p.default} | {p.description} | {p.why or '-'} |")
    return "\n".join(rows)


def _node_rows(node: str, params: tuple[Param, ...]) -> list[str]:
    rows = []
    for p in params:
        default = f'"{p.default}"' if isinstance(p.default, str) else f"{p.default}"
        rows.append(f"| {node} | `{p.name}` | {default} | {p.allowed()} "
                    f"| {'no' if p.read_only else 'yes'} | {p.description} |")
    return rows


def node_table() -> str:
    """Every node's ROS parameters."""
    rows = ["| node | parameter | default | range | settable at run time | meaning |",
            "| --- | --- | --- | --- | --- | --- |"]
    rows += _node_rows("world", params_of(WorldParams))
    rows += _node_rows("coordinator", params_of(CoordinatorParams))
    rows += _node_rows("hunter", params_of(HunterParams))
    return "\n".join(rows)


def _topic_row(t: GraphTopic) -> str:
    name = "`" + t.name.replace("{", "<").replace("}", ">") + "`"
    if t.examples:
        name += f" ({t.examples})"
    kind = "`" + t.msg_type.replace("/msg/", "/") + "`"
    if t.type_note:
        kind += f" ({t.type_note})"
    qos = t.qos.describe() + (f" ({t.qos_note})" if t.qos_note else "")
    return f"| {name} | {kind} | {qos} | {t.publisher} | {t.subscribers} |"


def topic_table() -> str:
    """Every topic of the graph: name, type, QoS, publisher, subscribers."""
    rows = ["| topic | type | QoS | publisher | subscribers |",
            "| --- | --- | --- | --- | --- |"]
    rows += [_topic_row(t) for t in GRAPH_TOPICS]
    return "\n".join(rows)


if __name__ == "__main__":
    try:
        print(f"{scenario_table()}\n\n{node_table()}\n\n{topic_table()}", flush=True)
    except BrokenPipeError:  # `| head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
