"""Parameter sweeps of ``wolfhunt-experiments``: ``--sweep FIELD=VALUES ...``.

A sweep is a list of *axes*, each a field of
:data:`~wolfhunt_ros.core.config.TUNABLE_FIELDS` with its values, written
``FIELD=START:STOP:COUNT`` (``COUNT`` evenly spaced values from ``START`` to ``STOP``, both
included) or ``FIELD=V1,V2,...``. Its grid points are the cross product of the axes, in
axis order (the last axis varies fastest). A point is applied to a scene through
:func:`~wolfhunt_ros.core.config.with_fields`, i.e. validated as a scenario file is, cross-field
checks included; a bad value is a :class:`~wolfhunt_ros.core.config.ConfigError` naming
``--sweep``, the field, the value and what is allowed.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

from ..core.config import TUNABLE_FIELDS, ConfigError, field_value, with_fields
from ..core.scenario import Scenario

OPTION = "--sweep"
SYNTAX = "FIELD=START:STOP:COUNT or FIELD=V1,V2,..."
RANGE_DIGITS = 12
"""Values of a range are rounded to this many significant digits (0.06, not
0.060000000000000005)."""

Axis = tuple[str, tuple[Any, ...]]
"""A swept field and its values."""
Point = tuple[tuple[str, Any], ...]
"""A grid point: ``(field, value)`` pairs in axis order."""


def scalar(text: str) -> int | float | str:
    """A value as written on the command line: an integer, a number, or else text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _range(field: str, text: str) -> tuple[Any, ...]:
    parts = text.split(":")
    allowed = "START:STOP:COUNT: two numbers and a count (>= 2; 1 if START = STOP)"
    if len(parts) != 3:
        raise ConfigError(OPTION, f"{field}={text}: not START:STOP:COUNT", allowed)
    ends = [scalar(p.strip()) for p in parts[:2]]
    count = scalar(parts[2].strip())
    for value in ends:
        if not isinstance(value, (int, float)):
            raise ConfigError(OPTION, f"{field}={text}: {value!r} is not a number", allowed)
    start, stop = (float(v) if isinstance(v, float) else int(v) for v in ends)
    if not isinstance(count, int) or count < 1 or (count == 1 and start != stop):
        raise ConfigError(OPTION, f"{field}={text}: {count!r} is not a valid count", allowed)
    if count == 1:
        return (start,)
    span = stop - start
    if isinstance(start, int) and isinstance(stop, int) and span % (count - 1) == 0:
        return tuple(start + span // (count - 1) * i for i in range(count))
    return tuple(float(f"{start + span * i / (count - 1):.{RANGE_DIGITS}g}")
                 for i in range(count))


def parse_axis(text: str) -> Axis:
    """One ``FIELD=VALUES`` argument; :class:`ConfigError` if malformed or unknown."""
    field, sep, values = text.partition("=")
    field = field.strip()
    if not sep or not field or not values.strip():
        raise ConfigError(OPTION, f"{text!r} is not FIELD=VALUES", SYNTAX)
    if field not in TUNABLE_FIELDS:
        raise ConfigError(OPTION, f"{field!r} is not a tunable field",
                          ", ".join(TUNABLE_FIELDS))
    if ":" in values:
        parsed = _range(field, values)
    else:
        items = [v.strip() for v in values.split(",")]
        if "" in items:
            raise ConfigError(OPTION, f"{field}={values}: an empty value", SYNTAX)
        parsed = tuple(scalar(v) for v in items)
    if len(set(parsed)) < len(parsed):
        raise ConfigError(OPTION, f"{field}={values}: a value given twice",
                          "distinct values")
    return field, parsed


def parse_sweep(texts: Sequence[str]) -> tuple[Axis, ...]:
    """The axes of ``--sweep``'s arguments, each field once."""
    axes = tuple(parse_axis(t) for t in texts)
    fields = [field for field, _ in axes]
    for field in fields:
        if fields.count(field) > 1:
            raise ConfigError(OPTION, f"{field} is swept twice", "each field once")
    return axes


def grid(axes: Sequence[Axis]) -> list[Point]:
    """Every grid point of the axes, in axis order (the last axis fastest)."""
    fields = [field for field, _ in axes]
    return [tuple(zip(fields, values, strict=True))
            for values in itertools.product(*(values for _, values in axes))]


def point_text(point: Point) -> str:
    """A point as ``field=value, ...``."""
    return ", ".join(f"{field}={value}" for field, value in point)


def apply_point(scenario: Scenario, point: Point, label: str) -> tuple[Scenario, Point]:
    """The scenario at the grid point, and the point as validated (e.g. 1 read as 1.0).

    A bad value raises :class:`ConfigError` for ``--sweep``: one field's own value if that
    alone is refused, else the whole point (a cross-field check), on scene ``label``.
    """
    try:
        swept = with_fields(scenario, dict(point))
    except ConfigError as exc:
        culprit, error = point, exc
        for single in point:
            try:
                with_fields(scenario, dict([single]))
            except ConfigError as alone:
                culprit, error = (single,), alone
                break
        where = "" if error.field_path in dict(culprit) else f"{error.field_path}: "
        raise ConfigError(OPTION, f"{point_text(culprit)} on scene {label}: {where}"
                          f"{error.problem}", error.allowed) from None
    return swept, tuple((field, field_value(swept, field)) for field, _ in point)
