"""How a parameter is described, once: for the config loader, the ROS nodes and the docs.

A :class:`Param` holds a parameter's default, meaning, range or choices, paper symbol,
unit and the reason for its default. The scenario's sections declare their fields with
:func:`param`, which keeps the :class:`Param` in the field's metadata
(:func:`params_of` reads them back); the nodes declare their ROS parameters the same way, in
frozen dataclasses of their own, and their ROS descriptors are made from them
(:func:`wolfhunt_ros.graph.params.descriptor`). The docs' tables are printed from the same
objects (:mod:`wolfhunt_ros.tools.doc_tables`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

#: The key of a dataclass field's metadata that holds its :class:`Param`.
PARAM_KEY = "param"


class ConfigError(ValueError):
    """A configuration value is missing, malformed or out of range."""

    def __init__(self, field_path: str, problem: str, allowed: str) -> None:
        self.field_path = field_path
        self.problem = problem
        self.allowed = allowed
        super().__init__(f"{field_path}: {problem}; allowed: {allowed}")


@dataclass(frozen=True)
class Bound:
    """A numeric range; ``None`` on a side means unbounded."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        """Tell whether ``value`` lies in the range."""
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        if self.high is not None and (
            value >= self.high if self.high_open else value > self.high
        ):
            return False
        return True

    def describe(self, integer: bool = False) -> str:
        """Write the range in interval notation, e.g. ``(0, 1]`` (``integer``: whole ends)."""

        def end(value: float | None, infinity: str) -> str:
            if value is None:
                return infinity
            return str(int(value)) if integer else f"{value:g}"

        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        return f"{left}{end(self.low, '-inf')}, {end(self.high, 'inf')}{right}"


POSITIVE = Bound(0.0, None, low_open=True)
"""``(0, inf)``."""

NON_NEGATIVE = Bound(0.0, None)
"""``[0, inf)``."""


@dataclass(frozen=True)
class Param:
    """One parameter: its default, what it means, and what it may be.

    ``bound`` limits a number, ``choices`` a string; ``read_only`` says whether a node's
    parameter is fixed after start-up. ``name`` is the field's name (filled in by
    :func:`params_of` for a scenario field).
    """

    default: Any
    description: str
    bound: Bound | None = None
    choices: tuple[str, ...] | None = None
    symbol: str = ""
    unit: str = ""
    why: str = ""
    name: str = ""
    read_only: bool = True

    @property
    def integer(self) -> bool:
        """Whether the parameter is a whole number (its default is an ``int``)."""
        return isinstance(self.default, int) and not isinstance(self.default, bool)

    def allowed(self) -> str:
        """The values allowed, as the docs write them: the choices, the range, or ``any``."""
        if self.choices:
            return ", ".join(self.choices)
        return self.bound.describe(self.integer) if self.bound is not None else "any"

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is refused, or ``None`` when it is allowed."""
        if self.choices and value not in self.choices:
            return f"{self.name} must be one of {self.allowed()}, got {value!r}"
        if (self.bound is not None and isinstance(value, (int, float))
                and not isinstance(value, bool) and not self.bound.contains(value)):
            return f"{self.name} must be in {self.allowed()}, got {value!r}"
        return None


def param(
    default: Any,
    *,
    description: str,
    bound: Bound | None = None,
    choices: tuple[str, ...] | None = None,
    symbol: str = "",
    unit: str = "",
    why: str = "",
    read_only: bool = True,
) -> Any:
    """Declare a dataclass field as a parameter, with its documentation and validation.

    ``read_only`` is for a node's parameters: false for one that may change at run time.
    """
    spec = Param(default, description, bound, choices, symbol, unit, why, read_only=read_only)
    return field(default=default, metadata={PARAM_KEY: spec})


def params_of(cls: type) -> tuple[Param, ...]:
    """The parameters a dataclass declares with :func:`param`, in field order, named."""
    return tuple(dataclasses.replace(f.metadata[PARAM_KEY], name=f.name)
                 for f in dataclasses.fields(cls) if PARAM_KEY in f.metadata)
