"""Reading YAML text as plain data, refusing what YAML's own loader lets pass in silence.

PyYAML's safe loader keeps the last of two equal keys of a mapping; a scenario that sets
``robot.max_speed`` twice would run with the second and say nothing. :func:`load_yaml`
refuses it, naming the key's path and both lines.
"""

from __future__ import annotations

from typing import Any

import yaml

from .schema import ConfigError


def load_yaml(text: str, source: str) -> Any:
    """The data of the YAML ``text`` (``None`` for an empty document).

    :raises ConfigError: the text is not YAML (with the line and column), or a mapping
        has a key twice; ``source`` names the text in the error.
    """
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        if node is not None:
            _check_unique_keys(node)
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(source, f"is not valid YAML{where}", "a YAML mapping") from None


def _check_unique_keys(root: yaml.Node) -> None:
    """Refuse a key given twice in one mapping (YAML's loader would keep the last).

    Each node is looked at once: an alias (``*a``) is the node it names, so that a
    document whose aliases nest or refer to themselves is walked in its own size.
    """
    seen_nodes: set[int] = set()
    todo: list[tuple[yaml.Node, str]] = [(root, "")]
    while todo:
        node, path = todo.pop()
        if id(node) in seen_nodes:
            continue
        seen_nodes.add(id(node))
        if isinstance(node, yaml.MappingNode):
            lines: dict[str, int] = {}
            for key_node, value_node in node.value:
                key = str(key_node.value)
                where = f"{path}.{key}" if path else key
                line = key_node.start_mark.line + 1
                if key in lines:
                    raise ConfigError(where, f"given twice (lines {lines[key]} and {line}): "
                                      "only the last would count", "each key once")
                lines[key] = line
                todo.append((value_node, where))
        elif isinstance(node, yaml.SequenceNode):
            todo.extend((item, f"{path}[{i}]") for i, item in enumerate(node.value))
