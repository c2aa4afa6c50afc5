"""The rows of ``runs.csv``: one typed :class:`RunRow` per run, written and read back.

The statistics (:func:`~wolfhunt_ros.study.outcomes.aggregate`, the pages of
:mod:`wolfhunt_ros.study.report` and :mod:`wolfhunt_ros.study.sensitivity`) take rows; text
exists only in the file. :func:`write_runs` turns rows into cells (a float as its ``repr``,
which reads back exactly; ``None`` as an empty cell) and :func:`read_runs` parses a file back
into the same rows, or says which line and column of it are wrong and why
(:class:`RunsFileError`).
"""

from __future__ import annotations

import csv
import dataclasses
import typing
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from ..core.config import TUNABLE_FIELDS
from ..core.io import write_csv
from .sweep import scalar


@dataclass(frozen=True)
class RunRow:
    """One run: the columns of ``runs.csv`` (:data:`COLUMNS`), then its grid point.

    The summary's fields, with ``mean_path_length`` the mean over robots, then, with one
    prey, :func:`~wolfhunt_ros.study.outcomes.failure_kind` of an uncaptured run, whether the
    prey ended flush on a wall (:func:`~wolfhunt_ros.core.geometry.flush`) and
    :func:`~wolfhunt_ros.study.outcomes.wall_capture_iteration` (``None`` with several prey),
    then the open field's measures (``None`` elsewhere).
    """

    set: str
    scenario: str
    strategy: str
    seed: int
    robots: int
    obstacles: int
    prey_count: int
    prey: str
    speed_ratio: float | None
    """``None`` for the random walk, which has no speed ratio."""
    captured: bool
    capture_iteration: int | None
    capture_x: float | None
    capture_y: float | None
    iterations: int
    prey_captured: int
    collisions: int
    min_obstacle_clearance: float | None
    min_robot_separation: float | None
    mean_path_length: float
    complete: bool
    failure: str | None
    flush: bool | None
    wall_capture_iteration: int | None
    escaped: bool | None = None
    """Open field only (:mod:`~wolfhunt_ros.study.open_field`): the prey came within the
    capture radius of a wall before any capture (an escape, never a capture)."""
    left_hull: bool | None = None
    """Open field only: the prey was outside its hunters' convex hull at a control step
    after it had been inside it."""
    capture_bound: float | None = None
    """Open field, ``inside`` starts only: the ``hull`` strategy's bound on the time to
    capture (s, eq. H5; ``inf`` at a speed ratio of 1 or more)."""
    point: Mapping[str, Any] = dataclasses.field(default_factory=dict, hash=False)
    """The swept fields' values (``{}`` in an unswept set), one column each after
    :data:`COLUMNS`."""




Rows = Sequence[RunRow]
"""Runs as the statistics and the pages take them."""
COLUMNS = tuple(f.name for f in dataclasses.fields(RunRow) if f.name != "point")
"""The CSV's first columns, the fields of :class:`RunRow` in order; a column per swept
field follows."""


class Runs(NamedTuple):
    """A ``runs.csv`` read back: its rows and its swept columns."""

    rows: list[RunRow]
    swept: tuple[str, ...]


class RunsFileError(ValueError):
    """A ``runs.csv`` that is not one :func:`write_runs` writes: where, and what is wrong."""


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    return repr(value) if isinstance(value, float) else value


def write_runs(path: str | Path, rows: Iterable[RunRow], swept: Sequence[str] = ()) -> None:
    """Write ``runs.csv``: :data:`COLUMNS` and the ``swept`` fields, a line per row.

    A swept field a row's point does not have (a set that does not sweep it) is empty.
    """
    write_csv(path, (*COLUMNS, *swept), ([_cell(getattr(row, c)) for c in COLUMNS]
                                         + [_cell(row.point.get(f)) for f in swept]
                                         for row in rows))


def _boolean(text: str) -> bool:
    if text not in ("True", "False"):
        raise ValueError
    return text == "True"


_PARSERS: dict[type, tuple[Callable[[str], Any], str]] = {
    bool: (_boolean, "True or False"), int: (int, "an integer"), float: (float, "a number"),
    str: (str, "text")}


def _column_types() -> dict[str, tuple[type, bool]]:
    """Each column's type and whether it may be empty (``None``), from the hints."""
    types = {}
    for name, hint in typing.get_type_hints(RunRow).items():
        kinds = typing.get_args(hint) or (hint,)
        if name != "point":
            types[name] = (next(k for k in kinds if k is not type(None)), type(None) in kinds)
    return types


_TYPES = _column_types()


def _parse(column: str, text: str) -> Any:
    """A cell's value, or :class:`ValueError` saying what the column holds."""
    kind, optional = _TYPES[column]
    parse, what = _PARSERS[kind]
    if text == "":
        if optional:
            return None
        raise ValueError(f"empty, but the column always has a value ({what})")
    try:
        return parse(text)
    except ValueError:
        raise ValueError(f"{text!r} is not {what}") from None


def _header(path: Path, header: Sequence[str] | None) -> tuple[str, ...]:
    if header is None:
        raise RunsFileError(f"{path}: empty, not a runs.csv (no header line)")
    for i, column in enumerate(COLUMNS):
        found = repr(header[i]) if i < len(header) else "missing"
        if found != repr(column):
            raise RunsFileError(f"{path}: line 1 (the header), column {i + 1}: {found} where "
                                f"{column!r} belongs (the columns: {', '.join(COLUMNS)}, "
                                "then the swept fields)")
    swept = tuple(header[len(COLUMNS):])
    for i, field in enumerate(swept):
        if field not in TUNABLE_FIELDS or field in swept[:i]:
            raise RunsFileError(f"{path}: line 1 (the header), column {len(COLUMNS) + i + 1}: "
                                f"{field!r} is not a swept field (a tunable field, once)")
    return swept


def read_runs(path: str | Path) -> Runs:
    """Read a ``runs.csv`` back into the rows :func:`write_runs` wrote, exactly.

    :raises RunsFileError: the file cannot be read, or a line or a cell is not what the
        format has there; the message names the file, the line, the column and the problem.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as stream:
            reader = csv.reader(stream)
            swept = _header(path, next(reader, None))
            width = len(COLUMNS) + len(swept)
            rows = []
            for cells in reader:
                if len(cells) != width:
                    raise RunsFileError(f"{path}: line {reader.line_num}: {len(cells)} cells, "
                                        f"the header has {width}")
                values = {}
                for column, text in zip(COLUMNS, cells, strict=False):
                    try:
                        values[column] = _parse(column, text)
                    except ValueError as exc:
                        raise RunsFileError(f"{path}: line {reader.line_num}, column "
                                            f"{column}: {exc}") from None
                # A swept value is an integer, a number (written by repr, so never read as
                # an integer) or text, as validated; empty where the set does not sweep it.
                point = {f: scalar(text) for f, text in zip(swept, cells[len(COLUMNS):],
                                                             strict=True) if text != ""}
                rows.append(RunRow(**values, point=point))
    except OSError as exc:
        raise RunsFileError(f"{path}: cannot be read ({exc.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise RunsFileError(f"{path}: not a CSV file in UTF-8 ({exc})") from None
    return Runs(rows, swept)
